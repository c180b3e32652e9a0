"""The table of the model-changing speed-ups (issue 11, item 8) from a run of
benchmarks/model_changes.toml.

    hybrid sweep benchmarks/model_changes.toml -o model_changes
    python benchmarks/model_changes.py model_changes [-o docs/figures/model_changes]

For every point: first ejection time, steady wear rate (`hybrid.sweep.point_summary`), final
h_w and h_d, the damage histogram of the grains' nodes at the last frame, the roughness
moments at the last frame, the energy-ledger error, steps, mean step and CPU time. Then per
variant (the points' ``bms``, ``mnm``, ``dts`` = dt_safety and ``reach`` = dt_contact_reach
values, 0 for "candidates"): the mean over its
seeds, and its difference to the reference model (bms = 0, mnm = 0 at the demo's dt_safety
0.6) at the same seeds against the reference's own seed-to-seed spread. Writes model_changes.csv, variants.csv and
curves.png (h_w(t), h_d(t) of every point) into the output folder.
"""

import argparse
import csv
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

#: the wear demo's own dt_safety: the reference model's
REFERENCE_DT_SAFETY = 0.6
BINS = (0.0, 0.01, 0.2, 0.5, 0.8, 0.999, 1.0 + 1e-12)
METRICS = ("first_ejection_us", "steady_rate_um_per_us", "h_w_um", "h_d_um", "mean_damage",
           "Ra", "Rq", "Rsk", "Rku", "balance_error", "dt_mean_us", "cpu_time_s")


def point_row(path):
    """The scalars of one result file (see the module)."""
    import h5py

    from hybrid.io.results import read_summary
    from hybrid.sweep import point_summary

    row = point_summary(path)
    with h5py.File(path, "r") as f:
        t = f["time"][:]
        ej = f["wear/ejected"][:]
        k = np.flatnonzero(ej >= 1)
        row["first_ejection_us"] = float(t[k[0]]) if len(k) else math.nan
        for m in ("Ra", "Rq", "Rsk", "Rku"):
            row[m] = float(f[f"wear/{m}"][-1])
        d = f["nodes/grains/damage"][-1]
        act = f["nodes/grains/active"][-1].astype(bool)
        d = d[act]
        row["mean_damage"] = float(d.mean()) if len(d) else math.nan
        hist, _ = np.histogram(d, bins=BINS)
        for lo, hi, n in zip(BINS[:-1], BINS[1:], hist):
            row[f"D_{lo:g}_{min(hi, 1.0):g}"] = int(n)
        row["t"], row["h_w_t"], row["h_d_t"] = t, f["wear/h_w"][:], f["wear/h_d"][:]
    row["read_balance"] = read_summary(path)["balance_error"]
    return row


