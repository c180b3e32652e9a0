"""Reference geometry of one meshfree grain: contour, field nodes, triangulation, Gauss points.

All functions work on one body at set-up (Python and numpy are fine here: nothing of this
runs inside a time step).
"""

import numpy as np
from scipy.spatial import Delaunay

from hybrid.geometry import points_in_polygon

__all__ = [
    "contour_nodes",
    "interior_nodes",
    "triangulate",
    "gauss_points",
    "boundary_quadrature",
    "boundary_chains",
    "GAUSS_RULES",
]

#: triangle rules: barycentric coordinates (n, 3) and weights (n,) summing to 1
GAUSS_RULES = {
    1: (np.array([[1 / 3, 1 / 3, 1 / 3]]), np.array([1.0])),
    3: (
        np.array([[2 / 3, 1 / 6, 1 / 6], [1 / 6, 2 / 3, 1 / 6], [1 / 6, 1 / 6, 2 / 3]]),
        np.array([1 / 3, 1 / 3, 1 / 3]),
    ),
    6: (
        np.array(
            [
                [0.816847572980459, 0.091576213509771, 0.091576213509771],
                [0.091576213509771, 0.816847572980459, 0.091576213509771],
                [0.091576213509771, 0.091576213509771, 0.816847572980459],
                [0.108103018168070, 0.445948490915965, 0.445948490915965],
                [0.445948490915965, 0.108103018168070, 0.445948490915965],
                [0.445948490915965, 0.445948490915965, 0.108103018168070],
            ]
        ),
        np.array([0.109951743655322] * 3 + [0.223381589678011] * 3),
    ),
}


def contour_nodes(vertices, spacing):
    """Nodes on the closed contour, every vertex included, edges cut into equal pieces.

    Returns
    -------
    nodes : (n_b, 2) float, µm
        Counter-clockwise; node ``k`` and ``k + 1`` (cyclic) bound segment ``k``.
    """
    out = []
    n = len(vertices)
    for k in range(n):
        a, b = vertices[k], vertices[(k + 1) % n]
        m = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing - 1e-9)))
        s = np.arange(m)[:, None] / m
        out.append(a + s * (b - a))
    return np.ascontiguousarray(np.concatenate(out))


def _segment_distance(p, a, b):
    """Distance of points p (n, 2) to the segments a -> b (m, 2): (n,) minimum."""
    d = b - a
    ll = np.maximum(np.sum(d * d, axis=1), 1e-300)
    best = np.full(len(p), np.inf)
    for k in range(len(a)):
        t = np.clip(((p - a[k]) @ d[k]) / ll[k], 0.0, 1.0)
        q = a[k] + t[:, None] * d[k]
        best = np.minimum(best, np.hypot(p[:, 0] - q[:, 0], p[:, 1] - q[:, 1]))
    return best


def interior_nodes(vertices, spacing, coarsening=1.0, period=None):
    """Field nodes strictly inside the contour, on a square lattice of pitch ``spacing``.

    The lattice is anchored on the bounding box with a pitch that divides its sides, so a
    rectangle gets a regular grid that continues its contour nodes. Nodes closer than
    ``spacing / 2`` to the contour are dropped. With ``coarsening > 1`` the lattice is
    thinned greedily so that the local spacing grows linearly with the distance to the
    contour, up to ``coarsening * spacing``.

    Parameters
    ----------
    vertices : (n, 2) float, µm
    spacing : float, µm
    coarsening : float
        Largest interior spacing over ``spacing`` (1: uniform).
    period : float or None
        Period in x of a body spanning it (lattice points at x = x0 + period are dropped:
        they are the images of those at x0).

    Returns
    -------
    (n_i, 2) float, µm
    """
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    nx = max(1, int(np.ceil((hi[0] - lo[0]) / spacing - 1e-9)))
    ny = max(1, int(np.ceil((hi[1] - lo[1]) / spacing - 1e-9)))
    gx = lo[0] + (hi[0] - lo[0]) * np.arange(nx + 1) / nx
    gy = lo[1] + (hi[1] - lo[1]) * np.arange(ny + 1) / ny
    px, py = np.meshgrid(gx, gy)
    p = np.column_stack([px.ravel(), py.ravel()])
    if period is not None:
        tol = 1e-9 * spacing  # the left end's nodes are contour nodes, the right end's images
        p = p[(p[:, 0] > lo[0] + tol) & (p[:, 0] < lo[0] + period - tol)]
    p = p[points_in_polygon(p, vertices)]
    a, b = vertices, np.roll(vertices, -1, axis=0)
    if period is not None:  # the seam edges are not boundaries
        keep = ~(
            (np.abs(a[:, 0] - b[:, 0]) < 1e-12 * period)
            & (np.isclose(a[:, 0], lo[0]) | np.isclose(a[:, 0], hi[0]))
        )
        a, b = a[keep], b[keep]
    dist = _segment_distance(p, a, b)
    p, dist = p[dist > 0.5 * spacing], dist[dist > 0.5 * spacing]
    if coarsening > 1.0 and len(p):
        order = np.argsort(dist, kind="stable")
        p, dist = p[order], dist[order]
        local = np.minimum(spacing + 0.5 * (dist - spacing), coarsening * spacing)
        local = np.maximum(local, spacing)
        kept = []
        from scipy.spatial import cKDTree

        tree = cKDTree(p)
        taken = np.zeros(len(p), dtype=bool)
        for i in range(len(p)):
            if taken[i]:
                continue
            kept.append(i)
            for j in tree.query_ball_point(p[i], 0.99 * local[i]):
                if j != i:
                    taken[j] = True
        p = p[np.array(kept, dtype=np.int64)]
    return np.ascontiguousarray(p)


