"""``hybrid study substrates``: the base models compared under a ploughing grain.

One scene (``cases/plough.toml``: a rigid angular grain pressed into a layer of bonded
meshfree Voronoi grains and slid over it for several passes, periodic in x) with its base
modelled as rigid, FEM P1, P2, Q1, a meshfree continuum, or no base but a thicker
degradable matrix (:mod:`hybrid.study._substrates_scene`), plus the reference, FEM P2 at
half the spacing.  Each model is compared with the reference on the stress under the grain
and the damage after the passes (:mod:`hybrid.study._substrates_analysis`), against its
wall and CPU time: ``FOLDER/substrates.csv``, ``checks.csv`` (the reference's
discretisation error and the noise floor of the chaotic dynamics), ``work_precision.png``,
``stress_profiles.png``, ``damage.png``.  docs/studies/substrates.md explains the choices.
"""

import os

__all__ = ["NAME", "HELP", "add_arguments", "main", "run_study", "analyse", "COLUMNS", "CHECK_COLUMNS"]

NAME = "substrates"
HELP = "compare base models (rigid, FEM P1/P2/Q1, meshfree, thick matrix) under a ploughing grain"

#: models --quick leaves out: P2 at h/4 takes a quarter of the others' step (4x their cost)
QUICK_SKIPS = ("fem-P2-h4",)

#: the columns of substrates.csv
COLUMNS = ("model", "label", "status", "stress_error", "lateral_error", "depth_error",
           "mean_D", "mean_D_base", "broken_fraction", "damage_error", "damage_node_error",
           "ejected", "wall_time_s", "cpu_time_s", "steps", "dt_mean", "balance_error", "frames", "error")
#: the columns of checks.csv: a check run against the run it is compared with
CHECK_COLUMNS = ("check", "against", "what", "stress_error", "damage_node_error", "damage_error")


def add_arguments(parser):
    """The study's options (argparse)."""
    parser.add_argument("-o", "--out", default="substrates", metavar="FOLDER",
                        help="folder of the result files, substrates.csv and the figures "
                             "(default: ./substrates)")
    parser.add_argument("--passes", type=int, default=3, metavar="N",
                        help="passes of the grain over the period (default 3)")
    parser.add_argument("--quick", action="store_true",
                        help="one pass, without the P2 h/4 check (about 2 minutes on 2 free "
                             "cores); --passes is ignored")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="dask workers (default: one per core; 0: serial, in this process)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the points on an existing dask scheduler (tcp://host:port)")


def main(args):
    """Run the study from parsed arguments; returns the exit status (1 if a point failed)."""
    import sys

    from ._substrates_scene import MODELS

    passes = 1 if args.quick else args.passes
    if passes < 1:
        print(f"hybrid: study substrates: --passes = {passes}: must be >= 1", file=sys.stderr)
        return 2
    models = [m for m in MODELS if m not in QUICK_SKIPS] if args.quick else None
    rows = run_study(args.out, passes=passes, workers=args.workers, scheduler=args.scheduler,
                     models=models)
    _print_table(rows)
    print(f"wrote {os.path.join(args.out, 'substrates.csv')} and the figures "
          f"work_precision.png, stress_profiles.png, damage.png in {args.out}")
    return 1 if any(r["status"] == "failed" for r in rows) else 0


def run_study(folder, passes=3, workers=None, scheduler=None, progress=True, models=None):
    """Run every base model through :func:`hybrid.sweep.run_points`, then analyse them.

    Parameters
    ----------
    folder : str
        Result files ``MODEL.h5``, the CSV and the figures go here.
    passes : int
        Passes of the indenter.
    workers, scheduler, progress
        As for :func:`hybrid.sweep.run_points`.
    models : sequence of str, optional
        A subset of :data:`hybrid.study._substrates_scene.MODELS` (default all); the
        reference is always run.

    Returns
    -------
    list of dict, the CSV's rows (:data:`COLUMNS`), one per model
    """
    from hybrid.sweep import run_points

    from ._substrates_scene import MODELS, REFERENCE, plough_case

    chosen = [m for m in MODELS if models is None or m in models or m == REFERENCE]
    points = [(m, plough_case(m, passes)) for m in chosen]
    runs = run_points(points, folder, workers=workers, scheduler=scheduler, progress=progress)
    return analyse(runs, dict(points), folder)


