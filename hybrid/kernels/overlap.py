"""Set-up check: boundary points lying inside another body, however deep (linear cost).

A point is inside a body when an upward (or downward) vertical ray from it crosses the
body's boundary segments an odd number of times (crossing number: holes and non-convex
bodies need nothing special; a vertical ray stays finite when x is periodic, and a body
spanning the period, whose chains close across the seam, is crossed once per chain).  Its
depth is the distance to the nearest segment of that body.

Two uniform grids keep the cost linear in the number of points: segments are binned into
the fine cells (about two segment lengths) they pass through, bodies into the coarse cells
their bounding box covers.  A point tests only the bodies whose box contains it, scans only
its own column of fine cells up to the nearer end of that box, and searches rings of fine
cells around it for the depth.  x may be periodic (``period > 0``): minimum-image geometry,
x binned modulo the period.  Serial loops in a fixed order.
"""

import numpy as np
from numba import njit

from .detection import _point_segment, min_image

__all__ = ["point_overlaps"]


@njit(cache=True, inline="always")
def _wrap(u, period):
    if period > 0.0:
        return u - period * np.floor(u / period)
    return u


@njit(cache=True, inline="always")
def _row(y, y0, h, ny):
    r = int(np.floor((y - y0) / h))
    return min(max(r, 0), ny - 1)


@njit(cache=True, inline="always")
def _col(u, x0, w, nx, period):
    """Column of x (or of an unwrapped x range end): modulo nx when periodic."""
    c = int(np.floor((u - x0) / w))
    if period > 0.0:
        return c % nx
    return min(max(c, 0), nx - 1)


