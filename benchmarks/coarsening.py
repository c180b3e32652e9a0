"""Cheaper grains: what coarsening the grains' interiors does to the stress under a ploughing
grain, to the damage it leaves, and to the cost of a run.

    python benchmarks/coarsening.py -o DIR [--coarsening 2 4] [--spacing 0.1] [--passes 1]
                                    [--support-nodes 12] [--workers 2]

The scene is the substrate study's plough (cases/plough.toml, docs/studies/substrates.md):
a rigid angular grain slid at 50 m/s under 10 N/m over a layer of 10 bonded Voronoi grains
on an FEM P1 base. Here the layer's grains are at ``--spacing`` (0.1 µm, the paper's node
spacing, by default: a grain of the plough then spans 12 node spacings, about the ratio of
the paper's matrix) and their interiors are coarsened (meshfree option ``coarsening``: the
interior lattice thinned so that its spacing grows with the distance to the contour, up to
``coarsening x spacing``); the contour nodes, hence the bonds and the contacts, are the same
in every run. Coarsened grains need a wider support than the default 8 nodes (at 0.1 µm,
coarsening 2, the plough layer has a node without mass and a singular MLS moment with 8):
the coarsened runs use ``--support-nodes`` (12), and so does a run ``c1-n12`` of the
uncoarsened layer, which separates the support's effect from the coarsening's. One more run, ``c1-s0.5``, is the uncoarsened layer at dt_safety 0.5 instead
of 0.6: a change of nothing physical, whose difference from ``c1`` is the chaotic
dynamics' own scatter, the floor under which a difference says nothing.

Measured against ``c1`` (the uncoarsened layer): the relative L2 error of the two sigma_yy
profiles under the grain (lateral and depth, averaged over the frames of full-speed
sliding: `hybrid.study._substrates_analysis.stress_profiles`), the mean damage of the
bonded nodes and its node-by-node error (the contour nodes matched by reference position),
and the cost: nodes, steps, mean step, CPU time, CPU time per step. Writes DIR/coarsening.csv
and DIR/coarsening.png; result files DIR/NAME.h5 are reused when complete.

With ``--demo`` it also runs the coupled-error study's reference cut of the wear demo (0.9
µs, seed 3, node spacing 0.25 µm, dt_safety 0.5; docs/studies/coupled-error.md) as it is
(``demo-c1``), with the matrix grains at ``--support-nodes`` (``demo-c1-n12``) and coarsened
(``demo-c2-n12``, ...), and measures h_w(t) and h_d(t) of each against ``demo-c1`` as that
study does (RMS over 0.65-0.9 µs over h_m): DIR/coarsening_demo.csv. ``--seed-scatter
FILE`` (a coupled-error study's seed_scatter.csv) prints the sample scatter beside them.
Nothing
here is a test: the CPU times are those of the machine it runs on.
"""

import argparse
import copy
import csv
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

COLUMNS = ["name", "coarsening", "support_nodes", "dt_safety", "status", "layer_nodes", "steps", "dt_mean_us",
           "cpu_time_s", "cpu_ms_per_step", "balance_error", "stress_error", "lateral_error",
           "depth_error", "mean_D", "broken_fraction", "damage_node_error", "ejected", "error"]


def layer_case(coarsening, spacing, passes, dt_safety=None, support_nodes=None):
    """The plough's case tables (FEM P1 base) with its layer at ``spacing``, coarsened."""
    from hybrid.study._substrates_scene import plough_case

    t = copy.deepcopy(plough_case("fem-P1", passes))
    for b in t["bodies"]:
        if b.get("group") == "grains":
            b["node_spacing"] = float(spacing)
            b["options"] = dict(b.get("options", {}), coarsening=float(coarsening))
            if support_nodes is not None:
                b["options"]["support_nodes"] = int(support_nodes)
    if dt_safety is not None:
        t["run"]["dt_safety"] = float(dt_safety)
    return t


