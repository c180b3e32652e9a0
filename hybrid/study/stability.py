"""``hybrid study stability``: the explicit step on stiff and extreme cases (issue 13, item 5).

A grid over the contact stiffness k0, Young's modulus E, the sliding velocity v_t, the
normal pressure p_n and the node spacing h (each axis swept with the others at the base
point, plus corners that combine extremes) on the stability cell (cases/stability_cell.toml:
meshfree grains bonded by the fatigue CZM to each other and to an FEM base, rigid debris, a
rigid workpiece), every point with ``dt = "auto"``; then, at three corners, the largest
stable fixed step found by bisection, as a multiple of the code's critical-step estimate.
Writes ``grid.csv``, ``bisection.csv``, ``bisection_runs.csv`` and PNG figures into the
folder; the result files of the points go to ``FOLDER/points`` (reused when complete: give
``--rerun`` after changing the code).  docs/studies/stability.md says what every column
means and why the criteria are what they are.
"""

import math
import os
import sys

__all__ = ["NAME", "HELP", "add_arguments", "main", "run_grid", "run_bisection", "analyse_row", "points_dir",
           "GRID_COLUMNS", "BISECTION_COLUMNS", "RUN_COLUMNS", "BISECTION_DURATION"]

NAME = "stability"
HELP = "stability of the explicit step on stiff and extreme cases (grid over k0, E, v_t, p_n, h; dt bisection)"

#: what a run of the study costs (measured, docs/studies/stability.md)
COST = {"full": "about 11 CPU-minutes for the grid and 3 for the bisection (13.3 measured)",
        "quick": "about 3.3 CPU-minutes for the grid and its bisection (measured)"}

#: µs: the bisection's short runs (the approach, the load ramp and 0.02 µs of sliding)
BISECTION_DURATION = 0.08

#: grid.csv columns
GRID_COLUMNS = ("name", "role", "k0", "E", "v_t", "p_n", "h", "rho_d", "status", "passed", "criterion",
                "finite", "balance_error", "max_penetration_um", "penetration_over_h", "penetration_at_us",
                "penetration_where", "dt_mean_us", "dt_critical_us", "dt_mean_over_critical", "bound",
                "steps", "ejected", "wall_time_s", "cpu_time_s", "error")
#: bisection_runs.csv columns (every run of the bisection)
RUN_COLUMNS = ("corner", "s", "dt_us", "status", "passed", "criterion", "balance_error",
               "penetration_over_h", "dt_critical_us", "steps", "wall_time_s", "cpu_time_s")
#: bisection.csv columns (one row per corner)
BISECTION_COLUMNS = ("corner", "k0", "E", "v_t", "p_n", "h", "rho_d", "dt_critical_us", "bound",
                     "s_stable", "s_unstable", "dt_stable_us", "ratio", "runs", "cpu_time_s", "note")

_VALUES = ("k0", "E", "v_t", "p_n", "h", "rho_d")


def add_arguments(p):
    """The study's options (argparse)."""
    p.add_argument("-o", "--output", default="stability", metavar="FOLDER",
                   help="folder of the tables, figures and point results (default: stability)")
    p.add_argument("--quick", action="store_true",
                   help="a smaller grid (12 points, one bisection corner, about 3.3 CPU-minutes)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes (default: one per core; 0: serially in this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a running dask scheduler (tcp://host:8786) instead of a local cluster")
    p.add_argument("--case", default=None, metavar="CASE.toml",
                   help="base scene (default: cases/stability_cell.toml; it needs the same loads and groups)")
    p.add_argument("--rerun", action="store_true",
                   help="delete the folder's point results first (after a change of the code)")
    p.add_argument("--no-bisection", action="store_true", help="the grid only")
    p.add_argument("--dt-estimate", choices=("bounds", "lanczos"), default=None,
                   help="[run] dt_estimate of every point (default: the base case's); the point "
                        "results go to FOLDER/points-ESTIMATE, the tables to FOLDER/ESTIMATE")