def analyse(runs, cases, folder):
    """Measure every finished run against the reference; write the CSV and the figures.

    Parameters
    ----------
    runs : list of dict
        Rows of :func:`hybrid.sweep.run_points` (``name`` a model).
    cases : dict
        ``{model: case tables}`` of those runs.
    folder : str

    Returns
    -------
    list of dict, the CSV's rows
    """
    import csv

    from ._substrates_analysis import bonded_nodes, damage_summary, profile_error, stress_profiles
    from ._substrates_scene import CHECKS, MODEL_LABELS, REFERENCE

    prof, dmg = {}, {}
    for r in runs:
        if r["status"] != "failed":
            prof[r["name"]] = stress_profiles(r["result"])
            dmg[r["name"]] = damage_summary(r["result"], bonded_nodes(cases[r["name"]]))
    ref_ok = REFERENCE in prof
    rows = []
    for r in runs:
        m = r["name"]
        row = {k: float("nan") for k in COLUMNS}
        row.update(model=m, label=MODEL_LABELS[m], status=r["status"], error=r.get("error") or "",
                   wall_time_s=r.get("wall_time_s", float("nan")),
                   cpu_time_s=r.get("cpu_time_s", float("nan")),
                   steps=r.get("steps", float("nan")), dt_mean=r.get("dt_mean_us", float("nan")),
                   balance_error=r.get("balance_error", float("nan")))
        if m in prof:
            d = dmg[m]
            row.update(mean_D=d["mean_D"], mean_D_base=d["mean_D_base"],
                       broken_fraction=d["broken_fraction"], ejected=d["ejected"],
                       frames=prof[m]["frames"])
            if ref_ok:
                row.update(profile_error(prof[m], prof[REFERENCE]))
                row["damage_error"] = abs(d["mean_D"] - dmg[REFERENCE]["mean_D"])
                row["damage_node_error"] = _node_damage_error(d, dmg[REFERENCE])
        rows.append(row)
    checks = []
    for m, against, what in CHECKS:
        if m in prof and against in prof:
            e = profile_error(prof[m], prof[against])
            checks.append({"check": m, "against": against, "what": what,
                           "stress_error": e["stress_error"],
                           "damage_node_error": _node_damage_error(dmg[m], dmg[against]),
                           "damage_error": abs(dmg[m]["mean_D"] - dmg[against]["mean_D"])})
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "substrates.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for row in rows:
            w.writerow({k: _fmt(row[k]) for k in COLUMNS})
    with open(os.path.join(folder, "checks.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=CHECK_COLUMNS)
        w.writeheader()
        for c in checks:
            w.writerow({k: _fmt(c[k]) for k in CHECK_COLUMNS})
    from ._substrates_plots import plot_damage, plot_profiles, plot_work_precision

    plot_work_precision(rows, os.path.join(folder, "work_precision.png"), checks)
    plot_profiles(prof, os.path.join(folder, "stress_profiles.png"))
    plot_damage(dmg, os.path.join(folder, "damage.png"))
    return rows


def _node_damage_error(d, ref):
    """Mean |D - D_ref| over the layer's nodes bonded in both runs (NaN if none)."""
    import numpy as np

    a, b = d["D_nodes"], ref["D_nodes"]
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.mean(np.abs(a[ok] - b[ok]))) if ok.any() else float("nan")


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    return v


def _print_table(rows):
    print(f"{'model':<14} {'stress err':>10} {'mean D':>8} {'D err':>8} {'wall s':>8} {'cpu s':>8}")
    for r in rows:
        print(f"{r['model']:<14} {r['stress_error']:>10.4g} {r['mean_D']:>8.4g} "
              f"{r['damage_error']:>8.3g} {r['wall_time_s']:>8.1f} {r['cpu_time_s']:>8.1f}"
              + (f"  FAILED: {r['error']}" if r["status"] == "failed" else ""))
