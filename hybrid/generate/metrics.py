"""Measurements on generated samples: bonded boundary, overlaps, sizes, Fourier spectra.

Used by the tests, the verification suite and ``benchmarks/generate_report.py``; none of it
runs during a simulation.
"""

import numpy as np
from matplotlib.path import Path
from scipy.spatial import cKDTree

from hybrid.geometry import cross2, polygon_area

__all__ = ["equivalent_diameters", "boundary_within", "bonded_fraction", "overlapping_pairs", "fourier_descriptors"]


def equivalent_diameters(polygons):
    """Equivalent diameters ``sqrt(4 A / pi)`` (µm) of polygons ``(n_k, 2)``."""
    return np.sqrt(4.0 * np.abs([polygon_area(np.asarray(p)) for p in polygons]) / np.pi)


def _pieces(polygons, h):
    """Split every edge into pieces of at most ``h``: start, end, owner."""
    a, b, owner = _edges(polygons)
    ln = np.hypot(*(b - a).T)
    k = np.maximum(1, np.ceil(ln / h)).astype(np.int64)
    e = np.repeat(np.arange(len(a)), k)
    j = np.arange(k.sum()) - np.repeat(np.cumsum(k) - k, k)
    t0, t1 = (j / k[e])[:, None], ((j + 1) / k[e])[:, None]
    d = b[e] - a[e]
    return a[e] + t0 * d, a[e] + t1 * d, owner[e]


def boundary_within(polygons, gap, period=None, h=0.05):
    """Length (µm) of the polygons' boundary lying within ``gap`` of another polygon's boundary.

    Each boundary is cut into pieces of at most ``h``; a piece counts when its midpoint is
    within ``gap`` of a piece of another polygon (periodic images in x included). Two
    polygons that share an edge of length l contribute 2 l (l from each side).

    Returns
    -------
    within : float, µm
    total : float, µm, the whole perimeter
    """
    p0, p1, own = _pieces(polygons, h)
    ln = np.hypot(*(p1 - p0).T)
    hit = _within(p0, p1, own, gap, period)
    return float(ln[hit].sum()), float(ln.sum())


def _within(p0, p1, own, gap, period):
    """Which pieces ``p0 -> p1`` have their midpoint within ``gap`` of a piece of another owner."""
    mid = 0.5 * (p0 + p1)
    q0, q1, qown = p0, p1, own
    if period is not None:
        sh = np.array([period, 0.0])
        q0 = np.concatenate([p0, p0 + sh, p0 - sh])
        q1 = np.concatenate([p1, p1 + sh, p1 - sh])
        qown = np.concatenate([own, own, own])
    tree = cKDTree(0.5 * (q0 + q1))
    k = min(12, len(q0))
    _, idx = tree.query(mid, k=k)
    idx = idx.reshape(len(mid), k)
    a, b = q0[idx], q1[idx]  # (n, k, 2)
    d = b - a
    t = np.clip(np.einsum("nkj,nkj->nk", mid[:, None, :] - a, d) / np.maximum(np.einsum("nkj,nkj->nk", d, d), 1e-300), 0, 1)
    dist = np.hypot(*(a + t[..., None] * d - mid[:, None, :]).transpose(2, 0, 1))
    return np.any((dist <= gap) & (qown[idx] != own[:, None]), axis=1)


def bonded_fraction(polygons, gap, period, y_top=None, h=0.05):
    """Fraction of the internal boundary of a matrix sample that would bond at t = 0.

    Every boundary piece (at most ``h`` long) is *bonded* when within ``gap`` of another
    polygon, *top* when it lies on the line ``y = y_top`` (bonded to the base, not to a grain),
    *exterior* when it faces the debris: its midpoint pushed ``h`` outward along its normal
    lies below the lower envelope of the sample. All others are *internal but unbonded*
    (the walls of the small voids left by cut corners, and pieces of a grain's side in a deep
    notch, counted conservatively).

    Returns
    -------
    dict
        ``fraction = bonded / (bonded + unbonded_internal)``, and the lengths (µm)
        ``bonded``, ``unbonded_internal``, ``exterior``, ``top``.
    """
    from hybrid.roughness import profile

    p0, p1, own = _pieces(polygons, h)
    mid = 0.5 * (p0 + p1)
    ln = np.hypot(*(p1 - p0).T)
    hit = _within(p0, p1, own, gap, period)
    top = np.zeros(len(ln), bool) if y_top is None else (np.abs(p0[:, 1] - y_top) < 1e-9) & (np.abs(p1[:, 1] - y_top) < 1e-9)
    t = (p1 - p0) / np.maximum(ln, 1e-300)[:, None]
    out_pt = mid + h * np.column_stack([t[:, 1], -t[:, 0]])  # outward normal of a CCW boundary
    step = h / 2
    x, z = profile(polygons, period, step)
    env = -np.interp(np.mod(out_pt[:, 0], period), np.r_[x, period], np.r_[z, z[0]])
    ext = ~hit & ~top & (out_pt[:, 1] < env)
    unb = ~hit & ~top & ~ext
    b, u = float(ln[hit].sum()), float(ln[unb].sum())
    return {"fraction": b / (b + u), "bonded": b, "unbonded_internal": u, "exterior": float(ln[ext].sum()),
            "top": float(ln[top].sum())}