def _reach(value):
    """A point's ``dt_contact_reach`` as a number: 0 for ``"candidates"`` (or absent)."""
    return 0.0 if value in (None, "", "candidates") else float(value)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", help="the sweep's output folder (summary.csv and the result files)")
    ap.add_argument("-o", "--output", help="folder for the tables and the figure (default: FOLDER)")
    args = ap.parse_args(argv)
    out = args.output or args.folder
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(args.folder, "summary.csv"), newline="") as fh:
        points = [r for r in csv.DictReader(fh)]
    rows = []
    for p in points:
        path = os.path.join(args.folder, p["name"] + ".h5")
        if p.get("status") == "failed" or not os.path.exists(path):
            print(f"{p['name']}: {p.get('status')} {p.get('error', '')}")
            continue
        r = point_row(path)
        r.update(name=p["name"], seed=int(float(p["seed"])), bms=float(p["bms"]), mnm=float(p["mnm"]),
                 dts=float(p.get("dts") or REFERENCE_DT_SAFETY), reach=_reach(p.get("reach")))
        rows.append(r)
    hist_keys = [k for k in rows[0] if k.startswith("D_")] if rows else []
    cols = ["name", "seed", "bms", "mnm", "dts", "reach", *METRICS, *hist_keys]
    with open(os.path.join(out, "model_changes.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([r[c] if not isinstance(r[c], float) else f"{r[c]:.6g}" for c in cols])
    key = lambda r: (r["bms"], r["mnm"], r["dts"], r["reach"])  # noqa: E731
    ref = {r["seed"]: r for r in rows if key(r) == (0.0, 0.0, REFERENCE_DT_SAFETY, 0.0)}
    variants = sorted({key(r) for r in rows})
    vrows = []
    for v in variants:
        mine = [r for r in rows if key(r) == v]
        line = {"bms": v[0], "mnm": v[1], "dts": v[2], "reach": v[3],
                "seeds": " ".join(str(r["seed"]) for r in mine)}
        for m in METRICS:
            vals = np.array([r[m] for r in mine], float)
            line[f"{m}_mean"] = float(np.nanmean(vals)) if np.isfinite(vals).any() else math.nan
            diffs = [r[m] - ref[r["seed"]][m] for r in mine if r["seed"] in ref]
            line[f"{m}_diff_to_reference"] = float(np.nanmean(diffs)) if diffs else math.nan
            spread = np.array([ref[s][m] for s in ref], float)
            line[f"{m}_reference_std"] = float(np.nanstd(spread, ddof=1)) if np.isfinite(spread).sum() > 1 else math.nan
        vrows.append(line)
    with open(os.path.join(out, "variants.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(vrows[0]))
        w.writeheader()
        for line in vrows:
            w.writerow({k: (f"{x:.6g}" if isinstance(x, float) else x) for k, x in line.items()})
    print(f"{'point':<28}" + "".join(f"{m[:12]:>13}" for m in METRICS))
    for r in rows:
        print(f"{r['name']:<28}" + "".join(f"{r[m]:>13.4g}" for m in METRICS))
    _figure(rows, os.path.join(out, "curves.png"))
    print(os.path.join(out, "model_changes.csv"), os.path.join(out, "variants.csv"), os.path.join(out, "curves.png"))


def _figure(rows, path):
    key = lambda r: (r["bms"], r["mnm"], r["dts"], r["reach"])  # noqa: E731

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    d0 = REFERENCE_DT_SAFETY
    styles = {(0.0, 0.0, d0, 0.0): ("k", "reference"), (1.0, 0.0, d0, 0.0): ("tab:red", "bond mass scaling 1"),
              (0.0, 0.5, d0, 0.0): ("tab:blue", "min node mass 0.5"),
              (0.0, 0.0, 0.9, 0.0): ("tab:green", "dt_safety 0.9"),
              (0.0, 0.0, 0.8, 0.0): ("tab:olive", "dt_safety 0.8"),
              (0.0, 0.0, 0.3, 0.0): ("tab:purple", "dt_safety 0.3"),
              (0.0, 0.0, d0, 0.25): ("tab:orange", "dt_contact_reach 0.25")}
    seen = set()
    for r in rows:
        v = key(r)
        color, label = styles.get(v, ("tab:gray", f"bms {v[0]} mnm {v[1]} dt_safety {v[2]} reach {v[3]}"))
        ls = {3: "-", 4: "--", 5: ":"}.get(r["seed"], "-.")
        lab = label if label not in seen else None
        seen.add(label)
        axes[0].plot(r["t"], r["h_w_t"], color=color, ls=ls, label=lab)
        axes[1].plot(r["t"], r["h_d_t"], color=color, ls=ls)
    for ax, name in zip(axes, ("wear level h_w (µm)", "damage level h_d (µm)")):
        ax.set_xlabel("t (µs)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(title="line style: seed 3 solid, 4 dashed, 5 dotted", fontsize=8, title_fontsize=8)
    fig.suptitle("Wear demo: the model-changing speed-ups against the reference model")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
