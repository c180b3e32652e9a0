"""Meshes of FEM bodies: graded rectangles made here, or any meshio-readable file.

A mesh is returned as ``(points, cells, cell_kind)``: points ``(N, 2)`` float (µm), cells
``(n_cells, 3)`` (``"triangle"``) or ``(n_cells, 4)`` (``"quad"``) int64, counter-clockwise.

Graded rectangles are built row by row from the graded edge: row ``k`` lies at distance
``t_k`` from that edge and carries nodes at spacing ``h_k`` along it, with
``h_{k+1} = min(ratio * h_k, max_spacing)`` and ``t_{k+1} = t_k + h_k`` (rows are stretched
uniformly so the last row lands on the opposite edge).  Triangles join two consecutive rows by
a zipper that always advances the row lagging behind in x, so every triangle is valid and,
for ratios up to ~1.5, well shaped.  Quads need the same node count in every row: a graded
quad mesh is graded across the rows only (uniform spacing along them, equal to the finest).
"""

import numpy as np

from hybrid.errors import CaseError

__all__ = ["rectangle_mesh", "read_mesh", "row_coordinates", "orient_ccw"]


def row_coordinates(length, h0, ratio, max_spacing):
    """Row positions from a graded edge and the node spacing along each row.

    Parameters
    ----------
    length : float, µm
        Distance from the graded edge to the opposite edge.
    h0 : float, µm
        Spacing at the graded edge.
    ratio : float
        Growth of the spacing from one row to the next (1 = uniform).
    max_spacing : float, µm
        Cap of the spacing.

    Returns
    -------
    t : (n_rows,) float, µm
        Distance of each row from the graded edge, ``t[0] = 0``, ``t[-1] = length``.
        The sum of the gaps is corrected to ``length`` in proportion to their squares, so
        the fine rows keep their spacing.
    h : (n_rows,) float, µm
        Target node spacing along each row.
    """
    gaps = [h0]
    while sum(gaps) < length:
        gaps.append(min(gaps[-1] * ratio, max_spacing))
    # n gaps overshoot, n - 1 undershoot: keep the closer, then correct the sum by
    # stretching the gaps in proportion to their square (the coarse rows absorb it, the
    # graded edge keeps its spacing)
    if len(gaps) > 1 and sum(gaps) - length > length - sum(gaps[:-1]):
        gaps = gaps[:-1]
    g = np.array(gaps, float)
    g += (length - g.sum()) * g * g / np.sum(g * g)
    t = np.concatenate([[0.0], np.cumsum(g)])
    t[-1] = length
    hs = np.concatenate([g, g[-1:]])
    return t, hs


def _zipper(ia, xa, ib, xb):
    """Triangles between row a (below) and row b (above), both sorted by x.

    Returns (n, 3) int64, counter-clockwise when a is below b.
    """
    tris = []
    i, j = 0, 0
    na, nb = len(ia), len(ib)
    while i < na - 1 or j < nb - 1:
        if j == nb - 1 or (i < na - 1 and xa[i + 1] + xa[i] <= xb[j + 1] + xb[j]):
            tris.append((ia[i], ia[i + 1], ib[j]))
            i += 1
        else:
            tris.append((ia[i], ib[j + 1], ib[j]))
            j += 1
    return np.array(tris, np.int64)