def overlapping_pairs(polygons, period=None, tol=1e-9):
    """Pairs ``(i, j)`` of polygons whose interiors overlap (periodic images in x included).

    Two polygons overlap when an edge of one properly crosses an edge of the other, or a
    vertex of one lies inside the other (by more than ``tol``).
    """
    polys = [np.asarray(p, float) for p in polygons]
    lo = np.array([p.min(0) for p in polys])
    hi = np.array([p.max(0) for p in polys])
    shifts = [0.0] if period is None else [-period, 0.0, period]
    out = []
    for i in range(len(polys)):
        for s in shifts:
            cand = np.nonzero((lo[:, 0] + s < hi[i, 0]) & (hi[:, 0] + s > lo[i, 0]) & (lo[:, 1] < hi[i, 1])
                              & (hi[:, 1] > lo[i, 1]) & (np.arange(len(polys)) > i))[0]
            for j in cand:
                q = polys[j] + [s, 0.0]
                if _overlap(polys[i], q, tol):
                    out.append((i, int(j)))
    return sorted(set(out))


def _overlap(p, q, tol):
    a0, a1 = p, np.roll(p, -1, axis=0)
    b0, b1 = q, np.roll(q, -1, axis=0)
    da, db = (a1 - a0)[:, None, :], (b1 - b0)[None, :, :]
    w = b0[None, :, :] - a0[:, None, :]
    den = cross2(da, db)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross2(w, db) / den
        u = cross2(w, da) / den
    eps = 1e-9
    if np.any((np.abs(den) > 0) & (t > eps) & (t < 1 - eps) & (u > eps) & (u < 1 - eps)):
        return True
    return bool(np.any(Path(q).contains_points(p, radius=-tol)) or np.any(Path(p).contains_points(q, radius=-tol)))


