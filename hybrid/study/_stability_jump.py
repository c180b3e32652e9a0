"""Find where a failing point of the stability grid breaks its energy balance.

Steps one point of the stability cell as `hybrid.run` does (steps cut at the frame times)
and stops at the first step whose contact energy rises by more than a threshold, naming the
contact group that made it: its point and bodies, its penetration, tributary length and
contact segment before and after the step.  A jump of one step that does not shrink with
dt is no time-step instability but a discontinuity of the contact's stored energy
(docs/studies/stability.md, "Failures").

    python -m hybrid.study._stability_jump '{"p_n": 100}' 3.0 [dt_safety]
"""

import json
import sys

__all__ = ["first_jump"]


def first_jump(point, threshold, dt_safety=None, t_end=None):
    """Step a grid point until the contact energy jumps by more than ``threshold`` in a step.

    Parameters
    ----------
    point : dict, values of the grid point (`hybrid.study._stability_grid.point_case`)
    threshold : float, µJ/m
    dt_safety : float, optional, ``[run] dt_safety`` (default the base case's)
    t_end : float, optional, µs (default the case's duration)

    Returns
    -------
    dict or None: ``t`` (µs, end of the step), ``step``, ``h`` (µs), ``jump`` (µJ/m, of the
    contact energy), ``balance`` (µJ/m, change of the balance in that step), ``rebuilt``,
    and the group that changed most: ``point`` (its index in its body), ``body``,
    ``other``, ``corner``, ``pen`` and ``len`` (µm, before and after), ``seg`` (before,
    after), ``vertex``, ``energy`` (µJ/m, before and after).  None if no step jumps.
    """
    import numpy as np

    from ..case import load_case
    from ..integrate import energies, step
    from ..laws.mohr_coulomb import MC_HIST_LEN, MC_HIST_PEN, MC_HIST_SEG
    from ..scene import build_scene
    from ._stability_grid import point_case

    tables = point_case(point)
    if dt_safety is not None:
        tables["run"]["dt_safety"] = float(dt_safety)
    scene = build_scene(load_case(tables))
    m, s = scene.model, scene.state
    iface = m.interface
    run = tables["run"]
    end = run["duration"] if t_end is None else t_end
    frames = np.arange(0.0, end + 1e-12, run["output_interval"])
    prev = energies(m, s)
    for target in frames[1:]:
        while s.t < target - 1e-12 * max(1.0, target):
            h = min(s.dt, target - s.t)
            si = s.iface
            key0, hist0, nreb = si["grp_key"].copy(), si["grp_hist"].copy(), int(si["n_rebuilds"][0])
            step(m, s, h)
            e = energies(m, s)
            jump = e["contact"] - prev["contact"]
            if jump > threshold:
                law = iface.pair_law[iface.pt_group[si["grp_pt"]], iface.body_group[si["grp_body"]]]
                kn = iface.law_kn[law]
                en = 0.5 * kn * si["grp_hist"][:, MC_HIST_PEN] ** 2 * si["grp_hist"][:, MC_HIST_LEN]
                old = np.minimum(np.searchsorted(key0, si["grp_key"]), len(key0) - 1)
                had = key0[old] == si["grp_key"]
                en0 = np.where(had, 0.5 * kn * hist0[old, MC_HIST_PEN] ** 2 * hist0[old, MC_HIST_LEN], 0.0)
                g = int(np.argmax(en - en0))
                pt = int(si["grp_pt"][g])
                body = int(iface.pt_body[pt])
                o = int(old[g])
                was = (float(hist0[o, MC_HIST_PEN]), float(hist0[o, MC_HIST_LEN]), int(hist0[o, MC_HIST_SEG])) \
                    if had[g] else (0.0, 0.0, -1)
                return {"t": float(s.t), "step": int(s.step), "h": float(h), "jump": float(jump),
                        "balance": float(e["total"] - prev["total"]), "rebuilt": int(si["n_rebuilds"][0]) != nreb,
                        "point": pt - int(np.flatnonzero(iface.pt_body == body)[0]), "body": m.body_names[body],
                        "other": m.body_names[int(si["grp_body"][g])], "corner": bool(iface.pt_corner[pt]),
                        "pen": (was[0], float(si["grp_hist"][g, MC_HIST_PEN])),
                        "len": (was[1], float(si["grp_hist"][g, MC_HIST_LEN])),
                        "seg": (was[2], int(si["grp_hist"][g, MC_HIST_SEG])), "vertex": bool(si["grp_vtx"][g]),
                        "energy": (float(en0[g]), float(en[g]))}
            prev = e
    return None


if __name__ == "__main__":
    point = json.loads(sys.argv[1])
    out = first_jump(point, float(sys.argv[2]), float(sys.argv[3]) if len(sys.argv) > 3 else None)
    print(json.dumps(out, indent=1) if out else "no jump above the threshold")
