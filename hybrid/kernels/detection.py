"""Broad and narrow phase of node-to-segment detection: cell lists, linear in the node count.

Segments are cut into pieces no longer than a binning length l (a segment longer than l into
ceil(len / l) equal pieces) and the pieces binned by their midpoint into cells of size
``c >= reach + l / 2``: a point within ``reach`` of a segment lies within ``reach`` of a point
of one of its pieces, so within ``c`` of that piece's midpoint, and scanning the 3 x 3 cells
around the point finds it.  The pair is kept from the piece that holds the point's
projection, so each segment is found once.  A few long segments (the coarse edge of a graded
mesh) then no longer set the cell size for every point.  x may be periodic (period > 0).

Two passes over the points: the first counts each point's candidates and keeps the first
`KEEP` of them, sorted; the second writes them at their offsets, from what the first kept,
and scans again only the points that had more.
"""

import numpy as np
from numba import njit, prange

__all__ = ["build_candidates", "build_candidates_parallel", "max_displacement",
           "max_centred_displacement", "max_centred_speed", "min_image"]


@njit(cache=True, inline="always")
def min_image(dx, period):
    if period > 0.0:
        return dx - period * np.floor(dx / period + 0.5)
    return dx


@njit(cache=True)
def max_displacement(x, x_ref, period):
    """Largest distance (µm) any point moved since ``x_ref`` (minimum image in x)."""
    m = 0.0
    for i in range(x.shape[0]):
        dx = min_image(x[i, 0] - x_ref[i, 0], period)
        dy = x[i, 1] - x_ref[i, 1]
        d2 = dx * dx + dy * dy
        if d2 > m:
            m = d2
    return np.sqrt(m)


@njit(cache=True)
def _centred_radius(x, x_ref, period, relative):
    """Largest distance of ``x_i - x_ref_i`` (``relative``; minimum image in x) or of
    ``x_i`` from the centre of their bounding box."""
    n = x.shape[0]
    if n == 0:
        return 0.0
    lo0 = hi0 = min_image(x[0, 0] - x_ref[0, 0], period) if relative else x[0, 0]
    lo1 = hi1 = x[0, 1] - x_ref[0, 1] if relative else x[0, 1]
    for i in range(1, n):
        dx = min_image(x[i, 0] - x_ref[i, 0], period) if relative else x[i, 0]
        dy = x[i, 1] - x_ref[i, 1] if relative else x[i, 1]
        lo0 = min(lo0, dx)
        hi0 = max(hi0, dx)
        lo1 = min(lo1, dy)
        hi1 = max(hi1, dy)
    c0 = 0.5 * (lo0 + hi0)
    c1 = 0.5 * (lo1 + hi1)
    m = 0.0
    for i in range(n):
        dx = (min_image(x[i, 0] - x_ref[i, 0], period) if relative else x[i, 0]) - c0
        dy = (x[i, 1] - x_ref[i, 1] if relative else x[i, 1]) - c1
        d2 = dx * dx + dy * dy
        if d2 > m:
            m = d2
    return np.sqrt(m)


@njit(cache=True)
def max_centred_displacement(x, x_ref, period):
    """Largest distance (µm) of any point's displacement since ``x_ref`` (minimum image in x)
    from one common translation c, the centre of the displacements' bounding box.

    Two points approach each other by at most twice this, whatever c: ``|d_i - d_j| <=
    |d_i - c| + |d_j - c|``.  When everything slides (a workpiece at v over a still base),
    it is half the largest displacement."""
    return _centred_radius(x, x_ref, period, True)


@njit(cache=True)
def max_centred_speed(v):
    """Largest distance (µm/µs) of any point's velocity from one common velocity, the centre
    of the velocities' bounding box: over a step of h, two points drifting at these
    velocities approach each other by at most twice this times h."""
    return _centred_radius(v, v, 0.0, False)


@njit(cache=True)
def _point_segment(px, py, ax, ay, bx, by, period):
    """Signed gap, parameter and squared distance of point p to segment a->b (material left)."""
    dx = min_image(bx - ax, period)
    dy = by - ay
    rx = min_image(px - ax, period)
    ry = py - ay
    l2 = dx * dx + dy * dy
    xi = (rx * dx + ry * dy) / l2
    xc = xi
    if xc < 0.0:
        xc = 0.0
    elif xc > 1.0:
        xc = 1.0
    ex = rx - xc * dx
    ey = ry - xc * dy
    inv_l = 1.0 / np.sqrt(l2)
    gap = (rx * dy - ry * dx) * inv_l  # r . n with n = (dy, -dx) / l (outward: right of a->b)
    return gap, xi, ex * ex + ey * ey


