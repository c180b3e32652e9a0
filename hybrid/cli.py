"""Command line: ``hybrid run | info | plot | export | report | sweep | fit | study``.

Errors of the user's input are printed as one line (file, table, key, value, message) with
exit status 2; nothing is written when a case is refused.
"""

import argparse
import os
import sys

__all__ = ["main"]


def _cmd_run(args):
    import warnings

    from .guard import StabilityWarning
    from .runner import run
    from .scaling import ScalingWarning

    shown = warnings.showwarning
    ours = (ScalingWarning, StabilityWarning)

    def show(message, category, *rest, **kw):  # our warnings: one line on stderr
        if issubclass(category, ours):
            print(f"hybrid: warning: {message}", file=sys.stderr)
        else:
            shown(message, category, *rest, **kw)

    with warnings.catch_warnings():
        for cat in ours:
            warnings.simplefilter("always", cat)
        warnings.showwarning = show
        res = run(args.case, out=args.output, overwrite=args.overwrite, resume=args.resume,
                  progress=False if args.quiet else None, profile=args.profile)
    s = res.stats
    if res.profile:
        print(f"{'phase':<32}{'total (s)':>10}{'share':>8}{'per step (us)':>15}")
        for key, tot, share, per in res.profile:
            print(f"{key:<32}{tot:>10.3f}{100 * share:>7.1f}%{1e6 * per:>15.2f}")
    if not args.quiet:
        print(f"{args.output}: {s['steps']} steps, dt {s['dt']:.4g} us (critical {s['dt_critical']:.4g} us), "
              f"{s['wall_time_s']:.2f} s wall")
    return 0


def _cmd_info(args):
    from .io.results import read_summary

    s = read_summary(args.result)
    st = s["stats"]
    print(f"file            {args.result}")
    print(f"schema          v{s['schema_version']} (hybrid {s['hybrid_version']})")
    print(f"frames          {s['frames']} (t_end = {s['t_end']:.6g} us)")
    if st:
        print(f"completed       {bool(st.get('completed', False))}")
        print(f"steps           {int(st.get('steps', 0))}")
        print(f"dt              {st.get('dt', float('nan')):.6g} us (mean {st.get('dt_mean', float('nan')):.6g}, "
              f"smallest critical {st.get('dt_critical', float('nan')):.6g} us)")
        print(f"wall time       {st.get('wall_time_s', float('nan')):.3f} s")
    else:
        print("completed       no /stats: the run did not finish (or is still running)")
    pk = s.get("prepack")
    if pk is not None:
        print(f"prepack         {int(pk['debris'])} debris jammed after {int(pk['steps'])} solver steps, the pusher "
              f"rose {float(pk['rise']):.4g} um ({float(pk['seconds']):.2f} s at set-up)")
    e = s["energy_last"]
    if e:
        print("energy (uJ/m)   " + ", ".join(f"{k} {v:.6g}" for k, v in e.items()))
    print(f"energy balance  max |change| / max energy = {s['balance_error']:.3e}")
    ts = s.get("timestep")
    if ts is not None:
        n = int(sum(ts["estimates"]))
        share = ", ".join(f"{name} {100 * c / n:.0f} %" for name, c in zip(ts["terms"], ts["estimates"]) if c)
        print(f"step bound      {n} estimates: {share}")
        print(f"                smallest critical {ts['smallest']:.4g} us (in the frame interval ending at t = {ts['at']:.4g} us): "
              f"{ts['bound']}")
    from .io.checkpoint import checkpoint_path, read_position

    ck = read_position(checkpoint_path(args.result))
    if ck is not None:
        print(f"checkpoint      {checkpoint_path(args.result)} at t = {ck['t']:.6g} us, step {ck['step']} "
              f"(hybrid run CASE -o {args.result} --resume goes on from it)")
    from .scaling import summary_lines

    for line in summary_lines(args.result):
        print(line)
    return 0


def _cmd_plot(args):
    from .plot import plot_case

    plot_case(args.case, args.output)
    print(args.output)
    return 0


def _cmd_export(args):
    from .io.xdmf import export_xdmf

    export_xdmf(args.result, args.output, every=args.every)
    return 0


def _times(text):
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected times in us separated by commas, got {text!r}") from None


def _positive(text):
    try:
        k = int(text)
    except ValueError:
        k = 0
    if k < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return k


