"""``[[loads]]`` on meshfree bodies (normalised by :func:`hybrid.case.load_case`) turned into
flat arrays the kernels read."""

import numpy as np

from hybrid.errors import CaseError
from hybrid.geometry import edge_mask

__all__ = ["compile_loads"]


def compile_loads(loads, bodies, node_X, body_node, b_x, body_bnd, segments, seg_body):
    """Flat arrays of the loads.

    Parameters
    ----------
    loads : list of (int, dict)
        ``(index, load)`` as given to the component; row = position in this list.
    bodies : dict
        name -> (local body number, node_spacing, bbox lo (2,), bbox hi (2,)).
    node_X : (n, 2) float, µm
    body_node : (n_bodies + 1,) int64
    b_x : (n_b, 2) float, µm
    body_bnd : (n_bodies + 1,) int64
    segments : (n_s, 2) int64
        Global boundary-point indices.
    seg_body : (n_s,) int64

    Returns
    -------
    dict of arrays: ``free`` (n, 2) bool, ``imp_node``, ``imp_comp``, ``imp_table``,
    ``imp_load``, ``tab_ptr``, ``tab_t``, ``tab_v``, ``pres_seg``, ``pres_p``, ``pres_load``.
    """
    n = len(node_X)
    owner = np.full((n, 2), -1, dtype=np.int64)
    imp = []  # (node, comp, table, row)
    tables = []
    pres = []  # (seg, p, row)
    for row, (index, load) in enumerate(loads):
        table = f"loads[{index}]"
        bi, h, lo, hi = bodies[load["body"]]
        edge, kind, value = load["edge"], load["kind"], load["value"]
        sl = slice(body_node[bi], body_node[bi + 1])
        if kind == "pressure":
            sb = np.nonzero(seg_body == bi)[0]
            bm = edge_mask(b_x, edge, lo, hi, 0.5 * h)
            on = sb[bm[segments[sb, 0]] & bm[segments[sb, 1]]]
            if len(on) == 0:  # which segments lie on an edge only the sampled boundary tells
                raise CaseError("no boundary segment on this edge", table=table, key="edge", value=edge)
            pres.extend((s, value, row) for s in on)
            continue
        nodes = sl.start + np.nonzero(edge_mask(node_X[sl], edge, lo, hi, 0.5 * h))[0]
        if kind == "fix":
            rows = {c: [(0.0, 0.0)] for c in value}
        elif kind == "velocity":
            rows = {c: [(0.0, v)] for c, v in zip("xy", value) if v is not None}
        else:  # velocity_table: a column is free in every row or in none
            rows = {c: [(r[0], r[1 + ci]) for r in value]
                    for ci, c in enumerate("xy") if value[0][1 + ci] is not None}
        for c, rws in rows.items():
            ci = "xy".index(c)
            clash = nodes[owner[nodes, ci] >= 0]
            if len(clash):  # two edges share corner nodes (load_case refuses one edge twice)
                raise CaseError(f"component {c} of this edge is already imposed by loads[{loads[owner[clash[0], ci]][0]}]", table=table, key="edge", value=edge)
            owner[nodes, ci] = row
            tables.append(rws)
            imp.extend((i, ci, len(tables) - 1, row) for i in nodes)
    tab_ptr = np.zeros(len(tables) + 1, dtype=np.int64)
    if tables:
        np.cumsum([len(t) for t in tables], out=tab_ptr[1:])
    flat = [r for t in tables for r in t]
    imp_a = np.array(imp, dtype=np.int64).reshape(-1, 4)
    pres_a = np.array([(s, row) for s, _, row in pres], dtype=np.int64).reshape(-1, 2)
    return {
        "free": owner < 0,
        "imp_node": np.ascontiguousarray(imp_a[:, 0]),
        "imp_comp": np.ascontiguousarray(imp_a[:, 1]),
        "imp_table": np.ascontiguousarray(imp_a[:, 2]),
        "imp_load": np.ascontiguousarray(imp_a[:, 3]),
        "tab_ptr": tab_ptr,
        "tab_t": np.array([r[0] for r in flat], dtype=np.float64),
        "tab_v": np.array([r[1] for r in flat], dtype=np.float64),
        "pres_seg": np.ascontiguousarray(segments[pres_a[:, 0]]).reshape(-1, 2),
        "pres_p": np.array([p for _, p, _ in pres], dtype=np.float64),
        "pres_load": np.ascontiguousarray(pres_a[:, 1]),
    }
