"""Error against run time of the rigid DEM: flat and oblique impacts at several dt_safety.

Writes a CSV (case, dt_safety, steps, wall time, errors) and a log-log PNG of error against
wall time.  Usage:

    python benchmarks/dem_work_precision.py [--out out/dem_work_precision]
"""

import argparse
import csv
import os

import numpy as np

from hybrid.verify.impacts import flat_impact, oblique_impact

SAFETIES = [0.4, 0.2, 0.1, 0.05, 0.025, 0.0125]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="out/dem_work_precision")
    args = ap.parse_args()
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    flat_impact(dt_safety=0.5)  # compile
    rows = []
    def best(fn, **kw):  # the fastest of three runs: wall times of ms are noisy
        runs = [fn(**kw) for _ in range(3)]
        return min(runs, key=lambda r: r["wall_s"])

    for s in SAFETIES:
        r = best(flat_impact, dt_safety=s)
        rows.append({"case": "flat", "dt_safety": s, "steps": r["steps"], "wall_s": r["wall_s"],
                     "err_duration": abs(r["duration"] / r["duration_exact"] - 1),
                     "err_rebound": abs(r["rebound"] / r["v0"] - 1), "err_spin": np.nan,
                     "err_spin_disc_formula": np.nan,
                     "err_energy": r["ke_drift"]})
        o = best(oblique_impact, theta_deg=60.0, mu=0.1, dt_safety=s)
        rows.append({"case": "oblique-60deg", "dt_safety": s, "steps": o["steps"], "wall_s": o["wall_s"],
                     "err_duration": np.nan, "err_rebound": abs(o["et"] / o["et_exact"] - 1),
                     "err_spin": abs(o["spin"] / o["spin_exact_polygon"] - 1),
                     "err_spin_disc_formula": abs(o["spin"] / o["spin_exact"] - 1), "err_energy": np.nan})
    keys = list(rows[0])
    with open(args.out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)
    print(f"{'case':<15}{'dt_safety':>10}{'steps':>8}{'wall (s)':>10}{'duration':>11}{'rebound/et':>12}{'spin':>10}{'KE drift':>10}")
    for r in rows:
        print(f"{r['case']:<15}{r['dt_safety']:>10.4g}{r['steps']:>8}{r['wall_s']:>10.4f}{r['err_duration']:>11.2e}"
              f"{r['err_rebound']:>12.2e}{r['err_spin']:>10.2e}{r['err_energy']:>10.2e}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5), dpi=130)
    for case, key, mk, label in (("flat", "err_duration", "o-", "flat: contact duration"),
                                 ("flat", "err_rebound", "s-", "flat: rebound speed"),
                                 ("oblique-60deg", "err_spin", "v-", "oblique 60 deg: rebound spin"),
                                 ("oblique-60deg", "err_rebound", "^-", "oblique 60 deg: tangential restitution")):
        sel = [r for r in rows if r["case"] == case]
        w = np.array([r["wall_s"] for r in sel])
        e = np.array([max(r[key], 1e-16) for r in sel])
        ax.loglog(w, e, mk, label=label)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("relative error")
    ax.set_title("Rigid DEM: error against run time (dt_safety 0.4 ... 0.0125)\n"
                 "(gross sliding: the restitution is exact to round-off; the spin error is the 64-gon's)", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out + ".png")
    print(f"wrote {args.out}.csv and {args.out}.png")


if __name__ == "__main__":
    main()
