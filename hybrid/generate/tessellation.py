"""Voronoi tessellation of a box, periodic in x or walled, with cell sizes driven to targets.

The box is ``[x0, x0 + L] x [y_lo, y_hi]``. Walls are made by mirror seeds (a cell next to a
wall is cut exactly by it: a flat edge); periodicity by copies of the seeds shifted by +-L.
Everything is computed from one ``scipy.spatial.Delaunay`` of the augmented seed set: each
Voronoi vertex is the circumcentre of a Delaunay triangle, and is identified by the seeds that
make it (seed index, periodic shift, mirror), so that the two copies of a vertex on either
side of the periodic seam are one vertex of the tessellation, exactly ``L`` apart.
"""

import numpy as np
from scipy.spatial import Delaunay, cKDTree

from hybrid.geometry import cross2, triangle_area

__all__ = ["Box", "augment", "cell_areas", "relax_to_areas", "histogram_error", "tessellate"]


class Box:
    """Rectangle ``[x0, x0 + length] x [y_lo, y_hi]``, periodic in x if ``periodic``."""

    def __init__(self, x0, length, y_lo, y_hi, periodic):
        self.x0, self.length, self.y_lo, self.y_hi = float(x0), float(length), float(y_lo), float(y_hi)
        self.periodic = bool(periodic)

    @property
    def area(self):
        return self.length * (self.y_hi - self.y_lo)

    def wrap(self, p):
        """Fold seeds back into the box (x modulo L if periodic, else clipped; y clipped)."""
        p = np.array(p, dtype=float)
        eps = 1e-9 * self.length
        if self.periodic:
            p[:, 0] = self.x0 + np.mod(p[:, 0] - self.x0, self.length)
        else:
            p[:, 0] = np.clip(p[:, 0], self.x0 + eps, self.x0 + self.length - eps)
        p[:, 1] = np.clip(p[:, 1], self.y_lo + eps, self.y_hi - eps)
        return p


def augment(seeds, box, band):
    """Seeds plus their periodic copies and wall mirrors within ``band`` of the box edges.

    Returns
    -------
    pts : (m, 2) float, µm
    orig : (m,) int64, index of the seed each point copies
    shift : (m,) int64, periodic shift in units of L
    mirror : (m,) int64, 0 none, 1 across y_lo, 2 across y_hi, 3 across x0, 4 across x0 + L
    """
    n = len(seeds)
    idx = np.arange(n, dtype=np.int64)
    P, O, S, M = [seeds], [idx], [np.zeros(n, np.int64)], [np.zeros(n, np.int64)]
    L = box.length
    x = seeds[:, 0]
    if box.periodic:
        for s, sel in ((1, x < box.x0 + band), (-1, x > box.x0 + L - band)):
            if band >= L:
                sel = np.ones(n, bool)
            P.append(seeds[sel] + [s * L, 0.0])
            O.append(idx[sel]), S.append(np.full(sel.sum(), s, np.int64)), M.append(np.zeros(sel.sum(), np.int64))
    else:
        for m, sel, x_w in ((3, x < box.x0 + band, box.x0), (4, x > box.x0 + L - band, box.x0 + L)):
            q = seeds[sel].copy()
            q[:, 0] = 2 * x_w - q[:, 0]
            P.append(q), O.append(idx[sel]), S.append(np.zeros(sel.sum(), np.int64)), M.append(np.full(sel.sum(), m, np.int64))
    pts, o, s, mm = np.concatenate(P), np.concatenate(O), np.concatenate(S), np.concatenate(M)
    Q, QO, QS, QM = [pts], [o], [s], [mm]
    for m, y_w in ((1, box.y_lo), (2, box.y_hi)):
        sel = np.abs(pts[:, 1] - y_w) < band
        q = pts[sel].copy()
        q[:, 1] = 2 * y_w - q[:, 1]
        Q.append(q), QO.append(o[sel]), QS.append(s[sel])
        QM.append(np.where(mm[sel] > 0, 10 * m + mm[sel], m))
    return np.concatenate(Q), np.concatenate(QO), np.concatenate(QS), np.concatenate(QM)


def _triangles(pts):
    tri = Delaunay(pts).simplices.astype(np.int64)
    a, b, c = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    cw = cross2(b - a, c - a) < 0
    tri[cw] = tri[cw][:, [0, 2, 1]]
    a, b, c = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    # circumcentres
    ba, ca = b - a, c - a
    d = 2.0 * cross2(ba, ca)
    bb, cc = np.sum(ba * ba, 1), np.sum(ca * ca, 1)
    ux = (ca[:, 1] * bb - ba[:, 1] * cc) / d
    uy = (ba[:, 0] * cc - ca[:, 0] * bb) / d
    return tri, a + np.column_stack([ux, uy])


