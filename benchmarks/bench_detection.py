"""The contact detection's cost against its binning length, on a case's own boundary.

    python benchmarks/bench_detection.py [--case cases/wear_paper.toml] [--factors 0 1 1.5 2 3]
                                         [--threads 2] [--repeat 5]

Builds the case's scene (for the paper's scene about a minute), then times the neighbour-list
rebuild's candidate search (`hybrid.kernels.detection.build_candidates`, threaded with
``--threads`` above 1; the best of ``--repeat`` calls) with segments longer than ``factor``
median boundary segments binned as pieces (`Interface.PIECE_FACTOR`; 0: every segment binned whole, the cell set by the longest
segment, as before pieces), and prints the cell size, the number of pieces and the time.
Every factor must give the same candidates, in the same order (checked). Nothing here is a
test: the times depend on the machine and its load.
"""

import argparse
import os
import sys
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import hybrid  # noqa: E402
from hybrid.kernels.detection import build_candidates, build_candidates_parallel, min_image  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=os.path.join(os.path.dirname(HERE), "cases", "wear_paper.toml"))
    ap.add_argument("--factors", type=float, nargs="+", default=[0.0, 1.0, 1.5, 2.0, 3.0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args(argv)
    with open(a.case, "rb") as fh:
        raw = tomllib.load(fh)
    raw["run"]["threads"] = a.threads
    t0 = time.perf_counter()
    scene = hybrid.build_scene(hybrid.load_case(raw, base_dir=os.path.dirname(os.path.abspath(a.case))))
    print(f"{a.case}: set-up {time.perf_counter() - t0:.1f} s, threads {a.threads}")
    iface, st = scene.model.interface, scene.state.iface
    x = st["x"]
    d = x[iface.seg[:, 1]] - x[iface.seg[:, 0]]
    d[:, 0] = min_image(d[:, 0], iface.period)
    slen = np.sqrt((d ** 2).sum(1))
    print(f"{len(x)} boundary points, {len(slen)} segments: median {np.median(slen):.4g} um, "
          f"longest {slen.max():.4g} um; skin {iface.skin:.4g} um")
    print(f"{'factor':>7} {'piece (um)':>11} {'min cell':>10} {'pieces':>9} {'candidates':>11} {'ms':>8}")
    ref = None
    kernel = build_candidates_parallel if a.threads > 1 else build_candidates
    for fac in a.factors:
        piece = fac * float(np.median(slen))
        iface.piece_len = piece  # the rebuild's own cell and reach at this length
        depth, cell = iface.detection_reach(st)
        best = np.inf
        for _ in range(a.repeat):
            cnt = np.zeros(1, np.int64)
            t1 = time.perf_counter()
            cp, cs = kernel(x, iface.seg, iface.pt_body, iface.pt_group, st["pt_active"], iface.pt_corner,
                                      iface.body_rank, iface.pair_law, iface.period, iface.skin, cell,
                                      iface.max_cells, cnt, depth, piece)
            best = min(best, time.perf_counter() - t1)
        if ref is None:
            ref = (cp, cs)
        elif not (np.array_equal(ref[0], cp) and np.array_equal(ref[1], cs)):
            raise SystemExit(f"factor {fac}: other candidates than factor {a.factors[0]}")
        pieces = int(np.maximum(1, np.ceil(slen / piece)).sum()) if piece > 0 else len(slen)
        print(f"{fac:7.2f} {piece:11.4g} {cell:10.4g} {pieces:9d} {len(cp):11d} {1e3 * best:8.1f}")
    print("same candidates at every factor")


if __name__ == "__main__":
    main()
