"""The cell-list detection against a brute-force scan of every (point, segment) pair.

The scenes mix short boundary segments with a few long ones (the coarse edge of a graded
mesh), which the detection bins as pieces: each pair must be found once, none missed, and in
the documented order, whatever the binning length and the period, serial or threaded.
"""

import numba
import numpy as np
import pytest

from hybrid.kernels.detection import CHUNK, KEEP, build_candidates, build_candidates_parallel, min_image


def _polygon(cx, cy, r, n, rng):
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    rr = r * rng.uniform(0.8, 1.2, n)
    return np.c_[cx + rr * np.cos(t), cy + rr * np.sin(t)]


def _scene(rng, period):
    """Small polygons (short segments) above and below a long-edged strip, points of several
    groups, some inactive, one sharp-corner flag set at random."""
    pts, segs, body = [], [], []
    off = 0
    polys = [_polygon(x, y, 0.9, int(rng.integers(20, 40)), rng)
             for x in np.linspace(1.0, 9.0, 6) for y in (-1.35, 1.2, 3.0)]
    # a strip whose lower edge has 3 long segments (the others short): y in [-0.4, 0.3]
    xs_top = np.linspace(10.0, 0.0, 101)
    strip = np.r_[np.c_[xs_top, np.full(101, 0.3)][:-1], np.c_[np.linspace(0.0, 10.0, 4), np.full(4, -0.4)][:-1]]
    k_strip = len(polys)
    polys.append(strip)
    # and a cloud of tiny triangles about the long edge, at every distance up to beyond the reach
    for cx, cy in zip(rng.uniform(0.0, 10.0, 400), rng.uniform(-1.0, 0.2, 400)):
        polys.append(_polygon(cx, cy, 0.01, 3, rng))
    for b, p in enumerate(polys):
        n = len(p)
        pts.append(p)
        segs.append(np.c_[np.arange(n), np.roll(np.arange(n), -1)] + off)
        body.append(np.full(n, b))
        off += n
    x = np.concatenate(pts)
    if period:
        x[:, 0] += rng.uniform(-0.5, 0.5)  # some points across the seam
    seg = np.concatenate(segs).astype(np.int64)
    pt_body = np.concatenate(body).astype(np.int64)
    nbod = len(polys)
    body_group = rng.integers(0, 2, nbod)
    body_group[k_strip] = 2
    pt_group = body_group[pt_body].astype(np.int64)
    pair_law = np.zeros((3, 3), np.int64)
    pair_law[1, 1] = -1  # group 1 does not meet itself
    pt_active = rng.uniform(size=len(x)) > 0.05
    pt_corner = rng.uniform(size=len(x)) > 0.9
    body_rank = rng.permutation(nbod).astype(np.int64)
    depth = np.where(rng.uniform(size=len(x)) > 0.97, rng.uniform(0.0, 0.3, len(x)), 0.0)
    return x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, depth


def _brute(x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin, depth):
    """Every (point, segment) pair tested, in numpy (a point's row against all segments)."""
    a, b = seg[:, 0], seg[:, 1]
    bj = pt_body[a]
    d = np.c_[min_image(x[b, 0] - x[a, 0], period), x[b, 1] - x[a, 1]]
    out = []
    for i in np.flatnonzero(pt_active):
        bi = pt_body[i]
        r = np.c_[min_image(x[i, 0] - x[a, 0], period), x[i, 1] - x[a, 1]]
        xi = np.clip((r * d).sum(1) / (d * d).sum(1), 0.0, 1.0)
        e = r - xi[:, None] * d
        ok = (pt_active[a] & (bj != bi) & ((body_rank[bi] <= body_rank[bj]) | pt_corner[i])
              & (pair_law[pt_group[i], pt_group[a]] >= 0)
              & ((e * e).sum(1) <= max(skin, skin + depth[i]) ** 2))
        s = np.flatnonzero(ok)
        out += [(int(i), int(q)) for q in s[np.lexsort((s, bj[s]))]]
    return out


@pytest.mark.parametrize("kernel", [build_candidates, build_candidates_parallel], ids=["serial", "threads"])
@pytest.mark.parametrize("period", [0.0, 10.0])
@pytest.mark.parametrize("piece", [0.0, 0.05, 0.15, 0.6])
def test_the_candidates_are_those_of_a_brute_force_scan(period, piece, kernel):
    _against_brute_force(period, piece, kernel, KEEP)


@pytest.mark.parametrize("kernel", [build_candidates, build_candidates_parallel], ids=["serial", "threads"])
@pytest.mark.parametrize("keep", [0, 1, 3])
def test_points_with_more_candidates_than_the_counting_pass_keeps_are_scanned_again(kernel, keep):
    """The counting pass keeps `KEEP` candidates per point for the filling pass; a point
    with more is found again: at any width the same candidates (many points have more than
    1 or 3 here, and many fewer)."""
    counts = _against_brute_force(10.0, 0.15, kernel, keep)
    assert (counts > max(keep, 1)).sum() > 20 and (counts[counts > 0] <= max(keep, 1)).sum() > 20


def _against_brute_force(period, piece, kernel, keep):
    rng = np.random.default_rng(7)
    x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, depth = _scene(rng, period)
    skin = 0.25
    d = x[seg[:, 1]] - x[seg[:, 0]]
    d[:, 0] = min_image(d[:, 0], period)
    lmax = np.sqrt((d ** 2).sum(1)).max()
    assert lmax > 3.0  # the long edge is there
    half = 0.5 * (min(lmax, piece) if piece > 0 else lmax)
    cell = (skin + depth.max() + half) * 1.000001
    cnt = np.zeros(1, np.int64)
    cp, cs = kernel(x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin,
                    cell, 4 * (len(x) + len(seg)) + 64, cnt, depth, piece, keep)
    want = _brute(x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, skin, depth)
    assert cnt[0] == len(cp) == len(want)
    assert list(zip(cp.tolist(), cs.tolist())) == want
    assert len(want) > 200
    # the polygons below the strip reach its long edge: those pairs are among the candidates
    long_seg = np.flatnonzero(np.sqrt((d ** 2).sum(1)) > 3.0)
    assert len(long_seg) == 3 and np.isin(cs, long_seg).sum() > 10
    return np.bincount(cp, minlength=len(x))


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
def test_the_threaded_kernel_gives_the_serial_candidates_at_every_thread_count():
    rng = np.random.default_rng(3)
    x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, depth = _scene(rng, 10.0)
    assert len(x) > CHUNK  # more than one chunk: the threaded scan runs
    args = (x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, 10.0, 0.12, 0.4, 10 ** 6)
    want = build_candidates(*args, np.zeros(1, np.int64), depth, 0.15)
    before = numba.get_num_threads()
    try:
        for nt in (1, 2):
            numba.set_num_threads(nt)
            got = build_candidates_parallel(*args, np.zeros(1, np.int64), depth, 0.15)
            assert np.array_equal(want[0], got[0]) and np.array_equal(want[1], got[1])
    finally:
        numba.set_num_threads(before)
