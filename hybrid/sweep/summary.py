"""The scalar results of one result file, for a row of a sweep's summary table."""

import math

__all__ = ["point_summary", "SUMMARY_KEYS", "CPU_KEY"]

#: the keys of :func:`point_summary`, in the order of the summary CSV's columns
SUMMARY_KEYS = ("completed", "t_end_us", "steady_rate_um_per_us", "steady_start_us", "steady_end_us",
                "wear_status", "wear_note", "h_w_um", "h_d_um", "ejected", "balance_error", "steps",
                "dt_mean_us", "dt_critical_us", "wall_time_s", "cpu_time_s")
#: the ``/stats`` attribute `hybrid.sweep.run_points` adds: CPU time of the run's process, s
CPU_KEY = "sweep_cpu_time_s"


def point_summary(path):
    """Steady wear rate, final wear levels, ejected grains, energy balance and step figures.

    The steady wear rate is the one of ``hybrid report`` (`hybrid.phases.detect_phases` on
    the whole h_w(t) of ``/wear``): the slope of the least-squares line over the detected
    steady phase.  A run that ejected no grain has no wear (NaN, ``"no wear"``): its h_w
    moved by the deformation of the matrix only, and the detector's slope of that is not a
    wear rate.

    Parameters
    ----------
    path : str, result file

    Returns
    -------
    dict with
        ``completed`` (bool), ``t_end_us`` (µs, last frame);
        ``steady_rate_um_per_us`` (µm/µs, NaN when no steady phase is detected),
        ``steady_start_us``, ``steady_end_us`` (µs, NaN likewise);
        ``wear_status``: ``"steady"`` (a rate), ``"no wear"`` (no grain ejected, so h_w
        moved by deformation alone, or h_w does not rise),
        ``"no steady phase"`` (too few frames ...) or ``"no wear probe"`` (no ``/wear``);
        ``wear_note``: the phase detector's notes, one line;
        ``h_w_um``, ``h_d_um`` (µm, last frame), ``ejected`` (grains, last frame);
        ``balance_error`` (max |balance change| / max energy, `hybrid.io.results.read_summary`);
        ``steps``, ``dt_mean_us``, ``dt_critical_us`` (smallest critical step, µs),
        ``wall_time_s`` (of the run, ``/stats``), ``cpu_time_s`` (s, NaN unless the run was
        made by `run_points`).
    """
    import numpy as np

    from ..io.frames import open_result
    from ..io.results import read_summary
    from ..phases import detect_phases

    s = read_summary(path)
    st = s["stats"]
    nan = math.nan
    out = {"completed": bool(st.get("completed", False)), "t_end_us": s["t_end"],
           "steady_rate_um_per_us": nan, "steady_start_us": nan, "steady_end_us": nan,
           "wear_status": "no wear probe", "wear_note": "no /wear in the file (the case has no [wear])",
           "h_w_um": nan, "h_d_um": nan, "ejected": nan, "balance_error": s["balance_error"],
           "steps": int(st.get("steps", 0)), "dt_mean_us": float(st.get("dt_mean", nan)),
           "dt_critical_us": float(st.get("dt_critical", nan)),
           "wall_time_s": float(st.get("wall_time_s", nan)), "cpu_time_s": float(st.get(CPU_KEY, nan))}
    with open_result(path) as res:
        n = res.n_frames
        if n and all(res.has(f"wear/{k}") for k in ("h_w", "h_d", "ejected")):
            t = np.asarray(res.time[:n], float)
            h_w = res.f["wear/h_w"][:n]
            ph = detect_phases(t, h_w)
            out["h_w_um"] = float(h_w[-1])
            out["h_d_um"] = float(res.f["wear/h_d"][n - 1])
            out["ejected"] = float(res.f["wear/ejected"][n - 1])
            out["wear_note"] = "; ".join(ph["notes"])
            if out["ejected"] == 0:  # no matter lost: h_w moved by deformation alone
                out["wear_status"] = "no wear"
                rate = "" if ph["rate"] is None else f", phase detector's slope {ph['rate']:.3g} um/us"
                out["wear_note"] = (f"no grain ejected (h_w {out['h_w_um']:.3g} um at the end by deformation "
                                    f"alone{rate})")
            elif ph["rate"] is not None:
                out["wear_status"] = "steady"
                out["steady_rate_um_per_us"] = float(ph["rate"])
                out["steady_start_us"], out["steady_end_us"] = (float(v) for v in ph["steady"])
            elif any(note.startswith("no wear") for note in ph["notes"]):
                out["wear_status"] = "no wear"
            else:
                out["wear_status"] = "no steady phase"
    return out
