"""What ``hybrid study stability`` measures on a result file, and its pass criteria.

The penetration is measured on the saved frames: the result file holds the bodies' motion
(rigid positions and angles, deformable node displacements) but not the contacts' depths,
so the boundary points of every frame are put back where the run had them and every point
is tested against every body its group interacts with (`hybrid.kernels.overlap`, the same
test as the scene's overlap check at t = 0).  A peak between two frames is not seen: the
largest depth of the run would need the step loop to record it (docs/studies/stability.md,
"What the result files lack").  Numpy, h5py and the scene are imported where they are used.
"""

import math

__all__ = ["ENERGY_TOL", "PENETRATION_TOL", "frame_points", "frame_penetration", "file_finite", "classify", "CRITERIA"]

#: largest energy balance error of a passing point (max |balance change| / max energy)
ENERGY_TOL = 0.01
#: largest penetration of a passing point, in node spacings
PENETRATION_TOL = 0.5
#: the criteria, in the order they are checked (the first failing one is reported)
CRITERIA = ("run", "finite", "energy", "penetration")


def _point_rows(model, state, f):
    """Per component: how to put its boundary points back at a frame.

    Returns a list of ``(component index, kind, data)``: rigid components take their
    bodies' ``(x, y, angle)`` rows (``data`` the body names); deformable ones the
    displacement of the field node at each boundary point (``data`` = ``[(group, point
    rows, node rows)]``), matched by the reference position within the point's own body
    (a boundary point of the FEM and meshfree components is a field node; grains that meet
    at a vertex have nodes at the same place).
    """
    import numpy as np
    from scipy.spatial import cKDTree

    out = []
    x0 = state.iface["x"]
    pt_body = model.interface.pt_body
    for ci, comp in enumerate(model.components):
        sl = slice(comp.point_offset, comp.point_offset + comp.n_boundary)
        if not comp.deformable:
            out.append((ci, "rigid", list(comp.body_names)))
            continue
        pts = x0[sl]
        names = np.array([model.body_names[b] for b in pt_body[sl]])
        left = np.ones(len(pts), bool)
        parts = []
        for group in comp.node_reference():
            g = f[f"nodes/{group}"]
            ref = g["reference_position"][:]
            node_name = np.array([n.decode() if isinstance(n, bytes) else str(n) for n in g["body_names"][:]])[g["body"][:]]
            tol = 1e-9 * max(1.0, float(np.abs(ref).max()))
            near = cKDTree(ref).query_ball_point(pts, tol)
            rows, nodes = [], []
            for k in np.flatnonzero(left):  # set-up, once per file: a loop over points is fine here
                same = [j for j in near[k] if node_name[j] == names[k]]
                if same:
                    rows.append(k)
                    nodes.append(same[0])
            rows = np.array(rows, np.int64)
            left[rows] = False
            parts.append((group, rows, np.array(nodes, np.int64)))
        if left.any():
            k = int(np.flatnonzero(left)[0])
            raise ValueError(f"boundary point {k} of the {comp.kind} component at {pts[k]} is not a "
                             "field node of its body in the result file: its frames cannot be put back")
        out.append((ci, "deformable", parts))
    return out


def frame_points(path):
    """The boundary points of every saved frame, where the run had them.

    Parameters
    ----------
    path : str, a result file of `hybrid.run`

    Yields
    ------
    First ``(model, h)``: the scene built from the file's case and its smallest node
    spacing (µm); then, per frame, ``(t, x, active)``: time (µs), the interface's boundary
    points ``(n, 2)`` µm (rigid bodies placed by their saved position and angle, deformable
    ones at their field nodes' saved displacement) and ``(n,)`` bool, false on the points of
    grains the wear probe ejected.
    """
    import tomllib

    import h5py
    import numpy as np

    from ..case import load_case
    from ..scene import build_scene

    with h5py.File(path, "r", locking=False) as f:
        case = load_case(tomllib.loads(f.attrs["case"]))
        scene = build_scene(case)
        model, state = scene.model, scene.state
        h = min([b["node_spacing"] for b in case.bodies] + [g["node_spacing"] for g in case.generators])
        yield model, h
        if not model.interface.active:
            return
        plan = _point_rows(model, state, f)
        t = f["time"][:]
        for k in range(len(t)):
            x = np.empty_like(state.iface["x"])
            v = np.empty_like(x)
            active = np.ones(len(x), bool)
            for ci, kind, data in plan:
                comp, cs = model.components[ci], state.comp[ci]
                off = comp.point_offset
                sl = slice(off, off + comp.n_boundary)
                if kind == "rigid":
                    q = np.array([[*f[f"bodies/{b}/position"][k], f[f"bodies/{b}/angle"][k]] for b in data])
                    comp.boundary_kinematics(dict(cs, q=np.ascontiguousarray(q, np.float64)), x[sl], v[sl])
                    continue
                for group, rows, nodes in data:
                    g = f[f"nodes/{group}"]
                    x[off + rows] = g["reference_position"][:][nodes] + g["displacement"][k][nodes]
                    if "active" in g:
                        active[off + rows] = g["active"][k][nodes].astype(bool)
            yield float(t[k]), x, active


