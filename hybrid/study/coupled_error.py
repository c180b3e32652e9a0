"""``hybrid study coupled-error``: error of the wear levels against run time, wear demo.

A cut of the wear demo (``cases/wear_demo.toml``: compaction, load ramp, sliding, the
damage front crossing the matrix and the first ejections) at several node spacings of the
matrix grains and the base and several ``dt_safety`` values, plus the demo's spacing at
other seeds.  The error of h_w(t) and h_d(t) of each point against the finest (smallest
spacing, smallest dt_safety) is measured on common times (:mod:`hybrid.study._error_metric`)
and set against its wall and CPU time; the seeds' pairwise differences give the sample
scatter, drawn as a band.  Writes ``FOLDER/coupled_error.csv``, ``seed_scatter.csv``,
``error_vs_time.png`` and ``levels.png``.  docs/studies/coupled-error.md explains the choices.
"""

import os

__all__ = ["NAME", "HELP", "add_arguments", "main", "plan", "run_study", "analyse", "COLUMNS",
           "FULL", "QUICK", "with_dt_safety"]

NAME = "coupled-error"
HELP = "error of h_w(t), h_d(t) of the wear demo against run time (node spacing, dt_safety)"

#: the full study: the cut (µs), the window of the error (µs), the discretisation points
#: (node spacing µm, dt_safety), the reference among them (the finest), the seeds of the
#: sample scatter (the demo's first) and the point they are run at (the coarsest: the
#: budget, docs/studies/coupled-error.md)
FULL = {"duration": 0.9, "window": (0.65, 0.9),
        "grid": ((0.5, 0.6), (0.35, 0.6), (0.25, 0.6), (0.25, 0.5)), "reference": (0.25, 0.5),
        "seeds": (3, 4, 5), "seed_point": (0.5, 0.6)}
#: --quick: the compaction only (a check of the pipeline, not of the physics: the levels
#: stay near 0 before sliding), at coarse spacings
QUICK = {"duration": 0.3, "window": (0.0, 0.3),
         "grid": ((0.5, 0.6), (0.45, 0.6), (0.4, 0.6), (0.4, 0.4)), "reference": (0.4, 0.4),
         "seeds": (3, 4, 5), "seed_point": (0.5, 0.6)}

#: the columns of coupled_error.csv
COLUMNS = ("name", "kind", "node_spacing", "dt_safety", "seed", "status", "rms_h_w", "max_h_w",
           "rms_h_d", "max_h_d", "final_h_w", "final_h_d", "ejected", "wall_time_s",
           "cpu_time_s", "steps", "dt_mean", "balance_error", "error")


