"""Cells of the deformable groups of a result file (``/nodes/<group>/cells``).

A component numbers the nodes of all its bodies together; a result file numbers those of
each group (its bodies concatenated in body order).  :func:`group_cells` maps a component's
cells to the groups; :func:`linear_cells` and :func:`unwrap_cells` serve the readers
(export, figures).  Cell types and node orders are meshio's: ``"triangle"`` (P1 elements,
meshfree background triangles), ``"quad"`` (Q1), ``"triangle6"`` (P2: three corners, then
the mid-side nodes of the edges 0-1, 1-2, 2-0).
"""

import numpy as np

from hybrid.geometry import min_image

__all__ = ["group_cells", "linear_cells", "unwrap_cells", "orient_ccw", "CELL_TYPES"]

#: nodes per cell of each cell type a result file may hold
CELL_TYPES = {"triangle": 3, "quad": 4, "triangle6": 6}

# linear triangles covering each cell type (node positions within the cell)
_SPLIT = {
    "triangle": np.array([[0, 1, 2]]),
    "quad": np.array([[0, 1, 2], [0, 2, 3]]),
    "triangle6": np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]]),
}


def linear_cells(cell_type, cells, keep_quads=False):
    """Cells as linear triangles (or quads, with ``keep_quads``), counter-clockwise kept.

    Parameters
    ----------
    cell_type : {"triangle", "quad", "triangle6"}
    cells : (C, k) int64

    Returns
    -------
    cell_type : str, "triangle" or "quad"
    cells : (C', 3 or 4) int64
    parent : (C',) int64, the input cell each output cell comes from
    """
    cells = np.asarray(cells, np.int64).reshape(-1, CELL_TYPES[cell_type])
    if cell_type == "quad" and keep_quads:
        return "quad", cells, np.arange(len(cells))
    s = _SPLIT[cell_type]
    out = cells[:, s].reshape(-1, 3)
    return "triangle", out, np.repeat(np.arange(len(cells)), len(s))


def unwrap_cells(x, cells, period):
    """Corner positions of every cell, each corner the minimum image in x of the first.

    A cell of a periodic body that crosses the seam (its corners on both ends of the
    period) is drawn whole, sticking out past the right end.

    Parameters
    ----------
    x : (N, 2) float, µm, node positions
    cells : (C, k) int64
    period : float, µm, 0 or None for none

    Returns
    -------
    (C, k, 2) float, µm
    """
    p = x[cells].copy()
    if period:
        p[:, 1:, 0] = p[:, :1, 0] + min_image(p[:, 1:, 0] - p[:, :1, 0], float(period))
    return p


# node order of each cell type with its orientation reversed
_REVERSE = {"triangle": [0, 2, 1], "quad": [0, 3, 2, 1], "triangle6": [0, 2, 1, 5, 4, 3]}


def orient_ccw(cell_type, cells, x, period=None):
    """The cells with their corners counter-clockwise in the configuration ``x``.

    Parameters
    ----------
    cell_type : {"triangle", "quad", "triangle6"}
    cells : (C, k) int64
    x : (N, 2) float, µm
    period : float or None, µm

    Returns
    -------
    (C, k) int64, a copy
    """
    cells = np.array(cells, np.int64)
    if not len(cells):
        return cells
    p = unwrap_cells(x, cells[:, :3], period)
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    cw = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] < 0
    cells[cw] = cells[cw][:, _REVERSE[cell_type]]
    return cells


def group_cells(group_nodes, blocks, node_body, body_names):
    """A component's cells per group, in each group's node numbering.

    Parameters
    ----------
    group_nodes : dict of str -> (N,) int64
        Component node indices of each group's nodes, in the group's order.
    blocks : list of (str, (C, k) int64)
        Cell type and cells (component node indices); a cell belongs to the group of its
        first node.
    node_body : (n,) int64
        Component-local body index of every node (bodies numbered in node order).
    body_names : list of str
        Component-local body names.

    Returns
    -------
    dict of str -> dict
        ``cells`` (C, k) int64, ``cell_type`` str, ``body`` (N,) int64 index into
        ``body_names`` (list of str, the group's bodies in order).  A group whose bodies mix
        cell types gets linear triangles throughout.
    """
    n = len(node_body)
    out = {}
    for g, idx in group_nodes.items():
        lut = np.full(n, -1, np.int64)
        lut[idx] = np.arange(len(idx))
        mine = []
        for ct, c in blocks:
            c = np.asarray(c, np.int64)
            c = lut[c[lut[c[:, 0]] >= 0]] if len(c) else c
            if len(c):
                mine.append((ct, c))
        if len({ct for ct, _ in mine}) > 1:
            mine = [linear_cells(ct, c)[:2] for ct, c in mine]
        ct = mine[0][0] if mine else "triangle"
        cells = np.vstack([c for _, c in mine]) if mine else np.zeros((0, CELL_TYPES[ct]), np.int64)
        bodies, local = np.unique(node_body[idx], return_inverse=True)
        out[g] = {"cells": np.ascontiguousarray(cells), "cell_type": ct,
                  "body": local.astype(np.int64), "body_names": [body_names[b] for b in bodies]}
    return out