@njit(cache=True, inline="always")
def _point_candidates(i, x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period,
                      skin, pt_depth, q_seg, q_j, piece_n, q_mid, count, xlo, wx, ylo, cell, nx, ny,
                      ns, fill, start, cand_pt, cand_seg, cap):
    """Candidates of point ``i``: counted (``fill`` False) or written from ``start`` and sorted
    by (segment body, segment) (``fill`` True; at most ``cap`` of them written, all sorted if
    there are no more; ``cand_pt`` of length 0 is not written).  Returns their number.

    A segment cut into n pieces is kept from the one piece that holds the point's projection
    on it (clamped), so that it is found once, whichever cells its other pieces lie in."""
    if not pt_active[i]:
        return 0
    bi = pt_body[i]
    gi = pt_group[i]
    ncol = 3 if nx >= 3 else nx  # neighbour columns, deduplicated for small periodic domains
    skin2 = skin * skin
    px = x[i, 0]
    if period > 0.0:
        px -= period * np.floor(px / period)
    cx = int((px - xlo) / wx)
    cy = int((x[i, 1] - ylo) / cell)
    cx = min(max(cx, 0), nx - 1)
    cy = min(max(cy, 0), ny - 1)
    # the reach, widened by a part in 1e9 for the midpoint test's round-off: that test only
    # skips pieces the exact one below rejects
    reach = (skin + max(pt_depth[i], 0.0)) * (1.0 + 1e-9)
    k = start
    for oy in range(-1, 2):
        yy = cy + oy
        if yy < 0 or yy >= ny:
            continue
        for oc in range(ncol):
            if ncol == 3:
                xx = cx + oc - 1
            else:
                xx = oc
            if period > 0.0:
                xx = xx % nx
            elif xx < 0 or xx >= nx:
                continue
            c = yy * nx + xx
            for q in range(count[c], count[c + 1]):
                mx = min_image(q_mid[q, 0] - px, period)
                my = q_mid[q, 1] - x[i, 1]
                r = reach + q_mid[q, 2] * (1.0 + 1e-9)
                if mx * mx + my * my > r * r:
                    continue
                s = q_seg[q]
                a = seg[s, 0]
                if not pt_active[a]:
                    continue
                bj = pt_body[a]
                if bj == bi or (body_rank[bi] > body_rank[bj] and not pt_corner[i]):
                    continue
                if pair_law[gi, pt_group[a]] < 0:
                    continue
                b = seg[s, 1]
                gap, xi, d2 = _point_segment(x[i, 0], x[i, 1], x[a, 0], x[a, 1],
                                             x[b, 0], x[b, 1], period)
                if d2 > skin2 and d2 > (skin + pt_depth[i]) ** 2:
                    continue
                m = piece_n[s]
                if m > 1:
                    xc = min(max(xi, 0.0), 1.0)
                    if min(int(xc * m), m - 1) != q_j[q]:
                        continue
                if fill and k - start < cap:
                    if cand_pt.shape[0]:
                        cand_pt[k] = i
                    cand_seg[k] = s
                k += 1
    if fill:
        # insertion sort of this point's candidates by (segment body, segment)
        for u in range(start + 1, min(k, start + cap)):
            sv = cand_seg[u]
            key = pt_body[seg[sv, 0]] * ns + sv
            w = u - 1
            while w >= start and pt_body[seg[cand_seg[w], 0]] * ns + cand_seg[w] > key:
                cand_seg[w + 1] = cand_seg[w]
                w -= 1
            cand_seg[w + 1] = sv
    return k - start