def _cluster(args):
    """(scheduler address or None, cluster or None, workers for run_points)."""
    if args.scheduler or args.workers == 0:
        return args.scheduler, None, args.workers
    from ..sweep.points import local_cluster

    n = args.workers or os.cpu_count() or 1
    cluster = local_cluster(n, 1, dashboard=None)
    return cluster.scheduler_address, cluster, None


def analyse_row(row, role="", values=None):
    """One grid row from a `hybrid.sweep.run_points` row: penetration, finiteness, pass/fail.

    Parameters
    ----------
    row : dict, a row of `run_points` (with `point_summary`'s scalars unless failed)
    role : str, the point's role in the grid
    values : dict, the point's six values

    Returns
    -------
    dict with the keys of `GRID_COLUMNS`.
    """
    from ._stability_metrics import classify

    nan = math.nan
    out = {k: nan for k in GRID_COLUMNS}
    out.update(values or {})
    out.update(name=row["name"], role=role, status=row["status"], error=row.get("error") or "",
               wall_time_s=row.get("wall_time_s", nan), cpu_time_s=row.get("cpu_time_s", nan),
               penetration_where="", bound="")
    for k, key in (("balance_error", "balance_error"), ("dt_mean_us", "dt_mean_us"),
                   ("dt_critical_us", "dt_critical_us"), ("steps", "steps"), ("ejected", "ejected")):
        out[k] = row.get(key, nan)
    path = row.get("result")
    info = {}
    if path and os.path.isfile(path):
        info = _file_figures(path)
        out.update(info)
    if row["status"] == "failed":
        out["completed"] = False
    else:
        out["completed"] = bool(row.get("completed", False))
    if out["dt_mean_us"] == out["dt_mean_us"] and out["dt_critical_us"]:
        out["dt_mean_over_critical"] = out["dt_mean_us"] / out["dt_critical_us"]
    out["passed"], out["criterion"] = classify(out)
    out.pop("completed")
    return out


def _file_figures(path):
    """Penetration, finiteness, step figures and the step's bound read from a result file."""
    from ..io.results import read_summary
    from ._stability_metrics import file_finite, frame_penetration

    out = {}
    try:
        s = read_summary(path)
        st = s["stats"]
        out.update(balance_error=s["balance_error"], steps=int(st.get("steps", 0)),
                   dt_mean_us=float(st.get("dt_mean", math.nan)),
                   dt_critical_us=float(st.get("dt_critical", math.nan)))
        out["bound"] = s["timestep"]["bound"] if s["timestep"] else ""
        pen = frame_penetration(path)
        d = pen["depth"]
        if len(d):
            k = int(max(range(len(d)), key=lambda i: d[i] if d[i] == d[i] else math.inf))
            out.update(max_penetration_um=float(d[k]), penetration_over_h=float(d[k]) / pen["h"],
                       penetration_at_us=float(pen["time"][k]), penetration_where=pen["where"][k])
        out["finite"] = file_finite(path) and all(x == x for x in d)
    except Exception as e:  # noqa: BLE001 - an unreadable file is a failed analysis, named
        out["finite"] = False
        out["penetration_where"] = f"analysis failed: {type(e).__name__}: {e}"
    return out


def points_dir(folder, dt_estimate=None):
    """Where the point results go: ``folder/points``, or ``folder/points-ESTIMATE``."""
    return os.path.join(folder, "points" if dt_estimate is None else f"points-{dt_estimate}")


def run_grid(folder, design="full", *, base=None, workers=None, scheduler=None, progress=True,
             dt_estimate=None):
    """Run the grid's points (``dt = "auto"``) and analyse them.

    Parameters
    ----------
    folder : str, the point results go to ``folder/points``
    design : ``"full"`` or ``"quick"``
    base : dict, optional, tables of the base case (default cases/stability_cell.toml)
    workers, scheduler : as `hybrid.sweep.run_points`
    dt_estimate : str, optional, ``[run] dt_estimate`` of every point

    Returns
    -------
    list of dict, the rows of grid.csv (`GRID_COLUMNS`).
    """
    from ..sweep import run_points
    from ._stability_grid import grid_points, point_case, read_base

    base = read_base() if base is None else base
    pts = grid_points(design)
    jobs = [(p["name"], point_case({k: p[k] for k in _VALUES}, base, dt_estimate=dt_estimate)) for p in pts]
    rows = run_points(jobs, points_dir(folder, dt_estimate), workers=workers, scheduler=scheduler,
                      progress=progress)
    return [analyse_row(r, p["role"], {k: p[k] for k in _VALUES}) for r, p in zip(rows, pts)]