def _count(text):
    try:
        k = int(text)
    except ValueError:
        k = -1
    if k < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return k


def _cmd_report(args):
    from .report import make_report

    make_report(args.result, args.output, times=args.times, movie=args.movie, every=args.every)
    return 0


def _cmd_sweep(args):
    from .sweep.spec import load_sweep, run_sweep

    sweep = load_sweep(args.sweep, base=args.base)  # every point validated before any run
    folder = args.output or os.path.splitext(os.path.basename(args.sweep))[0]
    if args.dry_run:
        print(f"{args.sweep}: {len(sweep.points)} points, base {sweep.base}, into {folder}/")
        for name, p in zip(sweep.names, sweep.params):
            where = os.path.join(folder, f"{name}.h5")
            from .sweep.points import result_state

            print(f"  {name:<40} {', '.join(f'{k} = {v!r}' for k, v in p.items())}  [{result_state(where)}]")
        return 0
    if args.summarize:
        from .sweep.spec import summarize_sweep

        rows, csv_path = summarize_sweep(sweep, folder)
        counts = {s: sum(r["status"] == s for r in rows) for s in ("skipped", "incomplete", "missing")}
        print(f"{csv_path}: {counts['skipped']} complete, {counts['incomplete']} incomplete, "
              f"{counts['missing']} missing (nothing run)")
        return 0
    rows, csv_path = run_sweep(sweep, folder, workers=args.workers, scheduler=args.scheduler,
                               progress=not args.quiet, threads_per_worker=args.threads)
    counts = {s: sum(r["status"] == s for r in rows) for s in ("done", "skipped", "failed")}
    for r in rows:
        if r["status"] == "failed":
            print(f"hybrid: point {r['name']} failed: {r['error']}", file=sys.stderr)
        elif r.get("wear_status") not in (None, "steady") and not args.quiet:
            print(f"note: point {r['name']}: {r['wear_status']} ({r.get('wear_note', '')})")
    print(f"{csv_path}: {counts['done']} run, {counts['skipped']} skipped (complete), {counts['failed']} failed")
    return 1 if counts["failed"] else 0


def _cmd_fit(args):
    from .sweep.fit import fit_summary, plot_fits, write_fits

    fits = [fit_summary(path, args.x) for path in args.summary]
    folder = args.output or os.path.dirname(os.path.abspath(args.summary[0]))
    os.makedirs(folder, exist_ok=True)
    for f in fits:
        for name, x, reason in f["left_out"]:
            print(f"left out: {f['summary']}: {name} ({f['x']} = {x:g}): {reason}")
        ft = f["fit"]
        if ft is None:
            print(f"{f['summary']}: {f['message']}")
            continue
        lo, hi = ft["exponent_ci"]
        paper = f", paper {f['paper'][0]:g} {f['x']}^{f['paper'][1]:g}" if f["paper"] else ""
        spread = (f"95 % interval of the exponent [{lo:.4g}, {hi:.4g}], R^2 {ft['r2']:.4f}, "
                  if ft["n"] >= 3 else "")
        print(f"{f['summary']}: rate = {ft['prefactor']:.4g} {f['x']}^{ft['exponent']:.4f} "
              f"({spread}{ft['n']} points){paper}" + (f"; {f['message']}" if f["message"] else ""))
    print(write_fits(fits, os.path.join(folder, "fit.csv")))
    print(plot_fits(fits, os.path.join(folder, "fit.png")))
    return 0 if all(f["fit"] is not None for f in fits) else 1


def _add_studies(sub):
    from .study import studies

    st = sub.add_parser("study", help="run a study (CSV tables and PNG figures into a folder)")
    names = st.add_subparsers(dest="study", required=True)
    for name, mod in studies().items():
        q = names.add_parser(name, help=mod.HELP)
        mod.add_arguments(q)
        q.set_defaults(func=mod.main)