@njit(cache=True)
def _body_boxes(x, seg, pt_body, n_bodies, period, eps, lo, hi, full):
    """Bounding boxes ``lo, hi (nb, 2)``; periodic x: the complement of the largest gap
    between the body's sorted (wrapped) point abscissae, ``full`` when no gap is wider than
    its widest segment (the body may span the period)."""
    n = x.shape[0]
    cnt = np.zeros(n_bodies + 1, np.int64)
    for i in range(n):
        cnt[pt_body[i] + 1] += 1
    for b in range(n_bodies):
        cnt[b + 1] += cnt[b]
    fill = cnt[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        b = pt_body[i]
        order[fill[b]] = i
        fill[b] += 1
    wide = np.zeros(n_bodies)
    has_seg = np.zeros(n_bodies, np.bool_)
    for s in range(seg.shape[0]):
        b = pt_body[seg[s, 0]]
        has_seg[b] = True
        wide[b] = max(wide[b], abs(min_image(x[seg[s, 1], 0] - x[seg[s, 0], 0], period)))
    for b in range(n_bodies):
        full[b] = False
        m = cnt[b + 1] - cnt[b]
        if m == 0 or not has_seg[b]:  # nothing can be inside it: an empty box
            lo[b, 0] = np.inf
            lo[b, 1] = np.inf
            hi[b, 0] = -np.inf
            hi[b, 1] = -np.inf
            continue
        ylo = np.inf
        yhi = -np.inf
        xs = np.empty(m)
        for k in range(m):
            i = order[cnt[b] + k]
            ylo = min(ylo, x[i, 1])
            yhi = max(yhi, x[i, 1])
            xs[k] = _wrap(x[i, 0], period)
        xs.sort()
        lo[b, 1] = ylo - eps
        hi[b, 1] = yhi + eps
        if period > 0.0:
            gap = xs[0] + period - xs[m - 1]
            a = xs[0]
            e = xs[m - 1]
            for k in range(m - 1):
                if xs[k + 1] - xs[k] > gap:
                    gap = xs[k + 1] - xs[k]
                    a = xs[k + 1]
                    e = xs[k] + period
            if gap <= wide[b] + eps:
                full[b] = True
                a = 0.0
                e = period
        else:
            a = xs[0]
            e = xs[m - 1]
        lo[b, 0] = a - eps
        hi[b, 0] = e + eps


@njit(cache=True)
def _bin_segments(x, seg, pt_body, period, x0, w, nx, y0, h, ny, eps, pas, start, order, order_body):
    """Pass 0: count in ``start[c + 1]`` the (segment, cell) entries; pass 1: fill ``order``
    and the segments' bodies ``order_body``.  Cells are column-major (``col * ny + row``), so
    that a column is contiguous.
    A segment enters every cell that one of its pieces (no longer than a cell) covers, up
    to ``eps``; a cell may list a segment twice (the queries stamp what they have seen)."""
    hmin = min(w, h)
    fill = start[:-1].copy()
    total = 0
    for s in range(seg.shape[0]):
        a = seg[s, 0]
        b = seg[s, 1]
        ax = _wrap(x[a, 0], period)
        ay = x[a, 1]
        dx = min_image(x[b, 0] - x[a, 0], period)
        dy = x[b, 1] - ay
        k = max(1, int(np.ceil(np.sqrt(dx * dx + dy * dy) / hmin)))
        for j in range(k):
            u0 = ax + dx * j / k
            u1 = ax + dx * (j + 1) / k
            v0 = ay + dy * j / k
            v1 = ay + dy * (j + 1) / k
            c0 = int(np.floor((min(u0, u1) - eps - x0) / w))
            c1 = int(np.floor((max(u0, u1) + eps - x0) / w))
            if period > 0.0:
                c1 = min(c1, c0 + nx - 1)
            else:
                c0 = min(max(c0, 0), nx - 1)
                c1 = min(max(c1, 0), nx - 1)
            r0 = _row(min(v0, v1) - eps, y0, h, ny)
            r1 = _row(max(v0, v1) + eps, y0, h, ny)
            for c in range(c0, c1 + 1):
                cc = c % nx
                for r in range(r0, r1 + 1):
                    cell = cc * ny + r
                    if pas == 0:
                        start[cell + 1] += 1
                    else:
                        order[fill[cell]] = s
                        order_body[fill[cell]] = pt_body[a]
                        fill[cell] += 1
                    total += 1
    return total


@njit(cache=True)
def _crossings(x, seg, period, px, py, b, col, r0, r1, up, ny, start, order, order_body, stamp, q):
    """True when the vertical ray from (px, py), upward (``up``) or downward, crosses body
    b's segments an odd number of times: rows r0..r1 of column ``col``, half-open rule at
    the segments' ends."""
    cnt = 0
    for k in range(start[col * ny + r0], start[col * ny + r1 + 1]):
        if order_body[k] != b:
            continue
        s = order[k]
        if stamp[s] == q:
            continue
        stamp[s] = q
        i = seg[s, 0]
        j = seg[s, 1]
        ua = min_image(x[i, 0] - px, period)
        ub = min_image(x[j, 0] - px, period)
        if (ua > 0.0) == (ub > 0.0):
            continue
        if period > 0.0 and abs(ub - ua) > 0.5 * period:
            continue  # the two ends are images on both sides of the far seam
        yc = x[i, 1] + (x[j, 1] - x[i, 1]) * (ua / (ua - ub))
        if (up and yc > py) or (not up and yc < py):
            cnt += 1
    return (cnt & 1) == 1


@njit(cache=True)
def _depth(x, seg, period, px, py, b, cx, cy, r_lo, r_hi, nx, ny, hmin, start, order, order_body, stamp, q):
    """Distance (µm) from (px, py) to the nearest segment of body b: rings of cells around
    (cx, cy) until the nearest found is closer than any cell not yet seen."""
    best2 = np.inf
    r = 0
    while r <= max(nx, ny):
        for oy in range(-r, r + 1):
            row = cy + oy
            if row < r_lo or row > r_hi:
                continue
            edge = oy == -r or oy == r
            ox = -r
            while ox <= r:
                c = cx + ox
                if period > 0.0:
                    c = c % nx
                if 0 <= c < nx:
                    cell = c * ny + row
                    for k in range(start[cell], start[cell + 1]):
                        if order_body[k] != b:
                            continue
                        s = order[k]
                        if stamp[s] == q:
                            continue
                        stamp[s] = q
                        i = seg[s, 0]
                        j = seg[s, 1]
                        d2 = _point_segment(px, py, x[i, 0], x[i, 1], x[j, 0], x[j, 1], period)[2]
                        if d2 < best2:
                            best2 = d2
                ox += 1 if (edge or r == 0) else 2 * r
        if best2 <= (r * hmin) ** 2:
            break
        r += 1
    return np.sqrt(best2)


@njit(cache=True)
def _grid_frame(x, period, h):
    """Origin, cell widths and counts of a grid of cells about h over the points (periodic
    x: [0, period) in a whole number of columns)."""
    ylo = np.inf
    yhi = -np.inf
    xlo = np.inf
    xhi = -np.inf
    for i in range(x.shape[0]):
        ylo = min(ylo, x[i, 1])
        yhi = max(yhi, x[i, 1])
        xlo = min(xlo, x[i, 0])
        xhi = max(xhi, x[i, 0])
    y0 = ylo - h
    ny = int((yhi + h - y0) / h) + 1
    if period > 0.0:
        nx = max(1, int(period / h))
        return 0.0, period / nx, nx, y0, ny
    x0 = xlo - h
    return x0, h, int((xhi + h - x0) / h) + 1, y0, ny


@njit(cache=True)
def _segment_grid(x, seg, pt_body, period):
    """Fine grid of segments, cells of two median segment lengths (grown until there are at
    most ~4 (n + s) cells and ~16 (n + s) entries).

    Returns
    -------
    h : float, µm (cell height); x0, w, nx, y0, ny : the frame (``_grid_frame``)
    start : (nx ny + 1,) int64, entry offsets of the column-major cells
    order, order_body : (m,) int64, segment of each entry and its body
    """
    n = x.shape[0]
    ns = seg.shape[0]
    slen = np.empty(ns)
    for s in range(ns):
        dx = min_image(x[seg[s, 1], 0] - x[seg[s, 0], 0], period)
        dy = x[seg[s, 1], 1] - x[seg[s, 0], 1]
        slen[s] = np.sqrt(dx * dx + dy * dy)
    h = 2.0 * max(np.median(slen), 1e-12)
    while True:
        x0, w, nx, y0, ny = _grid_frame(x, period, h)
        if nx * ny <= 4 * (n + ns) + 64:
            start = np.zeros(nx * ny + 1, np.int64)
            total = _bin_segments(x, seg, pt_body, period, x0, w, nx, y0, h, ny, 1e-6 * h, 0,
                                  start, start, start)
            if total <= 16 * (n + ns) + 1024:
                break
        h *= 1.5
    for c in range(nx * ny):
        start[c + 1] += start[c]
    order = np.empty(start[nx * ny], np.int64)
    order_body = np.empty(start[nx * ny], np.int64)
    _bin_segments(x, seg, pt_body, period, x0, w, nx, y0, h, ny, 1e-6 * h, 1, start, order, order_body)
    return h, x0, w, nx, y0, ny, start, order, order_body


@njit(cache=True)
def _body_grid(x, lo, hi, full, period, h):
    """Coarse grid of body boxes, cells from h doubled until there are at most ~4 nb + n
    entries and 4 n cells.

    Returns
    -------
    hb, bx0, bw, bnx, by0, bny : the frame; bstart : (bnx bny + 1,) int64 offsets of the
    row-major cells; border : (m,) int64, the body of each entry
    """
    n = x.shape[0]
    nb = lo.shape[0]
    hb = h
    while True:
        bx0, bw, bnx, by0, bny = _grid_frame(x, period, hb)
        total = 0
        for b in range(nb):
            if lo[b, 1] > hi[b, 1]:
                continue
            nc = bnx
            if not full[b]:
                nc = int(np.floor((hi[b, 0] - bx0) / bw)) - int(np.floor((lo[b, 0] - bx0) / bw)) + 1
            total += min(nc, bnx) * (_row(hi[b, 1], by0, hb, bny) - _row(lo[b, 1], by0, hb, bny) + 1)
        if bnx * bny <= 4 * n + 64 and total <= 4 * nb + n + 64:
            break
        hb *= 2.0
    bstart = np.zeros(bnx * bny + 1, np.int64)
    border = np.empty(0, np.int64)
    bfill = bstart[:-1].copy()
    for pas in range(2):
        if pas == 1:
            for c in range(bnx * bny):
                bstart[c + 1] += bstart[c]
            border = np.empty(bstart[bnx * bny], np.int64)
            bfill = bstart[:-1].copy()
        for b in range(nb):
            if lo[b, 1] > hi[b, 1]:
                continue
            if full[b]:
                c0 = 0
                c1 = bnx - 1
            else:
                c0 = int(np.floor((lo[b, 0] - bx0) / bw))
                c1 = int(np.floor((hi[b, 0] - bx0) / bw))
                if period > 0.0:
                    c1 = min(c1, c0 + bnx - 1)
                else:
                    c0 = min(max(c0, 0), bnx - 1)
                    c1 = min(max(c1, 0), bnx - 1)
            for c in range(c0, c1 + 1):
                cc = c % bnx
                for r in range(_row(lo[b, 1], by0, hb, bny), _row(hi[b, 1], by0, hb, bny) + 1):
                    cell = r * bnx + cc
                    if pas == 0:
                        bstart[cell + 1] += 1
                    else:
                        border[bfill[cell]] = b
                        bfill[cell] += 1
    return hb, bx0, bw, bnx, by0, bny, bstart, border


@njit(cache=True)
def point_overlaps(x, seg, pt_body, body_group, pair_law, period, out_body, out_depth):
    """For every boundary point, the deepest other body it lies inside, among the bodies
    whose group interacts with its own (``pair_law >= 0``), and how deep.

    Parameters
    ----------
    x : (n, 2) float, µm, boundary point positions (x unwrapped or not)
    seg : (s, 2) int64, boundary segments (closed chains of every body)
    pt_body : (n,) int64, body of each point
    body_group : (n_bodies,) int64
    pair_law : (g, g) int64, law index or -1 (the groups do not interact)
    period : float, µm (0: not periodic)
    out_body : (n,) int64, out: the body the point is inside (deepest), or -1
    out_depth : (n,) float, µm, out: distance to that body's nearest segment, else 0
    """
    n = x.shape[0]
    ns = seg.shape[0]
    nb = body_group.shape[0]
    out_body[:] = -1
    out_depth[:] = 0.0
    if n == 0 or ns == 0:
        return
    h, x0, w, nx, y0, ny, start, order, order_body = _segment_grid(x, seg, pt_body, period)
    hmin = min(w, h)
    lo = np.empty((nb, 2))
    hi = np.empty((nb, 2))
    full = np.empty(nb, np.bool_)
    _body_boxes(x, seg, pt_body, nb, period, 1e-6 * h, lo, hi, full)
    hb, bx0, bw, bnx, by0, bny, bstart, border = _body_grid(x, lo, hi, full, period, h)

    stamp = np.full(ns, -1, np.int64)
    q = 0
    for i in range(n):
        a = pt_body[i]
        ga = body_group[a]
        px = x[i, 0]
        py = x[i, 1]
        pxw = _wrap(px, period)
        bcell = _row(py, by0, hb, bny) * bnx + _col(pxw, bx0, bw, bnx, period)
        cx = _col(pxw, x0, w, nx, period)
        cy = _row(py, y0, h, ny)
        for k in range(bstart[bcell], bstart[bcell + 1]):
            b = border[k]
            if b == a or pair_law[ga, body_group[b]] < 0:
                continue
            if py < lo[b, 1] or py > hi[b, 1]:
                continue
            if not full[b]:
                if period > 0.0:
                    if _wrap(pxw - lo[b, 0], period) > hi[b, 0] - lo[b, 0]:
                        continue
                elif px < lo[b, 0] or px > hi[b, 0]:
                    continue
            r_lo = _row(lo[b, 1], y0, h, ny)
            r_hi = _row(hi[b, 1], y0, h, ny)
            up = r_hi - cy <= cy - r_lo  # the ray to the nearer end of b's box
            q += 1
            if not _crossings(x, seg, period, px, py, b, cx, cy if up else r_lo, r_hi if up else cy, up, ny,
                              start, order, order_body, stamp, q):
                continue
            q += 1
            d = _depth(x, seg, period, px, py, b, cx, cy, r_lo, r_hi, nx, ny, hmin,
                       start, order, order_body, stamp, q)
            if out_body[i] < 0 or d > out_depth[i]:
                out_body[i] = b
                out_depth[i] = d
