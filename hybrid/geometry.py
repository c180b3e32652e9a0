"""Plane polygon geometry: the one home of the helpers every part of the package uses.

Pure numpy functions on ``(n, 2)`` float arrays of vertices (µm), each vertex listed once (the
first is not repeated at the end). Polygons are counter-clockwise unless said otherwise;
signed quantities are positive for counter-clockwise polygons.

The arithmetic of each function is the one whose results are stored (generated samples, the
rigid bodies' masses): changing the order of an operation here changes the bits of results.

* :func:`polygon_area`: the shoelace formula as two dot products (the generators'
  arithmetic: the grain areas and scales of ``hybrid/generate/`` come from it).
* :func:`polygon_centroid`: the shoelace centroid, without a change of origin (the Fourier
  debris' fallback centre).
* :func:`polygon_mass_properties`: area, centroid and polar second moment about the centroid,
  computed about the vertices' mean (the rigid bodies' masses and inertias).
* :func:`triangle_area`: signed areas of many triangles at once.
* :func:`points_in_polygon`: even-odd test of many points.
* :func:`polygon_defect`: the simplicity test of the case loader
  (edges that cross *or touch*, an edge folding back onto the next one).
* :func:`min_image`: minimum-image differences along a periodic axis.
* :func:`edge_mask`: the points on an edge of a box (the edge loads of FEM and meshfree
  bodies).
"""

import numpy as np

__all__ = [
    "cross2",
    "polygon_area",
    "shape_polygon",
    "polygon_centroid",
    "polygon_mass_properties",
    "triangle_area",
    "points_in_polygon",
    "polygon_defect",
    "min_image",
    "edge_mask",
]

#: points times edges above which :func:`points_in_polygon` works in blocks of points
_BLOCK = 1 << 20


def cross2(a, b):
    """z-component of the cross product of 2-vectors along the last axis, broadcasting.

    Parameters
    ----------
    a, b : (..., 2) float

    Returns
    -------
    (...) float
    """
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def polygon_area(p):
    """Signed area of a polygon: positive when counter-clockwise.

    Parameters
    ----------
    p : (n, 2) float, µm

    Returns
    -------
    float, µm^2
    """
    p = np.asarray(p, dtype=float)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def shape_polygon(shape):
    """Vertices of a normalised case shape (polygon, rectangle or disc), counter-clockwise.

    Parameters
    ----------
    shape : dict
        ``{"kind": "polygon", "vertices": [[x, y], ...]}``, ``{"kind": "rectangle",
        "bounds": [x0, y0, x1, y1]}`` or ``{"kind": "disc", "center": [x, y], "radius": r,
        "sides": n}`` (the forms of ``load_case``, docs/case-format.md).

    Returns
    -------
    (n, 2) float, µm, C-contiguous.  A disc is the regular n-gon inscribed in the circle.
    """
    kind = shape["kind"]
    if kind == "polygon":
        v = np.asarray(shape["vertices"], dtype=np.float64)
    elif kind == "rectangle":
        x0, y0, x1, y1 = (float(b) for b in shape["bounds"])
        v = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    elif kind == "disc":
        n = int(shape["sides"])
        a = 2.0 * np.pi * np.arange(n) / n
        c = np.asarray(shape["center"], dtype=np.float64)
        v = c + float(shape["radius"]) * np.column_stack([np.cos(a), np.sin(a)])
    else:
        raise ValueError(f"no polygon for shape kind {kind!r}")
    if polygon_area(v) < 0:
        v = v[::-1].copy()
    return np.ascontiguousarray(v)


def polygon_centroid(p):
    """Centroid of a polygon of non-zero area (either orientation).

    Parameters
    ----------
    p : (n, 2) float, µm

    Returns
    -------
    (2,) float, µm
    """
    p = np.asarray(p, dtype=float)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    return np.array([((x + xn) * cr).sum(), ((y + yn) * cr).sum()]) / (3.0 * cr.sum())