def rectangle_mesh(bounds, spacing, cell_kind, grade_edge=None, ratio=1.0, max_spacing=None):
    """Structured (optionally graded) mesh of a rectangle.

    Parameters
    ----------
    bounds : (4,) float, µm
        ``[x0, y0, x1, y1]``.
    spacing : float, µm
        Node spacing (at the graded edge if ``grade_edge`` is set).
    cell_kind : {"triangle", "quad"}
    grade_edge : {None, "bottom", "top", "left", "right"}
        Edge where the spacing is ``spacing``; it grows by ``ratio`` per row away from it.
    ratio : float
        Growth per row (>= 1).
    max_spacing : float, µm, optional
        Cap of the spacing (default: no cap).

    Returns
    -------
    points : (N, 2) float, µm
    cells : (n_cells, 3 or 4) int64, counter-clockwise
    """
    x0, y0, x1, y1 = (float(v) for v in bounds)
    if grade_edge in (None, "bottom", "top"):
        along, across = (x0, x1), (y0, y1)
    else:
        along, across = (y0, y1), (x0, x1)
    la, lc = along[1] - along[0], across[1] - across[0]
    if grade_edge is None:
        ratio = 1.0
    t, h = row_coordinates(lc, spacing, ratio, max_spacing or np.inf)
    if cell_kind == "quad":
        n_al = max(1, int(round(la / spacing)))
        s = np.linspace(0.0, la, n_al + 1)
        ss, tt = np.meshgrid(s, t)
        st = np.column_stack([ss.ravel(), tt.ravel()])
        n_r = len(t)
        idx = np.arange(n_r * (n_al + 1)).reshape(n_r, n_al + 1)
        cells = np.column_stack([idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(),
                                 idx[1:, 1:].ravel(), idx[1:, :-1].ravel()]).astype(np.int64)
    else:
        pts, rows = [], []
        n = 0
        for tk, hk in zip(t, h):
            n_al = max(1, int(round(la / hk)))
            s = np.linspace(0.0, la, n_al + 1)
            pts.append(np.column_stack([s, np.full_like(s, tk)]))
            rows.append((np.arange(n, n + len(s)), s))
            n += len(s)
        st = np.vstack(pts)
        cells = np.vstack([_zipper(ra[0], ra[1], rb[0], rb[1])
                           for ra, rb in zip(rows[:-1], rows[1:])])
    # map (s along, t from the graded edge) to (x, y)
    s, tt = st[:, 0], st[:, 1]
    if grade_edge in (None, "bottom"):
        p = np.column_stack([x0 + s, y0 + tt])
    elif grade_edge == "top":
        p = np.column_stack([x0 + s, y1 - tt])
    elif grade_edge == "left":
        p = np.column_stack([x0 + tt, y0 + s])
    else:
        p = np.column_stack([x1 - tt, y0 + s])
    return p, orient_ccw(p, cells)


def orient_ccw(points, cells):
    """Return cells reordered counter-clockwise (signed area > 0)."""
    cells = np.asarray(cells, np.int64).copy()
    a = points[cells[:, 0]]
    b = points[cells[:, 1]]
    c = points[cells[:, 2]]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    flip = area < 0
    cells[flip] = cells[flip, ::-1]
    return cells


def read_mesh(path, cell_kind, table=None):
    """Read a 2D mesh with meshio, keeping the cells of one kind.

    Parameters
    ----------
    path : str
        Any meshio-readable file (.msh, .xdmf, .vtu, ...).
    cell_kind : {"triangle", "quad"}
        ``triangle6`` / ``quad9`` / ``quad8`` cells are reduced to their corners.
    table : str, optional
        Case table named in errors.

    Returns
    -------
    points : (N, 2) float, µm (unused points removed)
    cells : (n_cells, 3 or 4) int64, counter-clockwise
    """
    import contextlib
    import io
    import os

    import meshio

    if not os.path.isfile(path):
        raise CaseError("mesh file does not exist", table=table, key="mesh", value=path)
    said = io.StringIO()  # meshio prints its readers' failures and warnings (missing gmsh tags)
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            m = meshio.read(path)
    except (Exception, SystemExit) as exc:  # meshio raises many kinds, and exits when no
        # reader of the file's extension takes it
        detail = " ".join(said.getvalue().split()) or str(exc)
        raise CaseError(f"mesh file cannot be read ({detail})", table=table, key="mesh",
                        value=path) from None
    names = {"triangle": ("triangle", "triangle6"), "quad": ("quad", "quad8", "quad9")}[cell_kind]
    corners = 3 if cell_kind == "triangle" else 4
    blocks = [c.data[:, :corners] for c in m.cells if c.type in names]
    if not blocks:
        found = sorted({c.type for c in m.cells})
        raise CaseError(f"mesh has no {cell_kind} cells (found {found}); element P1/P2 need "
                        "triangles, Q1 needs quads", table=table, key="mesh", value=path)
    cells = np.vstack(blocks).astype(np.int64)
    pts = np.asarray(m.points, float)[:, :2]
    used = np.unique(cells)
    remap = np.full(len(pts), -1, np.int64)
    remap[used] = np.arange(len(used))
    pts = pts[used].copy()
    cells = remap[cells]
    return pts, orient_ccw(pts, cells)