def add_arguments(parser):
    """The study's options (argparse)."""
    parser.add_argument("-o", "--out", default="coupled_error", metavar="FOLDER",
                        help="folder of the result files, the CSVs and the figures "
                             "(default: ./coupled_error)")
    parser.add_argument("--quick", action="store_true",
                        help=f"the first {QUICK['duration']} µs (the compaction: a check of "
                             f"the pipeline) at spacings of {QUICK['grid'][-1][0]} µm and "
                             f"above (a few minutes)")
    parser.add_argument("--dt-safety", type=_dt_safety, nargs="+", default=(), metavar="S",
                        help="more dt_safety values, run at the reference's node spacing "
                             "beside the grid (0.8 0.9: how large a step the levels allow)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="dask workers (default: one per core; 0: serial, in this process)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the points on an existing dask scheduler (tcp://host:port)")


def _dt_safety(text):
    """argparse type of ``--dt-safety``: a number in (0, 1], refused with a usage message."""
    import argparse

    try:
        s = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0.0 < s <= 1.0:
        raise argparse.ArgumentTypeError(f"{s:g}: dt_safety must be in (0, 1]")
    return s


def main(args):
    """Run the study from parsed arguments; returns the exit status (1 if a point failed)."""
    cfg = with_dt_safety(QUICK if args.quick else FULL, args.dt_safety)
    rows, scatter = run_study(args.out, cfg, workers=args.workers, scheduler=args.scheduler)
    _print_table(rows, scatter)
    print(f"wrote coupled_error.csv, seed_scatter.csv, error_vs_time.png, levels.png in {args.out}")
    return 1 if any(r["status"] == "failed" for r in rows) else 0


def with_dt_safety(cfg, values):
    """``cfg`` with points at more ``dt_safety`` values added to its grid, at the node spacing
    of its reference (the reference itself is kept, so the stored points keep their errors).

    Raises ValueError for a value outside (0, 1]: the case format's range of ``dt_safety``.
    """
    h = cfg["reference"][0]
    grid = list(cfg["grid"])
    for s in values:
        s = float(s)
        if not 0.0 < s <= 1.0:
            raise ValueError(f"--dt-safety {s:g}: dt_safety must be in (0, 1]")
        if (h, s) not in grid:
            grid.append((h, s))
    return dict(cfg, grid=tuple(grid))


def _name(h, s, seed=None):
    return f"h{h:g}_s{s:g}" + (f"_seed{seed}" if seed is not None else "")


def plan(cfg):
    """The points of a configuration: list of ``(name, kind, spacing, dt_safety, seed)``.

    ``kind`` is ``"discretisation"`` for the points of ``cfg["grid"]`` (at the demo's seed,
    the first of ``cfg["seeds"]``) and ``"seed"`` for ``cfg["seed_point"]`` at the other
    seeds.  The reference (``cfg["reference"]``, a grid point) comes first: it is the
    longest run, so a pool of workers starts it first.
    """
    seed0 = cfg["seeds"][0]
    grid = sorted(cfg["grid"], key=lambda p: p != tuple(cfg["reference"]))
    out = [(_name(h, s), "discretisation", h, s, seed0) for h, s in grid]
    h, s = cfg["seed_point"]
    out += [(_name(h, s, seed), "seed", h, s, seed) for seed in cfg["seeds"][1:]]
    return out


def reference_name(cfg):
    """Name of the reference point (the finest spacing and dt_safety of the grid)."""
    return _name(*cfg["reference"])


def run_study(folder, cfg=FULL, workers=None, scheduler=None, progress=True):
    """Run every point through :func:`hybrid.sweep.run_points`, then analyse them.

    Parameters
    ----------
    folder : str
    cfg : dict
        :data:`FULL`, :data:`QUICK` or the same keys.
    workers, scheduler, progress
        As for :func:`hybrid.sweep.run_points`.

    Returns
    -------
    (rows, scatter) : the CSV's rows (:data:`COLUMNS`) and the seed scatter (dict)
    """
    from hybrid.sweep import run_points

    from ._error_metric import demo_case

    pts = plan(cfg)
    cases = {n: demo_case(h, s, cfg["duration"], seed=seed) for n, _, h, s, seed in pts}
    runs = run_points([(n, cases[n]) for n, *_ in pts], folder, workers=workers,
                      scheduler=scheduler, progress=progress)
    return analyse(runs, pts, cfg, folder, cases[pts[0][0]])


def analyse(runs, pts, cfg, folder, tables):
    """Errors of every finished point against the reference; the CSVs and figures.

    Parameters
    ----------
    runs : list of dict
        Rows of :func:`hybrid.sweep.run_points`, in the order of ``pts``.
    pts : list
        :func:`plan` of ``cfg``.
    cfg : dict
    folder : str
    tables : dict
        One point's case tables (for the matrix thickness h_m).

    Returns
    -------
    (rows, scatter)
    """
    import csv

    import numpy as np

    from ._error_metric import level_error, levels, matrix_thickness, pairwise_scatter

    hm = matrix_thickness(tables)
    win = tuple(cfg["window"])
    ref = reference_name(cfg)
    lv = {r["name"]: levels(r["result"]) for r in runs if r["status"] != "failed"}
    rows = []
    for r, (n, kind, h, s, seed) in zip(runs, pts):
        row = {k: float("nan") for k in COLUMNS}
        row.update(name=n, kind=kind, node_spacing=h, dt_safety=s, seed=seed, status=r["status"],
                   error=r.get("error") or "", wall_time_s=r.get("wall_time_s", float("nan")),
                   cpu_time_s=r.get("cpu_time_s", float("nan")), steps=r.get("steps", float("nan")),
                   dt_mean=r.get("dt_mean_us", float("nan")),
                   balance_error=r.get("balance_error", float("nan")),
                   ejected=r.get("ejected", float("nan")))
        if n in lv:
            t, hw, hd = lv[n]
            row.update(final_h_w=float(hw[-1]), final_h_d=float(hd[-1]))
            if ref in lv:
                tr, hwr, hdr = lv[ref]
                row["rms_h_w"], row["max_h_w"] = level_error(t, hw, tr, hwr, win, hm)
                row["rms_h_d"], row["max_h_d"] = level_error(t, hd, tr, hdr, win, hm)
        rows.append(row)
    seeds = [n for n, kind, h, s, seed in pts if (h, s) == tuple(cfg["seed_point"])]
    scatter = {"points": [n for n in seeds if n in lv]}
    for j, key in ((1, "h_w"), (2, "h_d")):
        e = pairwise_scatter([(lv[n][0], lv[n][j]) for n in scatter["points"]], win, hm)
        scatter[key] = e
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "coupled_error.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for row in rows:
            w.writerow({k: f"{v:.6g}" if isinstance(v, float) else v for k, v in row.items()})
    with open(os.path.join(folder, "seed_scatter.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["level", "points", "pairs", "rms_min", "rms_mean", "rms_max"])
        for key in ("h_w", "h_d"):
            e = scatter[key]
            stats = [f"{np.min(e):.6g}", f"{np.mean(e):.6g}", f"{np.max(e):.6g}"] if len(e) else ["nan"] * 3
            w.writerow([key, " ".join(scatter["points"]), len(e), *stats])
    from ._error_plots import plot_error, plot_levels

    plot_error(rows, scatter, ref, cfg, os.path.join(folder, "error_vs_time.png"))
    plot_levels(lv, rows, ref, cfg, os.path.join(folder, "levels.png"))
    return rows, scatter


def _print_table(rows, scatter):
    import numpy as np

    print(f"{'point':<22} {'rms h_w':>8} {'rms h_d':>8} {'wall s':>8} {'cpu s':>8}")
    for r in rows:
        print(f"{r['name']:<22} {r['rms_h_w']:>8.3g} {r['rms_h_d']:>8.3g} {r['wall_time_s']:>8.1f} "
              f"{r['cpu_time_s']:>8.1f}" + (f"  FAILED: {r['error']}" if r["status"] == "failed" else ""))
    for key in ("h_w", "h_d"):
        e = scatter[key]
        if len(e):
            print(f"seed scatter of {key} (rms, {len(e)} pairs): {np.min(e):.3g} .. {np.max(e):.3g}")