def polygon_mass_properties(v):
    """Exact area, centroid and polar second moment about the centroid of a polygon.

    The sums are taken about the mean of the vertices (the formulas lose digits far from the
    origin), then the centroid is moved back.

    Parameters
    ----------
    v : (n, 2) float, µm, counter-clockwise

    Returns
    -------
    area : float, µm^2
    centroid : (2,) float, µm
    j_c : float, µm^4
        Polar second moment of area about the centroid; the moment of inertia per unit
        thickness is ``density * j_c``.
    """
    v = np.asarray(v, dtype=float)
    o = v.mean(axis=0)
    p = v - o
    x0, y0 = p[:, 0], p[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    cross = x0 * y1 - x1 * y0
    area = 0.5 * cross.sum()
    cx = ((x0 + x1) * cross).sum() / (6.0 * area)
    cy = ((y0 + y1) * cross).sum() / (6.0 * area)
    j_o = (cross * (x0 * x0 + x0 * x1 + x1 * x1 + y0 * y0 + y0 * y1 + y1 * y1)).sum() / 12.0
    j_c = j_o - area * (cx * cx + cy * cy)
    return float(area), np.array([cx, cy]) + o, float(j_c)


def triangle_area(p, q, r):
    """Signed areas of triangles ``p -> q -> r``: positive when counter-clockwise.

    Parameters
    ----------
    p, q, r : (..., 2) float, µm

    Returns
    -------
    (...) float, µm^2
    """
    return 0.5 * cross2(q - p, r - p)


def points_in_polygon(p, v):
    """Even-odd test: which points lie inside the polygon.

    A point exactly on an edge may fall either way; a horizontal edge never counts.

    Parameters
    ----------
    p : (n, 2) float, µm, the points
    v : (m, 2) float, µm, the polygon (either orientation)

    Returns
    -------
    (n,) bool
    """
    p = np.asarray(p, dtype=float).reshape(-1, 2)
    v = np.asarray(v, dtype=float)
    a, b = v, np.roll(v, -1, axis=0)
    out = np.empty(len(p), dtype=bool)
    step = max(1, _BLOCK // max(1, len(v)))
    for s in range(0, len(p), step):
        x, y = p[s:s + step, 0:1], p[s:s + step, 1:2]
        cross = (a[:, 1] > y) != (b[:, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        out[s:s + step] = np.count_nonzero(cross & (x < xi), axis=1) % 2 == 1
    return out


def _orient(ax, ay, bx, by, cx, cy):
    """Sign of the turn a -> b -> c (cross product), elementwise."""
    return np.sign((bx - ax) * (cy - ay) - (by - ay) * (cx - ax))


def _on_segment(ax, ay, bx, by, px, py):
    """Whether a point p known to be collinear with a-b lies within its bounding box."""
    return ((np.minimum(ax, bx) <= px) & (px <= np.maximum(ax, bx))
            & (np.minimum(ay, by) <= py) & (py <= np.maximum(ay, by)))


def polygon_defect(v):
    """The first reason a polygon is not simple, or None.

    Edge ``i`` runs from vertex ``i`` to vertex ``i + 1``. Two non-adjacent edges are a defect
    when they cross or touch (a vertex on the other edge); two adjacent edges only when the
    second folds back onto the first.

    Parameters
    ----------
    v : (n, 2) float, µm, n >= 3, no two consecutive vertices equal

    Returns
    -------
    None, or ``("fold", i, k)`` (edge k folds back onto edge i) or ``("cross", i, j)``
    (edges i and j intersect), the first found with i increasing.
    """
    p = np.asarray(v, dtype=float)
    q = np.roll(p, -1, axis=0)
    n = len(p)
    ax, ay, bx, by = p[:, 0], p[:, 1], q[:, 0], q[:, 1]
    for i in range(n):
        k = (i + 1) % n
        ex, ey = bx[i] - ax[i], by[i] - ay[i]
        fx, fy = bx[k] - ax[k], by[k] - ay[k]
        if ex * fy - ey * fx == 0.0 and ex * fx + ey * fy < 0.0:
            return ("fold", i, k)
        j = np.arange(i + 2, n if i > 0 else n - 1)
        if len(j) == 0:
            continue
        cx, cy, dx, dy = ax[j], ay[j], bx[j], by[j]
        o1 = _orient(ax[i], ay[i], bx[i], by[i], cx, cy)
        o2 = _orient(ax[i], ay[i], bx[i], by[i], dx, dy)
        o3 = _orient(cx, cy, dx, dy, ax[i], ay[i])
        o4 = _orient(cx, cy, dx, dy, bx[i], by[i])
        hit = (o1 * o2 < 0) & (o3 * o4 < 0)
        hit |= (o1 == 0) & _on_segment(ax[i], ay[i], bx[i], by[i], cx, cy)
        hit |= (o2 == 0) & _on_segment(ax[i], ay[i], bx[i], by[i], dx, dy)
        hit |= (o3 == 0) & _on_segment(cx, cy, dx, dy, ax[i], ay[i])
        hit |= (o4 == 0) & _on_segment(cx, cy, dx, dy, bx[i], by[i])
        if hit.any():
            return ("cross", i, int(j[np.argmax(hit)]))
    return None


def min_image(dx, period):
    """Minimum-image differences along a periodic axis: into ``[-period/2, period/2)``.

    Parameters
    ----------
    dx : array of float, µm
    period : float, µm; 0 (or less) for an axis that is not periodic (``dx`` returned as is)

    Returns
    -------
    array of float, µm, the shape of ``dx``
    """
    if period > 0.0:
        return dx - period * np.floor(dx / period + 0.5)
    return dx


#: the edges of a box :func:`edge_mask` knows
EDGES = ("top", "bottom", "left", "right")


def edge_mask(x, edge, lo, hi, tol):
    """Points within ``tol`` of an edge of the box ``[lo, hi]``, on its inner side.

    The rule of the edge loads of FEM and meshfree bodies: ``y <= lo_y + tol`` at the bottom,
    ``y >= hi_y - tol`` at the top, ``x <= lo_x + tol`` left, ``x >= hi_x - tol`` right.

    Parameters
    ----------
    x : (n, 2) float, µm
        The points (nodes or boundary points of one body, inside its box).
    edge : {"top", "bottom", "left", "right"}
    lo, hi : (2,) float, µm
        The box's lower-left and upper-right corners (the body's bounding box).
    tol : float, µm
        How far from the edge a point may lie (half the distance between neighbouring nodes).

    Returns
    -------
    (n,) bool
    """
    if edge == "bottom":
        return x[:, 1] <= lo[1] + tol
    if edge == "top":
        return x[:, 1] >= hi[1] - tol
    if edge == "left":
        return x[:, 0] <= lo[0] + tol
    if edge == "right":
        return x[:, 0] >= hi[0] - tol
    raise ValueError(f"unknown edge {edge!r} (edges: {', '.join(EDGES)})")