@njit(cache=True)
def _cell_grid(x, seg, period, piece_len, cell, max_cells):
    """The segments cut into pieces no longer than ``piece_len`` (0: not cut), each piece binned
    by its midpoint into cells of at least ``cell``; returns the grid and the pieces sorted by
    cell (counting sort)."""
    n = x.shape[0]
    ns = seg.shape[0]
    piece_n = np.ones(ns, np.int64)
    total = 0
    for s in range(ns):
        a = seg[s, 0]
        b = seg[s, 1]
        if piece_len > 0.0:
            dx = min_image(x[b, 0] - x[a, 0], period)
            dy = x[b, 1] - x[a, 1]
            m = int(np.ceil(np.sqrt(dx * dx + dy * dy) / piece_len))
            piece_n[s] = max(m, 1)
        total += piece_n[s]
    piece_seg = np.empty(total, np.int64)
    piece_j = np.empty(total, np.int64)
    mid = np.empty((total, 2))
    piece_length = np.empty(ns)
    p = 0
    for s in range(ns):
        a = seg[s, 0]
        b = seg[s, 1]
        dx = min_image(x[b, 0] - x[a, 0], period)
        dy = x[b, 1] - x[a, 1]
        m = piece_n[s]
        piece_length[s] = np.sqrt(dx * dx + dy * dy) / m
        for j in range(m):
            t = (j + 0.5) / m
            piece_seg[p] = s
            piece_j[p] = j
            mid[p, 0] = x[a, 0] + t * dx
            mid[p, 1] = x[a, 1] + t * dy
            if period > 0.0:
                mid[p, 0] -= period * np.floor(mid[p, 0] / period)
            p += 1
    # bounds
    xlo = 0.0
    xhi = period
    if period <= 0.0:
        xlo = np.inf
        xhi = -np.inf
        for i in range(n):
            xlo = min(xlo, x[i, 0])
            xhi = max(xhi, x[i, 0])
    ylo = np.inf
    yhi = -np.inf
    for i in range(n):
        ylo = min(ylo, x[i, 1])
        yhi = max(yhi, x[i, 1])
    while True:
        nx = max(1, int((xhi - xlo) / cell)) if period > 0.0 else int((xhi - xlo) / cell) + 1
        ny = int((yhi - ylo) / cell) + 1
        if nx * ny <= max_cells:
            break
        cell *= 1.5
    wx = (xhi - xlo) / nx if period > 0.0 else cell
    piece_cell = np.empty(total, np.int64)
    count = np.zeros(nx * ny + 1, np.int64)
    for q in range(total):
        cx = int((mid[q, 0] - xlo) / wx)
        cy = int((mid[q, 1] - ylo) / cell)
        cx = min(max(cx, 0), nx - 1)
        cy = min(max(cy, 0), ny - 1)
        c = cy * nx + cx
        piece_cell[q] = c
        count[c + 1] += 1
    for c in range(nx * ny):
        count[c + 1] += count[c]
    order = np.empty(total, np.int64)
    fill = count[:-1].copy()
    for q in range(total):
        c = piece_cell[q]
        order[fill[c]] = q
        fill[c] += 1
    # in cell order, for the scan to read in sequence: each piece's segment, index, midpoint
    # and half-length (a point within r of a segment's closest point in a piece is within
    # r + that half-length of the piece's midpoint)
    q_seg = np.empty(total, np.int64)
    q_j = np.empty(total, np.int64)
    q_mid = np.empty((total, 3))
    for q in range(total):
        p = order[q]
        s = piece_seg[p]
        q_seg[q] = s
        q_j[q] = piece_j[p]
        q_mid[q, 0] = mid[p, 0]
        q_mid[q, 1] = mid[p, 1]
        q_mid[q, 2] = 0.5 * piece_length[s]
    return q_seg, q_j, piece_n, q_mid, count, xlo, wx, ylo, cell, nx, ny


#: candidates per point kept by the counting pass (a point with more is scanned again)
KEEP = 8


@njit(cache=True)
def _scan(lo, hi, x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin, pt_depth,
          grid, per_pt, fill, cand_pt, cand_seg, kept):
    """Points ``lo`` to ``hi``.  Counting (``fill`` False): each point's count into
    ``per_pt[i + 1]`` and its first ``kept.shape[1]`` candidates, sorted, into ``kept[i]``.
    Filling (``fill`` True): the candidates written from the offsets ``per_pt[i]``, copied
    from ``kept`` for a point that has no more, else found again."""
    q_seg, q_j, piece_n, q_mid, count, xlo, wx, ylo, cell, nx, ny = grid
    ns = seg.shape[0]
    keep = kept.shape[1]
    none = cand_pt[:0]
    for i in range(lo, hi):
        if not fill:
            per_pt[i + 1] = _point_candidates(i, x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank,
                                              pair_law, period, skin, pt_depth, q_seg, q_j, piece_n, q_mid,
                                              count, xlo, wx, ylo, cell, nx, ny, ns, True, 0, none, kept[i],
                                              keep)
            continue
        a = per_pt[i]
        m = per_pt[i + 1] - a
        if m <= keep:
            for u in range(m):
                cand_pt[a + u] = i
                cand_seg[a + u] = kept[i, u]
        else:
            _point_candidates(i, x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period,
                              skin, pt_depth, q_seg, q_j, piece_n, q_mid, count, xlo, wx, ylo, cell,
                              nx, ny, ns, True, a, cand_pt, cand_seg, m)