def frame_penetration(path):
    """Largest penetration of a boundary point into another body, at every saved frame.

    Parameters
    ----------
    path : str, a result file of `hybrid.run`

    Returns
    -------
    dict with ``time`` (F,) µs, ``depth`` (F,) µm (the deepest point of the frame, 0 when
    none is inside another body), ``where`` (F,) str (``"body A in body B"`` at the deepest
    point, ``""`` when none) and ``h`` (µm, the smallest node spacing of the case's bodies).
    A grain ejected by the wear probe (its nodes ``active`` false) is left out from then on:
    it is frozen and the detection ignores it.
    """
    import numpy as np

    from ..kernels.overlap import point_overlaps

    frames = frame_points(path)
    model, h = next(frames)
    iface = model.interface
    names = model.body_names
    time, depth, where = [], [], []
    for t, x, active in frames:
        keep = np.flatnonzero(active)
        new = np.full(len(x), -1, np.int64)
        new[keep] = np.arange(len(keep))
        seg = new[iface.seg]
        seg = np.ascontiguousarray(seg[(seg >= 0).all(axis=1)])
        other = np.empty(len(keep), np.int64)
        dk = np.empty(len(keep))
        point_overlaps(np.ascontiguousarray(x[keep]), seg, np.ascontiguousarray(iface.pt_body[keep]),
                       iface.body_group, iface.pair_law, iface.period, other, dk)
        time.append(t)
        if not np.isfinite(x[keep]).all() or not np.isfinite(dk).all():
            depth.append(math.nan)
            where.append("")
            continue
        j = int(np.argmax(dk)) if len(dk) else 0
        depth.append(float(dk[j]) if len(dk) else 0.0)
        where.append(f"{names[iface.pt_body[keep[j]]]} in {names[other[j]]}" if len(dk) and dk[j] > 0 else "")
    return {"time": np.array(time), "depth": np.array(depth), "where": where, "h": h}


def file_finite(path):
    """Whether every energy, step, rigid position and node displacement of a result file is
    a finite number (a run the guard stopped keeps only good frames, so its failure is in
    its error, not here)."""
    import h5py
    import numpy as np

    ok = True

    def visit(name, obj):
        nonlocal ok
        if not ok or not isinstance(obj, h5py.Dataset) or obj.dtype.kind != "f":
            return
        top = name.split("/")[0]
        if top in ("energy", "timestep", "bodies", "time") or name.endswith("/displacement"):
            # dt_critical is inf while no spring bounds the step: only NaN counts there
            a = obj[()]
            ok = bool(np.all(~np.isnan(a))) if name.endswith("dt_critical") else bool(np.all(np.isfinite(a)))

    with h5py.File(path, "r", locking=False) as f:
        f.visititems(visit)
    return ok


def classify(row, energy_tol=ENERGY_TOL, penetration_tol=PENETRATION_TOL):
    """Pass or fail of one point, and the first criterion it fails.

    Parameters
    ----------
    row : dict
        ``status`` (``"done"``, ``"skipped"`` or ``"failed"``, `hybrid.sweep.run_points`),
        ``completed`` (bool), ``finite`` (bool: every energy and penetration of the file is a
        number), ``balance_error`` (fraction), ``penetration_over_h`` (depth / node spacing).
    energy_tol, penetration_tol : float
        The bounds (fraction, node spacings).

    Returns
    -------
    (bool, str): passed, and ``""`` or the failing criterion with its value
    (``"run: <error>"``, ``"finite: ..."``, ``"energy: 0.034 > 0.01"``,
    ``"penetration: 0.61 h > 0.5 h"``).
    """
    if row.get("status") == "failed" or not row.get("completed", False):
        err = row.get("error") or "the run did not complete"
        return False, f"run: {err}"
    if not row.get("finite", False):
        return False, "finite: a non-finite energy, position or depth in the result file"
    e = row.get("balance_error", math.nan)
    if not (abs(e) <= energy_tol):
        return False, f"energy: {e:.3g} > {energy_tol:g}"
    p = row.get("penetration_over_h", math.nan)
    if not (p <= penetration_tol):
        return False, f"penetration: {p:.3g} h > {penetration_tol:g} h"
    return True, ""
