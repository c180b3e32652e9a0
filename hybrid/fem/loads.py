"""Edge loads of FEM bodies (normalised by :func:`hybrid.case.load_case`), flattened for
the step kernels.

Kinds: ``fix`` (components held at zero velocity), ``velocity`` (constant imposed velocity),
``velocity_table`` (piecewise linear in time), ``pressure`` (MPa, pushing into the body, a
follower load on the current edge).  A component given as ``None`` is left to the dynamics.
A DOF imposed by several loads (two edges share their corner nodes) belongs to the first of
them: it follows that load and its reaction is counted there.
"""

import numpy as np

from hybrid.errors import CaseError
from hybrid.geometry import edge_mask

__all__ = ["flatten_loads"]


def _table_rows(load):
    """Rows ``[t, vx, vy]`` (None: free) of a normalised kinematic load."""
    kind, val = load["kind"], load["value"]
    if kind == "fix":
        return [[0.0, 0.0 if "x" in val else None, 0.0 if "y" in val else None]]
    if kind == "velocity":
        return [[0.0] + list(val)]
    return [list(r) for r in val]  # velocity_table


def flatten_loads(loads, bodies, n_nodes):
    """Flatten loads into kernel arrays.

    Parameters
    ----------
    loads : list of (row, dict)
        ``row`` is the load's reaction row; dict ``{"index", "body", "edge", "kind", "value"}``.
    bodies : dict name -> dict
        ``{"X": (n_b, 2) reference positions of its nodes (global), "offset": first node,
        "bbox", "spacing" (distance between neighbouring nodes: the edge takes the
        boundary nodes within half of it), "facets": (nf, 3) global nodes (-1 mid for linear),
        "periodic": bool}``.
    n_nodes : int

    Returns
    -------
    dict of arrays: ``dof, dof_table, dof_row`` (imposed DOFs), ``tab_off, tab_t, tab_v``,
    ``kin_rows``, ``p_facets, p_value, p_row``, ``p_rows``.
    """
    dof, dof_table, dof_row = [], [], []
    tab_off, tab_t, tab_v = [0], [], []
    kin_rows, pf, pv, pr, p_rows = [], [], [], [], []
    taken = np.zeros(2 * n_nodes, bool)
    for row, load in loads:
        table = f"loads[{load['index']}]"
        b = bodies[load["body"]]
        edge = load["edge"]
        # whether a body spans the period is known once meshed (a mesh file's extent)
        if b["periodic"] and edge in ("left", "right"):
            raise CaseError("a body spanning the period has no left or right edge",
                            table=table, key="edge", value=edge)
        x0, y0, x1, y1 = b["bbox"]
        mask = edge_mask(b["X"], edge, (x0, y0), (x1, y1), 0.5 * b["spacing"])
        nodes = b["offset"] + np.flatnonzero(mask)
        nodes = nodes[np.isin(nodes, b["facets"])]  # loads act on the outer boundary
        if len(nodes) == 0:  # which nodes lie on an edge only the mesh tells
            raise CaseError("no node on this edge", table=table, key="edge", value=edge)
        if load["kind"] == "pressure":
            f = b["facets"]
            on = np.isin(f[:, 0], nodes) & np.isin(f[:, 1], nodes)
            if not on.any():  # which facets lie on an edge only the mesh tells
                raise CaseError("no boundary facet on this edge", table=table, key="edge",
                                value=edge)
            pf.append(f[on])
            pv.append(np.full(on.sum(), load["value"]))
            pr.append(np.full(on.sum(), row, np.int64))
            p_rows.append(row)
            continue
        rows = _table_rows(load)
        kin_rows.append(row)
        for c in (0, 1):
            if rows[0][c + 1] is None:
                continue
            k = len(tab_off) - 1
            tab_t.extend(r[0] for r in rows)
            tab_v.extend(r[c + 1] for r in rows)
            tab_off.append(len(tab_t))
            d = 2 * nodes + c
            d = d[~taken[d]]
            taken[d] = True
            dof.append(d)
            dof_table.append(np.full(len(d), k, np.int64))
            dof_row.append(np.full(len(d), row, np.int64))

    def cat(lst, dtype, shape=(0,)):
        return np.ascontiguousarray(np.concatenate(lst).astype(dtype)) if lst else np.zeros(shape, dtype)

    return {
        "dof": cat(dof, np.int64), "dof_table": cat(dof_table, np.int64),
        "dof_row": cat(dof_row, np.int64), "tab_off": np.array(tab_off, np.int64),
        "tab_t": np.array(tab_t, float), "tab_v": np.array(tab_v, float),
        "kin_rows": np.array(kin_rows, np.int64),
        "p_facets": cat(pf, np.int64, (0, 3)).reshape(-1, 3),
        "p_value": cat(pv, float), "p_row": cat(pr, np.int64),
        "p_rows": np.array(p_rows, np.int64),
    }