@njit(cache=True)
def build_candidates(x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin, cell,
                     max_cells, out_count, pt_depth, piece_len, keep=KEEP):
    """All (point, segment) pairs of different bodies within ``skin`` whose groups interact.

    A pair is kept when the point's body ranks below the segment's body (``body_rank``:
    one pass per body pair, the smaller body's points against the larger one's segments),
    or when the point is a sharp convex corner (``pt_corner``) of the larger body.

    Parameters
    ----------
    x : (n, 2) float, µm
    seg : (s, 2) int64
    pt_body, pt_group : (n,) int64
    pt_active : (n,) bool, inactive points (ejected bodies) take no part
    pt_corner : (n,) bool, sharp convex corners: tested against the other body's segments
        whatever the ranks (so that a corner of the larger body pokes into a face of the
        smaller one between its nodes no deeper than a node spacing allows)
    body_rank : (n_bodies,) int64
    pair_law : (g, g) int64, law index or -1
    period : float, µm (0: not periodic)
    skin : float, µm
    cell : float, µm, minimum cell size: at least the largest reach ``skin + pt_depth`` plus
        half of the longest piece (``piece_len``, or of the longest segment if not cut)
    max_cells : int64, cap on the number of cells (cells grow when it is exceeded)
    out_count : (1,) int64, out: number of candidates
    pt_depth : (n,) float, µm: how deep each point is in contact now; its reach is
        ``skin + pt_depth`` (``cell`` must cover the largest), so that a contact in progress
        is never dropped, however deep it has gone
    piece_len : float, µm: segments longer than this are binned as pieces of at most this
        length (each found once), so that a few long segments do not set the cell size
        (0: every segment binned whole)
    keep : int, candidates per point that the counting pass keeps for the filling pass (a
        point with more is scanned again; the candidates do not depend on it)

    Returns
    -------
    cand_pt, cand_seg : (m,) int64, sorted by point, then segment body, then segment
    """
    n = x.shape[0]
    per_pt = np.zeros(n + 1, np.int64)
    cand_pt = np.zeros(0, np.int64)
    cand_seg = np.zeros(0, np.int64)
    if n and seg.shape[0]:
        grid = _cell_grid(x, seg, period, piece_len, cell, max_cells)
        kept = np.empty((n, max(keep, 0)), np.int64)
        _scan(0, n, x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin, pt_depth,
              grid, per_pt, False, cand_pt, cand_seg, kept)
        cand_pt, cand_seg = _allocate(per_pt)
        _scan(0, n, x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin, pt_depth,
              grid, per_pt, True, cand_pt, cand_seg, kept)
    out_count[0] = per_pt[n]
    return cand_pt, cand_seg


#: points per task of the threaded detection
CHUNK = 1024


@njit(cache=True, parallel=True)
def build_candidates_parallel(x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin,
                              cell, max_cells, out_count, pt_depth, piece_len, keep=KEEP):
    """:func:`build_candidates` (same arguments) with the points scanned in chunks on numba's
    threads (``[run] threads`` > 1): each point's candidates are its own, so they are the
    same, in the same order.  A scene of one chunk or less is scanned by the serial kernel."""
    n = x.shape[0]
    if n <= CHUNK or seg.shape[0] == 0:
        return build_candidates(x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin,
                                cell, max_cells, out_count, pt_depth, piece_len, keep)
    grid = _cell_grid(x, seg, period, piece_len, cell, max_cells)
    per_pt = np.zeros(n + 1, np.int64)
    kept = np.empty((n, max(keep, 0)), np.int64)
    m = (n + CHUNK - 1) // CHUNK
    for c in prange(m):
        _scan(c * CHUNK, min(n, (c + 1) * CHUNK), x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank,
              pair_law, period, skin, pt_depth, grid, per_pt, False, per_pt[:0], per_pt[:0], kept)
    cand_pt, cand_seg = _allocate(per_pt)
    for c in prange(m):
        _scan(c * CHUNK, min(n, (c + 1) * CHUNK), x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank,
              pair_law, period, skin, pt_depth, grid, per_pt, True, cand_pt, cand_seg, kept)
    out_count[0] = per_pt[n]
    return cand_pt, cand_seg


@njit(cache=True)
def _allocate(per_pt):
    """Counts to offsets (in place) and the candidate arrays they size."""
    n = per_pt.shape[0] - 1
    for i in range(n):
        per_pt[i + 1] += per_pt[i]
    return np.empty(per_pt[n], np.int64), np.empty(per_pt[n], np.int64)
