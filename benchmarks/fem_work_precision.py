"""Error against run time of the FEM base: Flamant and Hertz, P1 / P2 / Q1, 4+ resolutions.

    python benchmarks/fem_work_precision.py [-o out/fem_work_precision] [--no-hertz]

Writes ``<out>.csv`` (case, element, h, dofs, error, wall_s) and ``<out>.png`` (log-log error
against wall time, one line per case and element) and prints the table.  Flamant error: the
relative L2 stress error; Hertz error: max(|a / a_H - 1|, |p_max / p_0 - 1|).
"""

import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from hybrid.verify.fem import flamant, hertz  # noqa: E402

FLAMANT_H = {"P1": (0.25, 0.125, 0.0625, 0.03125, 0.015625),
             "Q1": (0.25, 0.125, 0.0625, 0.03125, 0.015625),
             "P2": (0.25, 0.125, 0.0625, 0.03125)}
HERTZ_H = {"P1": (0.16, 0.11, 0.08, 0.055), "Q1": (0.16, 0.11, 0.08, 0.055),
           "P2": (0.32, 0.22, 0.16, 0.11)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--out", default="out/fem_work_precision")
    ap.add_argument("--no-hertz", action="store_true")
    args = ap.parse_args()
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    rows = []
    cases = [("flamant", flamant, FLAMANT_H)] + ([] if args.no_hertz else [("hertz", hertz, HERTZ_H)])
    print(f"{'case':8s} {'elem':4s} {'h':>8s} {'DOFs':>7s} {'error':>10s} {'wall_s':>8s}")
    for name, fn, hs in cases:
        for element, hlist in hs.items():
            for h in hlist:
                r = fn(element, h)
                rows.append({"case": name, "element": element, "h": h, "dofs": r["dofs"],
                             "error": r["error"], "wall_s": r["wall_s"]})
                print(f"{name:8s} {element:4s} {h:8.4f} {r['dofs']:7d} {r['error']:10.3e} "
                      f"{r['wall_s']:8.2f}", flush=True)
    with open(args.out + ".csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for name, marker in (("flamant", "o"), ("hertz", "s")):
        for element in ("P1", "P2", "Q1"):
            sel = [r for r in rows if r["case"] == name and r["element"] == element]
            if sel:
                ax.loglog([r["wall_s"] for r in sel], [r["error"] for r in sel], marker=marker,
                          label=f"{name} {element}")
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("error")
    ax.set_title("FEM base: error against run time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out + ".png", dpi=120)
    print(f"wrote {args.out}.csv and {args.out}.png")


if __name__ == "__main__":
    main()