def _stable_delaunay(pts, vertices, period):
    """Delaunay simplices that do not depend on where the body is, or how it is turned.

    The nodes of a lattice are co-circular four by four, and Delaunay then picks a diagonal
    from the round-off of the absolute coordinates: a grain moved by 0.3 µm would get other
    triangles, other Gauss points and another stiffness.  The points are triangulated in the
    body's own frame instead (origin at the first contour vertex, x along its first edge; a
    periodic body keeps the global axes, origin at its lower-left corner), rounded to 1e-9 of
    the body size and sorted, so a shifted or rotated copy gives the same triangles.
    """
    v0 = vertices[0]
    if period is None:
        e = vertices[1] - vertices[0]
        e = e / np.linalg.norm(e)
        rot = np.array([[e[0], e[1]], [-e[1], e[0]]])
    else:
        v0 = vertices.min(axis=0)
        rot = np.eye(2)
    size = float(np.max(np.ptp(vertices, axis=0)))
    q = np.round((pts - v0) @ rot.T / size, 9)
    order = np.lexsort((q[:, 0], q[:, 1]))
    t = Delaunay(q[order]).simplices.astype(np.int64)
    return order[t]


def triangulate(nodes, vertices, period=None):
    """Background triangulation of the body for quadrature.

    Delaunay triangulation of the field nodes, keeping the triangles whose centroid lies
    inside the contour. A body spanning the period is triangulated with its images left and
    right; the triangles whose centroid lies in the first period are kept, their corners
    mapped back to node indices with a shift of whole periods.

    Returns
    -------
    tri : (n_t, 3) int64
        Node indices, counter-clockwise.
    tri_shift : (n_t, 3) float
        x shift (µm) to add to each corner's reference position (0 unless periodic).
    """
    n = len(nodes)
    if period is None:
        pts, idx, shift = nodes, np.arange(n), np.zeros(n)
    else:
        pts = np.concatenate([nodes - [period, 0.0], nodes, nodes + [period, 0.0]])
        idx = np.tile(np.arange(n), 3)
        shift = np.repeat([-period, 0.0, period], n)
    t = _stable_delaunay(pts, vertices, period)
    c = pts[t].mean(axis=1)
    x0 = vertices[:, 0].min()
    if period is None:
        keep = points_in_polygon(c, vertices)
    else:
        keep = (c[:, 0] >= x0) & (c[:, 0] < x0 + period)
        cy = c.copy()
        cy[:, 0] = np.clip(cy[:, 0], x0 + 1e-9 * period, x0 + period * (1 - 1e-9))
        keep &= points_in_polygon(cy, vertices)
    t = t[keep]
    # drop slivers of zero area (co-linear boundary nodes)
    p0, p1, p2 = pts[t[:, 0]], pts[t[:, 1]], pts[t[:, 2]]
    area2 = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p2[:, 0] - p0[:, 0]) * (p1[:, 1] - p0[:, 1])
    scale = np.max(np.ptp(pts, axis=0)) ** 2
    t = t[np.abs(area2) > 1e-12 * scale]
    area2 = area2[np.abs(area2) > 1e-12 * scale]
    flip = area2 < 0
    t[flip] = t[flip][:, [0, 2, 1]]
    return idx[t].astype(np.int64), shift[t]