def main(argv=None):
    p = argparse.ArgumentParser(prog="hybrid", description="Grain-scale abrasive wear simulator")
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a case file and write an HDF5 result file")
    r.add_argument("case")
    r.add_argument("-o", "--output", required=True, help="result file (.h5)")
    r.add_argument("--overwrite", action="store_true", help="replace an existing result file")
    r.add_argument("--resume", action="store_true", help="go on from the checkpoint beside the result "
                   "file (OUTPUT.checkpoint) and append to it; the case may change only [run] "
                   "duration, checkpoint_interval, max_energy_error, dt, dt_safety")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")
    r.add_argument("--profile", action="store_true", help="print the wall time of every component and phase of the step")
    r.set_defaults(func=_cmd_run)
    i = sub.add_parser("info", help="summarise a result file: frames, steps, dt, energy balance")
    i.add_argument("result")
    i.set_defaults(func=_cmd_info)
    pl = sub.add_parser("plot", help="draw the generated sample of a case (PNG)")
    pl.add_argument("case")
    pl.add_argument("-o", "--output", required=True)
    pl.set_defaults(func=_cmd_plot)
    ex = sub.add_parser("export", help="write a result file as an XDMF time series for ParaView")
    ex.add_argument("result")
    ex.add_argument("-o", "--output", help="the .xdmf file (default: the result's name with .xdmf); "
                    "its data goes to OUTPUT.h5")
    ex.add_argument("--every", type=_positive, default=1, metavar="K", help="every K-th frame (default 1)")
    ex.set_defaults(func=_cmd_export)
    rp = sub.add_parser("report", help="figures of a result file: wear phases, roughness, energy, "
                        "snapshots (PNG), a GIF with --movie, summary.json")
    rp.add_argument("result")
    rp.add_argument("-o", "--output", required=True, help="folder for the figures (created if missing)")
    rp.add_argument("--times", type=_times, metavar="T1,T2,...", help="snapshot times in us "
                    "(default: 4 evenly spread frames)")
    rp.add_argument("--movie", action="store_true", help="also an animated GIF of the damage")
    rp.add_argument("--every", type=_positive, metavar="K", help="movie: every K-th frame (default: about 100 frames)")
    rp.set_defaults(func=_cmd_report)
    sw = sub.add_parser("sweep", help="run a sweep file: one run per point, on dask (summary.csv)")
    sw.add_argument("sweep", help="sweep file (.toml): a base case and axes of values (docs/sweeps.md)")
    sw.add_argument("-o", "--output", help="folder of the result files and summary.csv "
                    "(default: the sweep file's name, in the current folder)")
    sw.add_argument("--base", help="another base case file, e.g. cases/wear_paper.toml (full scale)")
    sw.add_argument("--workers", type=_count, metavar="N", help="worker processes of the local "
                    "cluster (default: one per core; 0: serially in this process)")
    sw.add_argument("--threads", type=_positive, metavar="T", help="numba threads per worker (default 1)")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing dask cluster "
                    "(tcp://host:8786), e.g. a SLURMCluster's (docs/sweeps.md)")
    sw.add_argument("--dry-run", action="store_true", help="validate and list the points, run nothing")
    sw.add_argument("--summarize", action="store_true", help="write summary.csv from the result files "
                    "already in the folder, run nothing (a sweep running elsewhere)")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no notes")
    sw.set_defaults(func=_cmd_sweep)
    ft = sub.add_parser("fit", help="power-law fit of the steady wear rate of sweeps (fit.csv, fit.png)")
    ft.add_argument("summary", nargs="+", help="summary.csv of hybrid sweep (several: one panel each)")
    ft.add_argument("--x", help="the parameter column (default: the first of each summary)")
    ft.add_argument("-o", "--output", help="folder for fit.csv and fit.png (default: the first summary's)")
    ft.set_defaults(func=_cmd_fit)
    _add_studies(sub)
    args = p.parse_args(argv)
    from .errors import CaseError, RunInterrupted, SimulationError
    from .io.frames import ResultFileError

    try:
        return args.func(args)
    except CaseError as e:
        print(f"hybrid: {e.line()}", file=sys.stderr)
        return 2
    except ResultFileError as e:
        print(f"hybrid: {e}", file=sys.stderr)
        return 2
    except RunInterrupted as e:
        print(f"hybrid: {e}", file=sys.stderr)
        return 128 + int(e.signal)
    except SimulationError as e:
        print(f"hybrid: {e}", file=sys.stderr)
        return 3
    except FileNotFoundError as e:
        print(f"hybrid: no such file: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"hybrid: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hybrid: interrupted; the result file keeps every frame written so far "
              "(/stats completed = false)", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
