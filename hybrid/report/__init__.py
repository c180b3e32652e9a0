"""``hybrid report``: figures and a summary of a result file (PNG, GIF, JSON).

Writes into a folder: ``wear.png`` (h_d, h_w and the detected phases, paper Fig. 11),
``roughness.png`` (Ra, Rq, Rsk, Rku, Fig. 15), ``energy.png`` (the ledger and its balance
error), ``damage.png`` and ``von_mises.png`` (snapshots, Figs. 14 and 20), with ``movie``
``damage.gif``, and ``summary.json`` (the phases and the steady wear rate, for sweeps).
What the file lacks (no ``/wear``, a field not saved) is skipped with a one-line note.
"""

import json
import os

import numpy as np

from ..io.frames import ResultFileError, open_result
from ..io.results import ENERGY_KEYS

__all__ = ["make_report", "snapshot_frames"]


def snapshot_frames(res, times=None, n=4):
    """Frame indices nearest to ``times`` (µs), or ``n`` evenly spread frames."""
    if times is None:
        return sorted(set(np.linspace(0, res.n_frames - 1, min(n, res.n_frames)).round().astype(int).tolist()))
    t0, t1 = float(res.time[0]), float(res.time[-1])
    tol = 1e-9 * max(1.0, abs(t1))
    for t in times:
        if not (t0 - tol <= t <= t1 + tol):
            raise ResultFileError(f"{res.path}: --times {t:g} is outside the run ({t0:g} to {t1:g} us)")
    return [res.frame_index(t) for t in times]


def _summary(ph, res):
    def span(s):
        return None if s is None else [s[0], s[1]]

    return {"result": os.path.abspath(res.path), "steady_rate_um_per_us": ph["rate"],
            "run_in_us": span(ph["run_in"]), "steady_us": span(ph["steady"]),
            "plateau_us": span(ph["plateau"]), "fit_slopes_um_per_us": ph["slopes"],
            "notes": ph["notes"]}


def _compaction(res, log):
    """The compaction check (hybrid.report.compaction), logged in one line; None if the
    case has no sliding workpiece or sliding starts before the first frame."""
    from .compaction import compaction_check

    c = compaction_check(res)
    if c is not None and c["sliding_starts_us"] > 0:
        lev = f", h_d {c['h_d']:.3g} um, h_w {c['h_w']:.3g} um" if "h_d" in c else ""
        log(f"compaction: at t = {c['t_us']:.4g} us (sliding starts at {c['sliding_starts_us']:.4g} us) "
            f"the workpiece's normal speed is {c['workpiece_normal_speed']:.3g} m/s, the debris' kinetic "
            f"energy {c['debris_kinetic_energy']:.3g} uJ/m = {c['ke_over_work']:.2e} of the external "
            f"work{lev}")
    return c


def make_report(path, outdir, times=None, movie=False, every=None, log=print):
    """Write the figures of a result file into ``outdir`` (created if missing).

    Parameters
    ----------
    path : str, result file
    outdir : str
    times : list of float, optional, µs: snapshot times (default: 4 evenly spread frames)
    movie : bool, also write ``damage.gif`` over every ``every``-th frame
    every : int, optional, default: about 100 movie frames
    log : callable, receives one line per note and per file written

    Returns
    -------
    dict: ``files`` (list of paths), ``summary`` (dict or None)
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .curves import ROUGHNESS, plot_energy, plot_roughness, plot_wear
    from .snapshots import plot_snapshots, write_movie

    files, summary = [], None
    with open_result(path) as res:
        os.makedirs(outdir, exist_ok=True)
        if res.n_frames == 0:
            raise ResultFileError(f"{path}: the file holds no frame")
        for note in res.notes:
            log(f"note: {note}")
        frames = snapshot_frames(res, times)
        t = res.time

        def out(name):
            files.append(os.path.join(outdir, name))
            return files[-1]

        n = res.n_frames
        comp = _compaction(res, log)
        if all(res.has(f"wear/{k}") for k in ("h_d", "h_w")):
            ph = plot_wear(plt, t, res.f["wear/h_d"][:n], res.f["wear/h_w"][:n], out("wear.png"))
            summary = _summary(ph, res)
            summary["compaction"] = comp
            with open(out("summary.json"), "w") as fh:
                json.dump(summary, fh, indent=2)
            if ph["rate"] is not None:
                a, b = ph["steady"]
                log(f"steady wear rate dh_w/dt = {ph['rate']:.6g} um/us (steady state {a:.4g} to {b:.4g} us)")
            for note in ph["notes"]:
                log(f"phases: {note}")
        else:
            log("note: no /wear in the file (the case has no [wear]): wear and phase figure skipped")
        if all(res.has(f"wear/{k}") for k in ROUGHNESS):
            plot_roughness(plt, t, {k: res.f[f"wear/{k}"][:n] for k in ROUGHNESS}, out("roughness.png"))
        else:
            log("note: no roughness moments (/wear/Ra ...) in the file: roughness figure skipped")
        plot_energy(plt, t, {k: res.f[f"energy/{k}"][:n] for k in ENERGY_KEYS}, out("energy.png"))
        drawable = [g for g in res.groups if res.group(g) is not None]
        for field in ("damage", "von_mises"):
            if not any(field in res.fields(g) for g in drawable):
                log(f"note: no deformable group saved {field} (add it to [output] fields): "
                    f"{field} snapshots skipped")
                continue
            plot_snapshots(plt, res, frames, field, out(f"{field}.png"))
        if movie:
            if any("damage" in res.fields(g) for g in drawable):
                k = every or max(1, int(np.ceil(n / 100)))
                mf = list(range(0, n, k))
                write_movie(plt, res, mf, "damage", out("damage.gif"))
            else:
                log("note: no deformable group saved damage: movie skipped")
    for p in files:
        log(p)
    return {"files": files, "summary": summary}