def fourier_descriptors(polygon, n_max, m=512):
    """Relative Fourier amplitudes ``D_n = |c_n| / c_0`` (``n = 0..n_max``) of a contour.

    The radius ``r(theta)`` is measured along ``m`` rays from the polygon's centroid (the
    contour must be star-shaped about it); ``c_n`` are the coefficients of
    ``r = c_0 + sum 2 |c_n| cos(n theta - delta_n)``, so ``D_n`` is comparable with the
    generator's descriptors (``D_0 = 1``).
    """
    p = np.asarray(polygon, float)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    c = np.array([((x + xn) * cr).sum(), ((y + yn) * cr).sum()]) / (3.0 * cr.sum())
    th = 2 * np.pi * np.arange(m) / m
    u = np.column_stack([np.cos(th), np.sin(th)])[:, None, :]  # (m, 1, 2)
    a, e = (p - c)[None, :, :], (np.roll(p, -1, axis=0) - p)[None, :, :]
    den = cross2(u, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross2(a, e) / den
        s = cross2(a, u) / den
    t = np.where((s >= 0) & (s <= 1) & (t > 0), t, 0.0)
    r = t.max(axis=1)
    cn = np.fft.rfft(r) / m
    return np.abs(cn[: n_max + 1]) * np.r_[1.0, 2.0 * np.ones(n_max)] / np.abs(cn[0])


def _edges(polygons):
    """Edges ``a -> b`` of closed polygons and the polygon each belongs to."""
    a = np.concatenate([np.asarray(p, float) for p in polygons])
    b = np.concatenate([np.roll(np.asarray(p, float), -1, axis=0) for p in polygons])
    owner = np.repeat(np.arange(len(polygons)), [len(p) for p in polygons])
    return a, b, owner


def _point_segment(p, a, b):
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    return np.hypot(*(a + t[:, None] * d - p).T)


def _segment_distance(a, b, c, d):
    """Distances between segments ``a -> b`` and ``c -> d`` (row by row; 0 when they cross)."""
    out = np.minimum(np.minimum(_point_segment(a, c, d), _point_segment(b, c, d)),
                     np.minimum(_point_segment(c, a, b), _point_segment(d, a, b)))
    r, s = b - a, d - c
    den = cross2(r, s)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross2(c - a, s) / den
        u = cross2(c - a, r) / den
    cross = (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return np.where(cross, 0.0, out)


def touching_pairs(first, second=None, touch=0.0, period=None):
    """Pairs of polygons whose boundaries come within ``touch`` (µm) of each other.

    Parameters
    ----------
    first : list of (n_k, 2) float arrays, µm
    second : list of polygons or None
        None: pairs within ``first`` (``i < j``); else pairs (i of first, j of second).
    touch : float, µm (overlapping polygons touch at any ``touch >= 0``)
    period : float or None, µm: periodic images in x are included

    Returns
    -------
    (P, 2) int64, sorted, distinct
    """
    a, b, own = _edges(first)
    if second is None:
        c, d, oth = a, b, own
    else:
        c, d, oth = _edges(second)
    shifts = [0.0] if period is None else [-period, 0.0, period]
    c = np.concatenate([c + [s, 0.0] for s in shifts])
    d = np.concatenate([d + [s, 0.0] for s in shifts])
    oth = np.tile(oth, len(shifts))
    reach = 0.5 * (np.max(np.hypot(*(b - a).T)) + np.max(np.hypot(*(d - c).T))) + touch
    tree = cKDTree(0.5 * (c + d))
    hits = tree.query_ball_point(0.5 * (a + b), reach)
    i = np.repeat(np.arange(len(a)), [len(h) for h in hits])
    j = np.concatenate([np.asarray(h, np.int64) for h in hits]) if len(i) else np.zeros(0, np.int64)
    keep = own[i] != oth[j] if second is None else np.ones(len(i), bool)
    i, j = i[keep], j[keep]
    near = _segment_distance(a[i], b[i], c[j], d[j]) <= touch
    pairs = np.column_stack([own[i][near], oth[j][near]])
    if second is None:
        pairs = np.sort(pairs, axis=1)
    return np.unique(pairs, axis=0).astype(np.int64) if len(pairs) else np.zeros((0, 2), np.int64)


def packing(debris, below, above, period, touch, step):
    """Solid fraction and coordination of a layer of polygons between two walls.

    Parameters
    ----------
    debris : list of polygons, µm (world positions, any x: folded by the period)
    below : list of polygons whose upper envelope is the layer's floor (a workpiece)
    above : list of polygons whose lower envelope is its ceiling (a matrix; triangles do)
    period : float, µm
    touch : float, µm: two boundaries within it are in contact
    step : float, µm: sampling of the envelopes (hybrid.roughness.profile)

    Returns
    -------
    dict
        ``fraction`` (debris area / area between the envelopes), ``height`` (µm, mean
        distance between them), ``z_debris`` (2 debris-debris contacts / debris),
        ``z_total`` (walls counted too), ``rattlers`` (fraction of debris with fewer than two
        contacts of any kind), ``n`` (debris).
    """
    from hybrid.roughness import profile

    _, floor = profile(below, period, step, side="top")
    _, ceil = profile(above, period, step, side="bottom")
    height = float(np.mean(-ceil - floor))
    area = float(sum(abs(polygon_area(np.asarray(p, float))) for p in debris))
    n = len(debris)
    dd = touching_pairs(debris, touch=touch, period=period)
    walls = [touching_pairs(debris, w, touch=touch, period=period) for w in (below, above)]
    count = np.zeros(n, np.int64)
    np.add.at(count, dd.ravel(), 1)
    n_wall = 0
    for w in walls:
        hit = np.unique(w[:, 0]) if len(w) else np.zeros(0, np.int64)  # a debris touches a wall once
        count[hit] += 1
        n_wall += len(hit)
    return {"fraction": area / (height * period), "height": height, "z_debris": 2.0 * len(dd) / n,
            "z_total": (2.0 * len(dd) + n_wall) / n, "rattlers": float(np.mean(count < 2)), "n": n}
