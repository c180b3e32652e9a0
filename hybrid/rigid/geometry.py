"""Polygon geometry for rigid bodies: boundary points and triangles.

All functions are pure and work on ``(n, 2)`` float arrays of counter-clockwise vertices (µm).
Outlines, area, mass properties and the point-in-polygon test are those of `hybrid/geometry.py`.
"""

import numpy as np

__all__ = [
    "sample_contour",
    "sample_chain",
    "triangulate_polygon",
]


def sample_chain(p0, p1, spacing):
    """Points from ``p0`` (included) towards ``p1`` (excluded) at about ``spacing``.

    Returns
    -------
    (m, 2) float, µm, with m = ceil(|p1 - p0| / spacing) >= 1
    """
    p0 = np.asarray(p0, float)
    p1 = np.asarray(p1, float)
    m = max(1, int(np.ceil(np.linalg.norm(p1 - p0) / spacing - 1e-9)))
    s = np.arange(m)[:, None] / m
    return p0 + s * (p1 - p0)


def sample_contour(v, spacing):
    """Boundary points of a closed polygon, every vertex included, at about ``spacing``.

    Parameters
    ----------
    v : (n, 2) float, µm, counter-clockwise
    spacing : float, µm

    Returns
    -------
    points : (m, 2) float, µm, counter-clockwise
    segments : (m, 2) int64, local indices ``a, b`` (closed loop, material on the left)
    """
    pts = [sample_chain(v[i], v[(i + 1) % len(v)], spacing) for i in range(len(v))]
    pts = np.vstack(pts)
    m = len(pts)
    seg = np.column_stack([np.arange(m), (np.arange(m) + 1) % m]).astype(np.int64)
    return pts, seg


def _orient(p, q, r):
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])


def _segments_cross(p1, p2, q1, q2):
    d1 = _orient(q1, q2, p1)
    d2 = _orient(q1, q2, p2)
    d3 = _orient(p1, p2, q1)
    d4 = _orient(p1, p2, q2)
    return (d1 * d2 < 0) and (d3 * d4 < 0)


def triangulate_polygon(v):
    """Triangles of a simple polygon by ear clipping (for pictures and exports).

    Parameters
    ----------
    v : (n, 2) float, µm, counter-clockwise, simple

    Returns
    -------
    (n - 2, 3) int64 vertex indices, counter-clockwise
    """
    v = np.asarray(v, float)
    left = list(range(len(v)))
    tri = []
    scale = float(np.max(np.ptp(v, axis=0))) ** 2 if len(v) else 1.0
    while len(left) > 3:
        m = len(left)
        for i in range(m):
            a, b, c = left[i - 1], left[i], left[(i + 1) % m]
            if _orient(v[a], v[b], v[c]) <= 1e-14 * scale:
                continue  # reflex or flat corner: not an ear
            others = [j for j in left if j not in (a, b, c)]
            p = v[others]
            inside = ((_orient(v[a], v[b], p.T) >= 0) & (_orient(v[b], v[c], p.T) >= 0)
                      & (_orient(v[c], v[a], p.T) >= 0))
            if not np.any(inside):
                tri.append((a, b, c))
                del left[i]
                break
        else:  # round-off on a nearly degenerate polygon: fan the rest
            tri.extend((left[0], left[k], left[k + 1]) for k in range(1, len(left) - 1))
            left = left[:3]
            break
    if len(left) == 3:
        tri.append(tuple(left))
    return np.array(tri, np.int64).reshape(-1, 3)