def gauss_points(nodes, tri, tri_shift, n_per_triangle, boundary=None, n_boundary=None):
    """Gauss points and weights of the triangulation.

    Parameters
    ----------
    n_per_triangle : int, 1, 3 or 6
    boundary : (n,) bool, optional, the contour nodes
    n_boundary : int, optional, the rule of the triangles with a contour node (default
        ``n_per_triangle``)

    Returns
    -------
    points : (n_g, 2) float, µm, triangle by triangle
    weights : (n_g,) float, µm^2 (sum = body area)
    """
    if boundary is not None and n_boundary is not None and n_boundary != n_per_triangle:
        edge = boundary[tri].any(axis=1)
        count = np.where(edge, len(GAUSS_RULES[n_boundary][1]), len(GAUSS_RULES[n_per_triangle][1]))
        start = np.concatenate([[0], np.cumsum(count)])
        pts = np.empty((start[-1], 2))
        wts = np.empty(start[-1])
        # each triangle's points in its place (the triangle order is kept: locality of the gathers)
        for sel, n in ((~edge, n_per_triangle), (edge, n_boundary)):
            p, w_ = gauss_points(nodes, tri[sel], tri_shift[sel], n)
            idx = (start[:-1][sel][:, None] + np.arange(len(GAUSS_RULES[n][1]))[None, :]).ravel()
            pts[idx] = p
            wts[idx] = w_
        return np.ascontiguousarray(pts), np.ascontiguousarray(wts)
    bary, w = GAUSS_RULES[n_per_triangle]
    px = nodes[tri, 0] + tri_shift
    py = nodes[tri, 1]
    p0 = np.stack([px[:, 0], py[:, 0]], axis=1)
    p1 = np.stack([px[:, 1], py[:, 1]], axis=1)
    p2 = np.stack([px[:, 2], py[:, 2]], axis=1)
    area = 0.5 * ((p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p2[:, 0] - p0[:, 0]) * (p1[:, 1] - p0[:, 1]))
    pts = (
        bary[None, :, 0, None] * p0[:, None, :]
        + bary[None, :, 1, None] * p1[:, None, :]
        + bary[None, :, 2, None] * p2[:, None, :]
    )
    wts = area[:, None] * w[None, :]
    return np.ascontiguousarray(pts.reshape(-1, 2)), np.ascontiguousarray(wts.ravel())


def boundary_quadrature(points, segments, n_gauss=3, period=None):
    """Gauss-Legendre points on the boundary segments, with outward normal times weight.

    Parameters
    ----------
    points : (n_b, 2) float, µm
        Boundary nodes.
    segments : (n_s, 2) int64
        Material on the left of ``a -> b``.

    Returns
    -------
    q : (n_q, 2) float, µm
    nw : (n_q, 2) float, µm
        Outward unit normal times the quadrature weight (length).
    """
    g, w = np.polynomial.legendre.leggauss(n_gauss)
    s = 0.5 * (g + 1.0)
    a = points[segments[:, 0]]
    d = points[segments[:, 1]] - a
    if period is not None:
        d[:, 0] -= period * np.round(d[:, 0] / period)
    q = a[:, None, :] + s[None, :, None] * d[:, None, :]
    # material on the left: outward normal is the right-hand normal (dy, -dx) per length
    nrm = np.stack([d[:, 1], -d[:, 0]], axis=1)  # already times the segment length
    nw = 0.5 * w[None, :, None] * nrm[:, None, :]
    return np.ascontiguousarray(q.reshape(-1, 2)), np.ascontiguousarray(nw.reshape(-1, 2))


def boundary_chains(vertices, spacing, period=None):
    """Contour field nodes, the boundary points among them and the boundary segments.

    For a body spanning the period (its x-extent equals ``period``), the contour nodes on
    the right end are the images of those on the left end: they are merged, and the two
    vertical end edges (the seam) carry no boundary segment, so the bottom and top chains
    close across the seam.

    Returns
    -------
    nodes : (n_c, 2) float, µm
        Contour field nodes.
    bpoint : (n_b,) int64
        Index into ``nodes`` of each boundary point (counter-clockwise order).
    segments : (n_s, 2) int64
        Boundary-point indices ``a, b``; material on the left of ``a -> b``.
    """
    cn = contour_nodes(vertices, spacing)
    n = len(cn)
    if period is None:
        k = np.arange(n, dtype=np.int64)
        return cn, k, np.column_stack([k, np.roll(k, -1)])
    x0 = vertices[:, 0].min()
    tol = 1e-9 * max(period, spacing)
    right = np.abs(cn[:, 0] - (x0 + period)) < tol
    keep = ~right
    nodes = cn[keep]
    newidx = np.full(n, -1, dtype=np.int64)
    newidx[keep] = np.arange(keep.sum())
    # map each right-end node to its image on the left end
    for i in np.nonzero(right)[0]:
        d = np.hypot(nodes[:, 0] - (cn[i, 0] - period), nodes[:, 1] - cn[i, 1])
        j = int(np.argmin(d)) if len(d) else -1
        if j < 0 or d[j] > tol:
            raise ValueError("a body spanning the period needs matching left and right ends")
        newidx[i] = j
    on_seam = np.abs(nodes[:, 0] - x0) < tol
    seg = []
    for i in range(n):
        a, b = newidx[i], newidx[(i + 1) % n]
        if on_seam[a] and on_seam[b]:
            continue
        seg.append((a, b))
    seg = np.array(seg, dtype=np.int64).reshape(-1, 2)
    used = np.unique(seg)
    # boundary points in contour order
    order = []
    for a, _ in seg:
        if a not in order:
            order.append(a)
    for a in used:
        if a not in order:
            order.append(a)
    bpoint = np.array(order, dtype=np.int64)
    local = np.full(len(nodes), -1, dtype=np.int64)
    local[bpoint] = np.arange(len(bpoint))
    return nodes, bpoint, local[seg]
