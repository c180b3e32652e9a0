"""The cohesion's error against run time: damage of a bonded FEM pair after a fixed loading
(thrown apart, ringing, fatigue on) at several dt_safety values.

Printed and written: CSV (dt_safety, steps, wall time, mean D, error against a Richardson
extrapolation of the two finest runs) and a log-log PNG of the error against wall time.

    python benchmarks/czm_convergence.py [out_prefix]
"""

import csv
import sys
import time

import numpy as np

sys.path.insert(0, ".")
from tests.verification.test_czm_deformable import damage_after_loading  # noqa: E402


def main(prefix="docs/figures/czm_convergence"):
    rows = []
    for s in (0.4, 0.2, 0.1, 0.05, 0.025):
        t0 = time.perf_counter()
        m, x, n = damage_after_loading(s)
        rows.append({"dt_safety": s, "steps": n, "wall_s": time.perf_counter() - t0, "D_mean": m, "D_max": x})
    d = np.array([r["D_mean"] for r in rows])
    order = np.log2(abs(d[-3] - d[-2]) / abs(d[-2] - d[-1]))
    d_inf = d[-1] + (d[-1] - d[-2]) / (2.0 ** order - 1.0)
    print(f"observed order {order:.2f}, extrapolated mean D {d_inf:.6f}")
    print(f"{'dt_safety':>9} {'steps':>6} {'wall s':>7} {'mean D':>9} {'rel. error':>10}")
    for r in rows:
        r["error"] = abs(r["D_mean"] - d_inf) / d_inf
        print(f"{r['dt_safety']:9.3f} {r['steps']:6d} {r['wall_s']:7.2f} {r['D_mean']:9.6f} {r['error']:10.2e}")
    with open(prefix + ".csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    ax.loglog([r["wall_s"] for r in rows], [r["error"] for r in rows], "o-")
    for r in rows:
        ax.annotate(f"{r['dt_safety']:g}", (r["wall_s"], r["error"]), fontsize=7)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("relative error of mean D")
    ax.set_title("cohesion: damage error against run time")
    fig.tight_layout()
    fig.savefig(prefix + ".png", dpi=120)
    print("->", prefix + ".csv", prefix + ".png")


if __name__ == "__main__":
    main(*sys.argv[1:])