def demo_layer_case(coarsening, support_nodes):
    """The coupled-error study's reference cut of the wear demo, its matrix grains coarsened
    (``support_nodes`` None: the default support, and no options table if not coarsened)."""
    from hybrid.study._error_metric import demo_case

    t = demo_case(0.25, 0.5, 0.9, seed=3)
    if coarsening != 1.0 or support_nodes is not None:
        g = next(g for g in t["generators"] if g["kind"] == "voronoi-matrix")
        g["options"] = dict(g.get("options", {}), coarsening=float(coarsening))
        if support_nodes is not None:
            g["options"]["support_nodes"] = int(support_nodes)
    return t


def demo_table(runs, cases, scatter_csv, out):
    """h_w, h_d of the demo cuts against the uncoarsened one (``demo-c1``)."""
    from hybrid.study._error_metric import level_error, levels, matrix_thickness

    ref = next((r for r in runs if r["name"] == "demo-c1" and r["status"] != "failed"), None)
    if ref is None:
        print("demo-c1 failed: no comparison")
    tr, hwr, hdr = levels(ref["result"]) if ref is not None else (None, None, None)
    band = {}
    if scatter_csv:
        with open(scatter_csv, encoding="utf-8") as f:
            for row in csv.DictReader(f):
                band[row["level"]] = (float(row["rms_min"]), float(row["rms_max"]))
    cols = ["name", "coarsening", "support_nodes", "status", "meshfree_nodes", "steps", "cpu_time_s",
            "cpu_ms_per_step", "rms_h_w", "rms_h_d", "final_h_w", "final_h_d", "ejected", "balance_error"]
    rows = []
    for r in runs:
        n = r["name"]
        g = next(g for g in cases[n]["generators"] if g["kind"] == "voronoi-matrix")
        opts = g.get("options", {})
        row = {k: float("nan") for k in cols}
        row.update(name=n, coarsening=float(opts.get("coarsening", 1.0)), support_nodes=int(opts.get("support_nodes", 8)),
                   status=r["status"], steps=r.get("steps", float("nan")), cpu_time_s=r.get("cpu_time_s", float("nan")),
                   ejected=r.get("ejected", float("nan")), balance_error=r.get("balance_error", float("nan")))
        if r["status"] != "failed":
            import h5py

            with h5py.File(r["result"], "r") as f:
                row["meshfree_nodes"] = sum(len(f[f"nodes/{k}/reference_position"]) for k in f["nodes"]
                                            if k in ("grains", "matrix"))
            t, hw, hd = levels(r["result"])
            hm = matrix_thickness(cases[n])
            if ref is not None:
                row["rms_h_w"] = level_error(t, hw, tr, hwr, (0.65, 0.9), hm)[0]
                row["rms_h_d"] = level_error(t, hd, tr, hdr, (0.65, 0.9), hm)[0]
            row.update(final_h_w=float(hw[-1]), final_h_d=float(hd[-1]))
            if row["steps"] > 0:
                row["cpu_ms_per_step"] = 1e3 * row["cpu_time_s"] / row["steps"]
        rows.append(row)
    with open(os.path.join(out, "coarsening_demo.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    print("wear demo cut against demo-c1 (rms over 0.65-0.9 us / h_m)"
          + (f"; seed scatter of {scatter_csv}: h_w {band['h_w'][0]:.3g}-{band['h_w'][1]:.3g}, "
             f"h_d {band['h_d'][0]:.3g}-{band['h_d'][1]:.3g}" if "h_w" in band and "h_d" in band else ""))
    for row in rows:
        print(f"  {row['name']:<14} nodes {row['meshfree_nodes']:>6.0f} steps {row['steps']:>8.0f} cpu {row['cpu_time_s']:>7.1f} s "
              f"({row['cpu_ms_per_step']:.3f} ms/step)  rms h_w {row['rms_h_w']:.3g}  rms h_d {row['rms_h_d']:.3g}  "
              f"ledger {row['balance_error']:.2g}")


def _matched_damage_error(d, ref, pos, ref_pos):
    """Mean |D - D_ref| over the bonded contour nodes of both runs, matched by body and
    reference position (``pos``: x, y and the body's index times 1e3 µm, so that the two
    grains' nodes on a shared edge, at the same position, are not matched to each other)."""
    from scipy.spatial import cKDTree

    a = np.isfinite(d["D_nodes"])
    b = np.isfinite(ref["D_nodes"])
    if not a.any() or not b.any():
        return float("nan")
    tree = cKDTree(ref_pos[b])
    dist, k = tree.query(pos[a])
    ok = dist < 1e-6
    return float(np.mean(np.abs(d["D_nodes"][a][ok] - ref["D_nodes"][b][k[ok]]))) if ok.any() else float("nan")


def _reference_positions(path, group="grains"):
    """(N, 3): the nodes' reference x, y and their body's index x 1e3 µm."""
    import h5py

    with h5py.File(path, "r") as f:
        g = f[f"nodes/{group}"]
        return np.column_stack([g["reference_position"][:], 1e3 * g["body"][:].astype(float)])


def plot(rows, profiles, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.6), gridspec_kw={"width_ratios": [1.5, 1, 1]})
    cmap = plt.get_cmap("viridis")
    names = [r["name"] for r in rows if r["name"] in profiles]
    for i, name in enumerate(names):
        p = profiles[name]
        style = dict(color="k", lw=2.2, zorder=5) if name == "c1" else \
            dict(color="0.5", lw=1.0, ls="--") if name.endswith("-s0.5") else \
            dict(color=cmap(i / max(len(names) - 1, 1)), lw=1.3)
        a.plot(p["x"], p["lateral"], label=name, **style)
        b.plot(p["depth"], p["y"], label=name, **style)
    a.set_xlabel("x - x_grain (µm), minimum image")
    a.set_ylabel("mean sigma_yy (MPa)")
    a.set_title("layer nodes 0.1-0.5 µm above the ploughed face", fontsize=9)
    b.set_xlabel("mean sigma_yy (MPa)")
    b.set_ylabel("reference y (µm): 0 ploughed face, 2 the base")
    b.set_title("nodes within 0.5 µm of the grain in x", fontsize=9)
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.axvline(0.0, color="0.6", lw=0.6)
    a.legend(fontsize=8)
    floor = next((r for r in rows if r["name"].endswith("-s0.5")), None)
    for r in rows:
        if r["name"] == "c1" or not np.isfinite(r["stress_error"]):
            continue
        mk = "s" if r["name"].endswith("-s0.5") else "o"
        c.semilogy(r["cpu_time_s"], r["stress_error"], mk, color="C0")
        c.semilogy(r["cpu_time_s"], max(r["damage_node_error"], 1e-6), mk, color="C3")
        c.annotate(r["name"], (r["cpu_time_s"], r["stress_error"]), fontsize=8, xytext=(4, 3),
                   textcoords="offset points")
    ref = next((r for r in rows if r["name"] == "c1"), None)
    if ref is not None:
        c.axvline(ref["cpu_time_s"], color="k", lw=0.8, ls=":")
    if floor is not None and np.isfinite(floor["stress_error"]):
        c.axhline(floor["stress_error"], color="C0", lw=0.8, ls="--")
        c.axhline(max(floor["damage_node_error"], 1e-6), color="C3", lw=0.8, ls="--")
    c.plot([], [], "o", color="C0", label="stress profiles, rel. L2")
    c.plot([], [], "o", color="C3", label="node damage, mean |D - D_c1|")
    c.plot([], [], "--", color="0.4", label="noise floor (c1 at dt_safety 0.5)")
    c.set_xlabel("CPU time of the run (s); dotted: c1")
    c.set_ylabel("difference from the uncoarsened layer")
    c.grid(True, which="both", alpha=0.3)
    c.legend(fontsize=7)
    fig.suptitle("Interior coarsening of the grains under a ploughing grain (plough, FEM P1 base)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", default="coarsening")
    ap.add_argument("--coarsening", type=float, nargs="+", default=[2.0, 4.0])
    ap.add_argument("--spacing", type=float, default=0.1, help="node spacing of the layer's grains (µm)")
    ap.add_argument("--passes", type=int, default=1)
    ap.add_argument("--support-nodes", type=int, default=12,
                    help="support_nodes of the coarsened layers (and of a c1 run beside them, to separate "
                         "the support's effect); the default 8 leaves a node without mass or a singular MLS "
                         "moment in the coarsened plough layer at 0.1 µm")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--demo", action="store_true",
                    help="also run the coupled-error study's reference cut of the wear demo with coarsened "
                         "grains and compare h_w(t), h_d(t) with the uncoarsened one")
    ap.add_argument("--seed-scatter", default=None, metavar="FILE",
                    help="seed_scatter.csv of a coupled-error study, printed beside the demo's differences")
    args = ap.parse_args(argv)
    from hybrid.study._substrates_analysis import bonded_nodes, damage_summary, profile_error, stress_profiles
    from hybrid.sweep import run_points

    cs = sorted(set(args.coarsening) - {1.0})
    ns = args.support_nodes
    points = [("c1", layer_case(1.0, args.spacing, args.passes))]
    if ns is not None:
        points.append((f"c1-n{ns}", layer_case(1.0, args.spacing, args.passes, support_nodes=ns)))
    points += [(f"c{c:g}" + (f"-n{ns}" if ns is not None else ""),
                layer_case(c, args.spacing, args.passes, support_nodes=ns)) for c in cs]
    points.append(("c1-s0.5", layer_case(1.0, args.spacing, args.passes, dt_safety=0.5)))
    demo = []
    if args.demo:
        demo = [("demo-c1", demo_layer_case(1.0, None))]
        demo += [(f"demo-c{c:g}-n{ns}", demo_layer_case(c, ns)) for c in [1.0] + cs]
    runs = run_points(demo + points, args.out, workers=args.workers)  # the longest first
    if demo:
        demo_table(runs[:len(demo)], dict(demo), args.seed_scatter, args.out)
        runs = runs[len(demo):]
    cases = dict(points)
    prof, dmg, pos = {}, {}, {}
    for r in runs:
        if r["status"] != "failed":
            prof[r["name"]] = stress_profiles(r["result"])
            dmg[r["name"]] = damage_summary(r["result"], bonded_nodes(cases[r["name"]]), h=args.spacing)
            pos[r["name"]] = _reference_positions(r["result"])
    rows = []
    for r in runs:
        n = r["name"]
        row = {k: float("nan") for k in COLUMNS}
        row.update(name=n, coarsening=float(cases[n]["bodies"][-1]["options"]["coarsening"]),
                   support_nodes=int(cases[n]["bodies"][-1]["options"].get("support_nodes", 8)),
                   dt_safety=float(cases[n]["run"].get("dt_safety", 0.5)), status=r["status"],
                   error=r.get("error") or "", steps=r.get("steps", float("nan")),
                   dt_mean_us=r.get("dt_mean_us", float("nan")), cpu_time_s=r.get("cpu_time_s", float("nan")),
                   balance_error=r.get("balance_error", float("nan")))
        if np.isfinite(row["steps"]) and row["steps"] > 0:
            row["cpu_ms_per_step"] = 1e3 * row["cpu_time_s"] / row["steps"]
        if n in prof:
            row.update(layer_nodes=len(pos[n]), mean_D=dmg[n]["mean_D"], broken_fraction=dmg[n]["broken_fraction"],
                       ejected=dmg[n]["ejected"])
            if "c1" in prof:
                row.update(profile_error(prof[n], prof["c1"]))
                row["damage_node_error"] = _matched_damage_error(dmg[n], dmg["c1"], pos[n], pos["c1"])
        rows.append(row)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "coarsening.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    plot(rows, prof, os.path.join(args.out, "coarsening.png"))
    print(f"{'run':<9} {'nodes':>6} {'steps':>7} {'dt (us)':>9} {'cpu s':>7} {'ms/step':>8} {'stress err':>10} "
          f"{'mean D':>7} {'D err':>7} {'ledger':>8}")
    for r in rows:
        print(f"{r['name']:<9} {r['layer_nodes']:>6.0f} {r['steps']:>7.0f} {r['dt_mean_us']:>9.3g} "
              f"{r['cpu_time_s']:>7.1f} {r['cpu_ms_per_step']:>8.3f} {r['stress_error']:>10.4g} "
              f"{r['mean_D']:>7.4f} {r['damage_node_error']:>7.3g} {r['balance_error']:>8.2g}"
              + (f"  FAILED: {r['error']}" if r["status"] == "failed" else ""))
    print(f"wrote {os.path.join(args.out, 'coarsening.csv')} and coarsening.png")
    return 1 if any(r["status"] == "failed" for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
