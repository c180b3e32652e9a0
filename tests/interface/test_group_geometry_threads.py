"""The threaded contact geometry (`group_geometry_parallel`, ``[run] threads`` > 1) against
the serial kernel: every group's closest segment, parameter, gap, normal and tributary
length with the same bits, in the three modes, at every thread count."""

import numba
import numpy as np
import pytest

from hybrid.kernels.contact_geometry import (CHUNK, CLOSEST, CONTACT, PROJECTING, candidate_groups, group_geometry,
                                             group_geometry_parallel)
from hybrid.kernels.detection import build_candidates
from tests.interface.test_detection import _scene


def _groups(period):
    rng = np.random.default_rng(11)
    x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, depth = _scene(rng, period)
    cp, cs = build_candidates(x, seg, pt_body, pt_group, pt_active, pt_corner, body_rank, pair_law, period, 0.3,
                              0.4, 10 ** 6, np.zeros(1, np.int64), depth, 0.15)
    start, gpt, _ = candidate_groups(cp, cs, seg, pt_body, np.zeros(1, np.int64))
    ns = len(seg)
    seg_of_a = np.full(len(x), -1, np.int64)
    seg_of_b = np.full(len(x), -1, np.int64)
    seg_of_a[seg[:, 0]] = np.arange(ns)  # the segment that starts at the point
    seg_of_b[seg[:, 1]] = np.arange(ns)  # and the one that ends there
    d = x[seg[:, 1]] - x[seg[:, 0]]
    half0 = 0.5 * np.hypot(d[:, 0], d[:, 1])
    weight = rng.uniform(0.5, 1.5, len(x))
    return (x, seg, seg_of_a, seg_of_b, weight, half0, start, gpt, cs, period)


def _run(kernel, args, mode):
    g = len(args[7])
    out = (np.full(g, -7, np.int64), np.zeros(g), np.zeros(g), np.zeros(g), np.zeros((g, 2)), np.zeros(g, bool),
           np.zeros(g, bool))
    kernel(*args, mode, *out)
    return out


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
@pytest.mark.parametrize("period", [0.0, 10.0])
def test_the_threaded_geometry_has_the_serial_bits(period):
    args = _groups(period)
    assert len(args[7]) > 2 * CHUNK  # several chunks
    before = numba.get_num_threads()
    try:
        for mode in (PROJECTING, CONTACT, CLOSEST):
            want = _run(group_geometry, args, mode)
            assert (want[0] >= 0).sum() > 100 and (want[2] < 0).sum() > 10  # segments found, some inside
            for nt in (1, 2):
                numba.set_num_threads(nt)
                got = _run(group_geometry_parallel, args, mode)
                for a, b in zip(want, got):
                    assert np.array_equal(a, b, equal_nan=True)
    finally:
        numba.set_num_threads(before)