def _next_s(lo, hi, s_min=1 / 64, s_max=64.0):
    """The next factor to try: doubling up from 1 until a run fails, halving down until one
    passes, then the geometric mean of the bracket; None when out of range."""
    if hi is None:
        s = 1.0 if lo is None else 2.0 * lo
        return s if s <= s_max else None
    if lo is None:
        s = 0.5 * hi
        return s if s >= s_min else None
    return math.sqrt(lo * hi)


def run_bisection(folder, corners, grid_rows, *, base=None, rel_tol=0.1, max_runs=10, workers=None,
                  scheduler=None, progress=True, duration=BISECTION_DURATION, dt_estimate=None):
    """Largest stable fixed step ``dt = s * dt_c`` at each corner, by bisection on s.

    ``dt_c`` is the corner's smallest critical-step estimate in its grid run (``dt =
    "auto"``); a run with ``dt = s dt_c`` fixed over ``duration`` µs is stable when it passes
    the grid's criteria (`classify`).  The corners are bisected together, one run each per
    round, until the bracket ``[s_stable, s_unstable]`` is narrower than ``1 + rel_tol``.

    Returns
    -------
    (rows of bisection.csv, rows of bisection_runs.csv)
    """
    from ..sweep import run_points
    from ._stability_grid import point_case, read_base

    base = read_base() if base is None else base
    by_name = {r["name"]: r for r in grid_rows}
    todo, result, runs = {}, {}, []
    for c in corners:
        g = by_name.get(f"corner-{c}")
        if g is None:
            raise ValueError(f"no grid point corner-{c} to bisect")
        dtc = g["dt_critical_us"]
        result[c] = dict({k: g[k] for k in _VALUES}, corner=c, dt_critical_us=dtc, bound=g["bound"],
                         s_stable=math.nan, s_unstable=math.nan, dt_stable_us=math.nan, ratio=math.nan,
                         runs=0, cpu_time_s=0.0, note="")
        if not (dtc > 0 and math.isfinite(dtc)):
            result[c]["note"] = "no critical-step estimate in the grid run"
            continue
        todo[c] = {"lo": None, "hi": None, "dtc": dtc, "values": {k: g[k] for k in _VALUES}}
    while todo:
        batch = []
        for c, b in list(todo.items()):
            s = _next_s(b["lo"], b["hi"])
            done = (b["lo"] is not None and b["hi"] is not None and b["hi"] / b["lo"] <= 1 + rel_tol)
            if s is None or done or result[c]["runs"] >= max_runs:
                if s is None:
                    result[c]["note"] = "bracket left the range 1/64 .. 64"
                elif not done:
                    result[c]["note"] = f"stopped after {max_runs} runs"
                del todo[c]
                continue
            batch.append((c, s))
        if not batch:
            break
        jobs = [(f"bisect-{c}-s{s:.5g}", point_case(todo[c]["values"], base, duration=duration,
                                                     dt=s * todo[c]["dtc"], dt_estimate=dt_estimate))
                for c, s in batch]
        rows = run_points(jobs, points_dir(folder, dt_estimate), workers=workers, scheduler=scheduler,
                          progress=progress)
        for (c, s), r in zip(batch, rows):
            a = analyse_row(r)
            b = todo[c]
            b["lo" if a["passed"] else "hi"] = s
            res = result[c]
            res["runs"] += 1
            res["cpu_time_s"] += a["cpu_time_s"] if a["cpu_time_s"] == a["cpu_time_s"] else 0.0
            runs.append({"corner": c, "s": s, "dt_us": s * b["dtc"], "status": a["status"],
                         "passed": a["passed"], "criterion": a["criterion"], "balance_error": a["balance_error"],
                         "penetration_over_h": a["penetration_over_h"], "dt_critical_us": a["dt_critical_us"],
                         "steps": a["steps"], "wall_time_s": a["wall_time_s"], "cpu_time_s": a["cpu_time_s"]})
            res["s_stable"] = b["lo"] if b["lo"] is not None else math.nan
            res["s_unstable"] = b["hi"] if b["hi"] is not None else math.nan
            res["ratio"] = res["s_stable"]
            res["dt_stable_us"] = res["s_stable"] * b["dtc"]
    return [result[c] for c in corners], runs