def cell_areas(seeds, box, band):
    """Areas (µm^2), centroids (µm) and neighbour pairs of the Voronoi cells of ``seeds``.

    Returns
    -------
    area : (n,) float
    centroid : (n, 2) float
    pairs : (k, 2) int64, neighbouring seeds ``(i, j)``, each pair once per shared edge
    pair_vec : (k, 2) float, vector from seed i to the (periodic image of) seed j
    """
    n = len(seeds)
    pts, orig, shift, mirror = augment(seeds, box, band)
    tri, cc = _triangles(pts)
    area = np.zeros(n)
    mom = np.zeros((n, 2))
    for r in range(3):
        i, j, k = tri[:, r], tri[:, (r + 1) % 3], tri[:, (r + 2) % 3]
        sel = i < n
        i, j, k, c = i[sel], j[sel], k[sel], cc[sel]
        p = pts[i]
        mij, mik = 0.5 * (p + pts[j]), 0.5 * (p + pts[k])
        a1, a2 = triangle_area(p, mij, c), triangle_area(p, c, mik)
        np.add.at(area, i, a1 + a2)
        np.add.at(mom, i, a1[:, None] * (p + mij + c) / 3 + a2[:, None] * (p + c + mik) / 3)
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    e = e[(e[:, 0] < n) & (mirror[e[:, 1]] == 0)]
    e = e[((e[:, 1] < n) & (e[:, 0] < e[:, 1])) | (shift[e[:, 1]] > 0)]  # each neighbour pair once
    e = np.unique(e, axis=0)
    pairs = np.column_stack([e[:, 0], orig[e[:, 1]]])
    vec = pts[e[:, 1]] - pts[e[:, 0]]
    return area, mom / area[:, None], pairs, vec


