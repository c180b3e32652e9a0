"""Paper-like matrix sample: roughness next to the paper's Table 2, grain sizes, bonding.

    python benchmarks/generate_report.py            # the defaults, 3 seeds
    python benchmarks/generate_report.py --scan     # also scan the cleaning/keep thresholds

The matrix is the paper's: 200 x 20 µm, periodic in x, lognormal grains of mean equivalent
diameter 2.3 µm (Table 1); the profile is sampled at 0.05 µm (node_spacing / 2).
"""

import argparse
import itertools
import time

import numpy as np

from hybrid.case.check import Where
from hybrid.generate import validate_generator
from hybrid.generate import voronoi_matrix as vm
from hybrid.generate.metrics import bonded_fraction, equivalent_diameters
from hybrid.roughness import moments, profile

TABLE2 = {"Ra": 0.5331, "Rq": 0.6048, "Rsk": 0.5804, "Rku": 2.0864}
L = 200.0


def sample(seed, **keys):
    t = validate_generator({"kind": "voronoi-matrix", "group": "grains", "material": "cobalt",
                            "y": [0.0, 20.0], **keys}, Where(None, "generators[0]"))
    t0 = time.perf_counter()
    polys, info = vm.generate(t, {"periodic_x": L, "seed": seed}, np.random.default_rng(seed))
    info["seconds"] = time.perf_counter() - t0
    x, z = profile(polys, L, 0.05)
    return t, polys, info, moments(z), z


def distance(m):
    """Sum of squared relative deviations from Table 2."""
    return sum(((m[k] - v) / v) ** 2 for k, v in TABLE2.items())


def report(seeds, keys, bonding=True):
    rows = []
    for s in seeds:
        t, polys, info, m, z = sample(s, **keys)
        d = equivalent_diameters(polys)
        row = {**m, "mean_d": d.mean(), "cv_d": d.std() / d.mean(), "n": len(polys), "z_mean": z.mean(),
               "hist": info["histogram_error"], "iters": info["iterations"], "collapsed": info["collapsed"],
               "cut": info["cut"], "s": info["seconds"]}
        if bonding:
            row["bonded"] = bonded_fraction(polys, 0.01, L, y_top=20.0)["fraction"]
        rows.append(row)
    return t, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--scan", action="store_true")
    args = ap.parse_args()
    seeds = list(range(args.seeds))
    t, rows = report(seeds, {})
    print(f"paper-like matrix, defaults: size {t['size']}, keep_fraction {t['keep_fraction']}, "
          f"min_angle_deg {t['min_angle_deg']}, min_edge {t['min_edge']:.3f} µm")
    print(f"{'':8s}" + "".join(f"{k:>9s}" for k in TABLE2) + f"{'mean d':>9s}{'CV d':>8s}{'grains':>8s}"
          f"{'hist.err':>9s}{'iter':>6s}{'collapsed':>10s}{'cut':>5s}{'bonded':>8s}{'z mean':>8s}{'s':>6s}")
    print(f"{'Table 2':8s}" + "".join(f"{v:9.4f}" for v in TABLE2.values()))
    for s, r in zip(seeds, rows):
        print(f"{'seed ' + str(s):8s}" + "".join(f"{r[k]:9.4f}" for k in TABLE2)
              + f"{r['mean_d']:9.3f}{r['cv_d']:8.3f}{r['n']:8d}{r['hist']:9.3f}{r['iters']:6d}"
              f"{r['collapsed']:10d}{r['cut']:5d}{r['bonded']:8.4f}{r['z_mean']:8.3f}{r['s']:6.2f}")
    mean = {k: np.mean([r[k] for r in rows]) for k in TABLE2}
    print(f"{'mean':8s}" + "".join(f"{mean[k]:9.4f}" for k in TABLE2) + f"   distance to Table 2: {distance(mean):.3f}")
    if not args.scan:
        return
    print("\nscan (mean over seeds; distance = sum of squared relative deviations from Table 2)")

    def run(cv, keep, ang, edge):
        keys = {"size": {"mean": 2.3, "cv": cv}, "keep_fraction": keep, "min_angle_deg": ang,
                "min_edge": edge * 2.3}
        _, rs = report(seeds, keys, bonding=False)
        m = {k: np.mean([r[k] for r in rs]) for k in TABLE2}
        print(f"{cv:5.2f}{keep:6.2f}{ang:6.0f}{edge:7.2f}" + "".join(f"{m[k]:8.3f}" for k in TABLE2)
              + f"{distance(m):7.3f}", flush=True)
        return distance(m), cv, keep

    head = f"{'cv':>5s}{'keep':>6s}{'angle':>6s}{'edge/d':>7s}" + "".join(f"{k:>8s}" for k in TABLE2) + f"{'dist':>7s}"
    print("1. spread and keep rule, default cleaning\n" + head)
    best = min(run(cv, keep, 30.0, 0.1) for cv, keep in itertools.product((0.1, 0.15, 0.2, 0.25, 0.35),
                                                                          (0.2, 0.25, 0.3, 0.4, 0.5)))
    print(f"2. cleaning thresholds at the best (cv {best[1]}, keep_fraction {best[2]})\n" + head)
    for ang, edge in itertools.product((0.0, 30.0, 45.0, 60.0), (0.0, 0.1, 0.2)):
        run(best[1], best[2], ang, edge)

if __name__ == "__main__":
    main()