def _write_csv(path, rows, columns):
    import csv

    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: _cell(r.get(k, "")) for k in columns})


def _cell(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    return v


def _clear_points(d):
    if not os.path.isdir(d):
        return 0
    n = 0
    for name in os.listdir(d):
        if name.endswith(".h5") or name.endswith(".h5.checkpoint"):
            os.remove(os.path.join(d, name))
            n += 1
    return n


def main(args):
    """Run the study; returns the exit status (1 when a grid point fails)."""
    import time

    from ._stability_grid import BISECTION_CORNERS, grid_points, read_base
    from ._stability_metrics import ENERGY_TOL, PENETRATION_TOL
    from ._stability_plot import plot_all

    design = "quick" if args.quick else "full"
    root = os.path.abspath(args.output)
    est = args.dt_estimate
    folder = root if est is None else os.path.join(root, est)
    os.makedirs(folder, exist_ok=True)
    base = read_base(args.case)
    if args.rerun:
        d = points_dir(root, est)
        print(f"hybrid: removed {_clear_points(d)} point results of {d}", file=sys.stderr)
    n = len(grid_points(design))
    corners = [] if args.no_bisection else BISECTION_CORNERS[design]
    cost = COST[design]
    print(f"hybrid: stability study ({design}): {n} grid points, bisection at {len(corners)} corners; "
          f"{cost} on the 2-core machine of docs/studies/stability.md", file=sys.stderr)
    t0, c0 = time.perf_counter(), time.process_time()
    scheduler, cluster, workers = _cluster(args)
    try:
        grid = run_grid(root, design, base=base, workers=workers, scheduler=scheduler, dt_estimate=est)
        _write_csv(os.path.join(folder, "grid.csv"), grid, GRID_COLUMNS)
        bis, runs = [], []
        if corners:
            bis, runs = run_bisection(root, corners, grid, base=base, workers=workers, scheduler=scheduler,
                                      rel_tol=0.1 if design == "full" else 0.25, dt_estimate=est)
            _write_csv(os.path.join(folder, "bisection.csv"), bis, BISECTION_COLUMNS)
            _write_csv(os.path.join(folder, "bisection_runs.csv"), runs, RUN_COLUMNS)
    finally:
        if cluster is not None:
            cluster.close()
    figs = plot_all(folder, grid, bis, runs, ENERGY_TOL, PENETRATION_TOL)
    failed = [r for r in grid if not r["passed"]]
    cpu = sum(r["cpu_time_s"] for r in grid + runs if r["cpu_time_s"] == r["cpu_time_s"])
    print(f"{len(grid) - len(failed)} of {len(grid)} grid points pass (energy error <= {ENERGY_TOL:g}, "
          f"penetration <= {PENETRATION_TOL:g} h, finite, completed)")
    for r in failed:
        print(f"  FAIL {r['name']}: {r['criterion']}")
    for b in bis:
        print(f"  corner {b['corner']}: largest stable dt = {b['ratio']:.3g} x the estimate "
              f"({b['dt_stable_us']:.3g} us; smallest unstable {b['s_unstable']:.3g} x) {b['note']}")
    print(f"tables and figures in {folder}: grid.csv" + (", bisection.csv, bisection_runs.csv" if bis else "")
          + ", " + ", ".join(os.path.basename(p) for p in figs))
    print(f"runs: {cpu / 60:.1f} CPU-minutes; study wall time {(time.perf_counter() - t0) / 60:.1f} min "
          f"(this process: {(time.process_time() - c0) / 60:.1f} CPU-minutes)")
    return 1 if failed else 0