def histogram_error(areas, target_areas, n_bins=None):
    """Binned mismatch of two area samples: half the L1 distance of their histograms.

    Bins are equal-count bins of ``target_areas``; the result is the fraction of cells that
    would have to change bin for the histograms to agree (0 = identical, 1 = disjoint).
    """
    n = len(target_areas)
    if n_bins is None:
        n_bins = int(np.clip(n // 25, 4, 20))
    edges = np.quantile(target_areas, np.linspace(0, 1, n_bins + 1))
    edges[0], edges[-1] = -np.inf, np.inf
    h1 = np.histogram(areas, edges)[0] / len(areas)
    h0 = np.histogram(target_areas, edges)[0] / n
    return 0.5 * float(np.abs(h1 - h0).sum())


def _group_targets(target_sorted, n_g, total):
    """An even subsample of ``n_g`` of the sorted targets (its quantiles), scaled to ``total``."""
    k = np.clip(np.round((np.arange(n_g) + 0.5) / n_g * len(target_sorted) - 0.5), 0,
                len(target_sorted) - 1).astype(np.int64)
    t = target_sorted[k]
    return t * (total / t.sum())


def relax_to_areas(seeds, target_areas, box, band, tol=0.1, max_iter=300, gain=1.0, lloyd=0.1,
                   min_iter=5, group_of=None):
    """Move seeds until the histogram of cell areas matches ``target_areas``.

    Each step ranks the cells by area and gives the k-th smallest cell the k-th smallest
    target (so the histogram, not each cell, is matched). A cell whose area is too small
    pushes its neighbours' seeds away (too large: pulls them in), in proportion to its
    relative area error; a Lloyd step toward the centroid keeps cells rounded. It stops once
    the histogram error (:func:`histogram_error`) and ten times the mean relative mismatch
    of the sorted equivalent diameters are both below ``tol``, and returns the best state met.

    ``group_of(centroids) -> (n,) int`` splits the cells into groups (the matrix: cells that
    will be kept, and the margin below the surface); each group is then matched on its own to
    the quantiles of the target, so that the kept cells alone follow the distribution.

    Returns
    -------
    seeds : (n, 2) float, µm
    info : dict with ``iterations`` and ``histogram_error`` (the worst group's)
    """
    target_sorted = np.sort(np.asarray(target_areas, dtype=float))
    x = box.wrap(seeds)
    err = np.inf
    it = 0
    best = (np.inf, x, np.inf)
    for it in range(max_iter + 1):
        a, c, pairs, vec = cell_areas(x, box, band)
        grp = np.zeros(len(a), np.int64) if group_of is None else np.asarray(group_of(c), np.int64)
        t = np.empty_like(a)
        err = e_size = 0.0
        for g in np.unique(grp):
            sel = np.nonzero(grp == g)[0]
            tg = _group_targets(target_sorted, len(sel), a[sel].sum()) if group_of is not None else target_sorted
            order = np.argsort(a[sel])
            t[sel[order]] = tg
            err = max(err, histogram_error(a[sel], tg))
            # mismatch of the sorted equivalent diameters (drives mean and spread, not just bins)
            e_size = max(e_size, float(np.abs(np.sqrt(a[sel][order] / tg) - 1.0).mean()))
        t *= a.sum() / t.sum()
        score = max(err, 10.0 * e_size)
        if score < best[0]:
            best = (score, x, err)
        if score < tol and it >= min_iter or it == max_iter:
            break
        rel = np.clip((t - a) / t, -0.5, 0.5)
        dx = np.zeros_like(x)
        i, j = pairs[:, 0], pairs[:, 1]
        cnt = np.bincount(i, minlength=len(x)) + np.bincount(j, minlength=len(x))
        np.add.at(dx, j, 0.5 * gain * rel[i, None] * vec)
        np.add.at(dx, i, -0.5 * gain * rel[j, None] * vec)
        dx *= 6.0 / np.maximum(cnt, 1)[:, None]  # a cell has about 6 neighbours
        dx += lloyd * (c - x)
        x = box.wrap(x + dx)
    _, x, err = best
    return x, {"iterations": it, "histogram_error": float(err)}


def tessellate(seeds, box, band):
    """Voronoi cells of ``seeds`` as a shared vertex graph.

    Returns
    -------
    vertices : (nv, 2) float, µm, one per vertex of the tessellation (periodic copies merged)
    cells : list of (k, 2) int64 arrays, per seed its vertices counter-clockwise as rows
        ``(vertex, shift)``: the position is ``vertices[vertex] + (shift * L, 0)``
    """
    n = len(seeds)
    pts, orig, shift, mirror = augment(seeds, box, band)
    tri, cc = _triangles(pts)
    keep = np.any(tri < n, axis=1)
    tri, cc = tri[keep], cc[keep]
    # identify each circumcentre by its three generators, up to a common periodic shift
    o, s, m = orig[tri], shift[tri], mirror[tri]
    smin = s.min(axis=1)
    key = np.stack([o, s - smin[:, None], m], axis=2)  # (t, 3, 3)
    order = np.lexsort((key[:, :, 2], key[:, :, 1], key[:, :, 0]))  # sort corners within triangle
    key = np.take_along_axis(key, order[:, :, None], axis=1).reshape(len(tri), 9)
    uniq, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.ravel()
    base = cc[first] - np.column_stack([smin[first] * box.length, np.zeros(len(first))])
    # cocircular seeds (always the case for a seed, its neighbour and their wall mirrors) give
    # two triangles with one circumcentre: make them one vertex
    canon = np.arange(len(base))
    tol = 1e-9 * max(box.length, box.y_hi - box.y_lo)
    for a, b in sorted(cKDTree(base).query_pairs(tol)):
        ra, rb = canon[a], canon[b]
        while canon[ra] != ra:
            ra = canon[ra]
        while canon[rb] != rb:
            rb = canon[rb]
        canon[max(ra, rb)] = min(ra, rb)
    for k in range(len(canon)):
        canon[k] = canon[canon[k]]
    used, inv_c = np.unique(canon, return_inverse=True)
    vertices = base[used]
    inv = inv_c[inv]
    # vertex of triangle t as seen by its corner: (inv[t], smin[t] - shift of that corner)
    rows, vid, vsh, ang = [], [], [], []
    for r in range(3):
        sel = tri[:, r] < n
        i = tri[sel, r]
        rows.append(i)
        vid.append(inv[sel])
        vsh.append(smin[sel])
        d = cc[sel] - pts[i]
        ang.append(np.arctan2(d[:, 1], d[:, 0]))
    rows, vid, vsh, ang = map(np.concatenate, (rows, vid, vsh, ang))
    o2 = np.lexsort((ang, rows))
    rows, vid, vsh = rows[o2], vid[o2], vsh[o2]
    splits = np.cumsum(np.bincount(rows, minlength=n))[:-1]
    cells = []
    for v, s in zip(np.split(vid, splits), np.split(vsh, splits)):
        rows = np.column_stack([v, s])
        same = np.all(rows == np.roll(rows, 1, axis=0), axis=1)
        cells.append(rows[~same] if len(rows) > 1 else rows)
    return vertices, cells
