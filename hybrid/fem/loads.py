"""Edge loads of FEM bodies, validated and flattened for the step kernels.

Kinds: ``fix`` (components held at zero velocity), ``velocity`` (constant imposed velocity),
``velocity_table`` (piecewise linear in time), ``pressure`` (MPa, pushing into the body, a
follower load on the current edge).  A component given as ``None`` or ``"free"`` is left to
the dynamics.  A DOF imposed by several loads belongs to the first of them: it follows that
load and its reaction is counted there.
"""

import numpy as np

from hybrid.errors import CaseError
from hybrid.geometry import EDGES, edge_mask

__all__ = ["flatten_loads"]


def _free(c):
    return c is None or (isinstance(c, str) and c.lower() == "free")


def _table_rows(load, table):
    kind = load["kind"]
    val = load.get("value")
    if kind == "fix":
        comps = val if isinstance(val, (list, tuple)) else [val]
        bad = [c for c in comps if c not in ("x", "y")]
        if bad or not comps:
            raise CaseError('fix takes a list of "x", "y"', table=table, key="fix", value=val)
        return [[0.0, 0.0 if "x" in comps else None, 0.0 if "y" in comps else None]]
    if kind == "velocity":
        if not isinstance(val, (list, tuple)) or len(val) != 2:
            raise CaseError("velocity takes [vx, vy] (m/s, or \"free\")", table=table,
                            key="velocity", value=val)
        return [[0.0] + [None if _free(c) else float(c) for c in val]]
    if kind == "velocity_table":
        if not isinstance(val, (list, tuple)) or not val:
            raise CaseError("velocity_table takes rows [t, vx, vy]", table=table,
                            key="velocity_table", value=val)
        rows = []
        for r in val:
            if not isinstance(r, (list, tuple)) or len(r) != 3:
                raise CaseError("each velocity_table row is [t, vx, vy]", table=table,
                                key="velocity_table", value=r)
            rows.append([float(r[0])] + [None if _free(c) else float(c) for c in r[1:]])
        ts = [r[0] for r in rows]
        if any(b <= a for a, b in zip(ts[:-1], ts[1:])):
            raise CaseError("velocity_table times must increase", table=table,
                            key="velocity_table", value=val)
        for c in (1, 2):
            col = [r[c] is None for r in rows]
            if any(col) and not all(col):
                raise CaseError("a velocity_table component must be free in every row or "
                                "in none", table=table, key="velocity_table", value=val)
        return rows
    raise CaseError(f"load kind {kind!r} is not supported on FEM bodies (fix, velocity, "
                    "velocity_table, pressure)", table=table, key=kind)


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
        table = f"loads[{load.get('index', row)}]"
        name = load.get("body")
        if name not in bodies:
            raise CaseError("unknown FEM body", table=table, key="body", value=name)
        b = bodies[name]
        edge = load.get("edge")
        if edge not in EDGES:
            raise CaseError(f"edge must be one of {EDGES}", table=table, key="edge", value=edge)
        if b["periodic"] and edge in ("left", "right"):
            raise CaseError("a body spanning the period has no left or right edge",
                            table=table, key="edge", value=edge)
        x0, y0, x1, y1 = b["bbox"]
        mask = edge_mask(b["X"], edge, (x0, y0), (x1, y1), 0.5 * b["spacing"])
        nodes = b["offset"] + np.flatnonzero(mask)
        nodes = nodes[np.isin(nodes, b["facets"])]  # loads act on the outer boundary
        if len(nodes) == 0:
            raise CaseError("no node on this edge", table=table, key="edge", value=edge)
        if load["kind"] == "pressure":
            try:
                p = float(load["value"])
            except (TypeError, ValueError):
                raise CaseError("pressure takes a number (MPa)", table=table, key="pressure",
                                value=load.get("value"))
            f = b["facets"]
            on = np.isin(f[:, 0], nodes) & np.isin(f[:, 1], nodes)
            if not on.any():
                raise CaseError("no boundary facet on this edge", table=table, key="edge",
                                value=edge)
            pf.append(f[on])
            pv.append(np.full(on.sum(), p))
            pr.append(np.full(on.sum(), row, np.int64))
            p_rows.append(row)
            continue
        rows = _table_rows(load, table)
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
