"""Oblique impacts of a 64-gon disc on a fixed wall over the whole range of incidence
(Chung & Ooi 2011, test 4, in 2D): tangential restitution and rebound spin against the
analytic gross-sliding values, and the computed curve where the contact sticks.

    python benchmarks/oblique_curve.py [--mu 0.3] [--out docs/figures/oblique_curve]
"""

import argparse
import csv
import os

import numpy as np

from hybrid.verify.impacts import oblique_impact


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mu", type=float, default=0.3)
    ap.add_argument("--out", default="docs/figures/oblique_curve")
    ap.add_argument("--dt-safety", type=float, default=0.05)
    args = ap.parse_args()
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    rows = []
    print(f"{'theta':>6} {'regime':>8} {'e_n':>7} {'e_t':>8} {'e_t exact':>9} {'spin R/v_n':>10} {'exact':>8}")
    for th in (5, 10, 20, 30, 40, 45, 50, 55, 60, 65, 70, 75, 80, 85):
        r = oblique_impact(float(th), args.mu, dt_safety=args.dt_safety)
        gross = r["gross_sliding"]
        spin_n = r["spin"] * r["radius"] / r["vn"]
        exact_spin_n = r["spin_exact_polygon"] * r["radius"] / r["vn"] if gross else np.nan
        rows.append({"theta_deg": th, "gross_sliding": gross, "e_n": r["e"], "e_t": r["et"],
                     "e_t_exact": r["et_exact"] if gross else np.nan, "spin_R_over_vn": spin_n,
                     "spin_exact": exact_spin_n})
        print(f"{th:>6} {'sliding' if gross else 'sticking':>8} {r['e']:>7.4f} {r['et']:>8.4f} "
              f"{rows[-1]['e_t_exact']:>9.4f} {spin_n:>10.4f} {exact_spin_n:>8.4f}")
    with open(args.out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    th = np.array([r["theta_deg"] for r in rows], float)
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.8), dpi=130)
    ax[0].plot(th, [r["e_t"] for r in rows], "o-", label="hybrid")
    ax[0].plot(th, [r["e_t_exact"] for r in rows], "k--", label="gross sliding, analytic")
    ax[0].set_ylabel("tangential restitution v_t' / v_t")
    ax[1].plot(th, [r["spin_R_over_vn"] for r in rows], "o-", label="hybrid")
    ax[1].plot(th, [r["spin_exact"] for r in rows], "k--", label="gross sliding, analytic")
    ax[1].set_ylabel("rebound spin  omega R / v_n")
    for a in ax:
        a.set_xlabel("incidence (deg from the normal)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(f"64-gon disc on a fixed wall, mu = {args.mu}, elastic (Chung & Ooi test 4 in 2D)", fontsize=9)
    fig.tight_layout()
    fig.savefig(args.out + ".png")
    print(f"wrote {args.out}.csv and {args.out}.png")


if __name__ == "__main__":
    main()
