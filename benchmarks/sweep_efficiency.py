"""Parallel efficiency of `hybrid.sweep.run_points`: N identical points on W workers against
the same N run serially in one process.

    python benchmarks/sweep_efficiency.py [--points 8] [--workers 2] [--duration 0.1]
                                          [--base cases/wear_demo.toml] [--csv FILE]

``--dask KEY=VALUE`` (repeatable) sets a dask configuration key for the parallel phase
(the scheduler, the nannies and, through them, the workers), e.g. ``--dask
distributed.admin.tick.interval=1s``, to measure a setting of your own cluster.

Each point is the wear demo cut to ``--duration`` µs (the coupled scene of the sweeps:
meshfree grains, FEM base, bonds, rigid debris; 0.1 µs is about 20-40 s on one core), all
points the same case under different names, so they cost the same.  Serial: ``workers=0``
(one after another in this process).  Parallel: a LocalCluster of W single-threaded worker
processes, its start and stop included.  Printed: the load average (``os.getloadavg``)
before and after, each run's wall and CPU time, the CPU time of everything else the
parallel phase ran (this process: the scheduler, the nannies, the client; the worker
processes outside their runs: ``getrusage`` of this process and of its reaped children),
serial wall, parallel wall and

    efficiency = serial wall / (W x parallel wall).

Nothing here is a test: the figures depend on the machine and on what else runs on it.
"""

import argparse
import csv
import os
import shutil
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))


def _load():
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def _cpu(who):
    import resource

    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--points", type=int, default=8)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--duration", type=float, default=0.1, help="µs of the cut (default 0.1)")
    p.add_argument("--base", default=os.path.join(os.path.dirname(HERE), "cases", "wear_demo.toml"))
    p.add_argument("--csv", help="write the per-run table here")
    p.add_argument("--dask", action="append", default=[], metavar="KEY=VALUE",
                   help="a dask configuration key for the parallel phase (repeatable)")
    a = p.parse_args(argv)

    import resource

    import dask
    import yaml

    from hybrid.sweep import run_points

    extra = {}
    for kv in a.dask:
        key, sep, val = kv.partition("=")
        if not sep or not key:
            p.error(f"--dask {kv!r}: expected KEY=VALUE")
        extra[key] = yaml.safe_load(val)

    with open(a.base, "rb") as fh:
        case = tomllib.load(fh)
    case["run"]["duration"] = a.duration
    case["run"]["output_interval"] = a.duration / 10
    case["run"].pop("checkpoint_interval", None)
    base_dir = os.path.dirname(os.path.abspath(a.base))
    points = [(f"rep-{k}", case) for k in range(a.points)]
    tmp = tempfile.mkdtemp(prefix="sweep_eff_")
    old = os.getcwd()
    os.chdir(base_dir)  # dict cases resolve relative paths from the current folder
    try:
        print(f"load average before: {_load()}  ({os.cpu_count()} cores)", flush=True)
        t = time.perf_counter()
        serial = run_points(points, os.path.join(tmp, "serial"), workers=0)
        t_serial = time.perf_counter() - t
        print(f"serial: {t_serial:.1f} s wall; load average {_load()}", flush=True)
        t = time.perf_counter()
        c0, k0 = _cpu(resource.RUSAGE_SELF), _cpu(resource.RUSAGE_CHILDREN)
        with dask.config.set(extra):
            par = run_points(points, os.path.join(tmp, "parallel"), workers=a.workers)
        t_par = time.perf_counter() - t
        cpu_main = _cpu(resource.RUSAGE_SELF) - c0
        cpu_children = _cpu(resource.RUSAGE_CHILDREN) - k0
        print(f"parallel: {t_par:.1f} s wall; load average after: {_load()}", flush=True)
    finally:
        os.chdir(old)
        shutil.rmtree(tmp, ignore_errors=True)
    bad = [r for r in serial + par if r["status"] != "done"]
    for r in bad:
        print(f"point {r['name']}: {r['status']} {r['error']}")
    rows = []
    print(f"{'mode':<9}{'point':<8}{'wall (s)':>10}{'cpu (s)':>10}{'steps':>9}")
    for mode, rs in (("serial", serial), ("parallel", par)):
        for r in rs:
            rows.append({"mode": mode, "point": r["name"], "wall_time_s": r["wall_time_s"],
                         "cpu_time_s": r["cpu_time_s"], "steps": r.get("steps")})
            print(f"{mode:<9}{r['name']:<8}{r['wall_time_s']:>10.2f}{r['cpu_time_s']:>10.2f}{r.get('steps', 0):>9}")
    cpu_s = sum(r["cpu_time_s"] for r in serial)
    cpu_p = sum(r["cpu_time_s"] for r in par)
    eff = t_serial / (a.workers * t_par)
    print(f"points {a.points}, workers {a.workers}, duration {a.duration} us each")
    print(f"serial wall {t_serial:.1f} s (CPU of the runs {cpu_s:.1f} s)")
    print(f"parallel wall {t_par:.1f} s (CPU of the runs {cpu_p:.1f} s)")
    print(f"  CPU beside the runs: this process (scheduler, nannies, client) {cpu_main:.1f} s, "
          f"the workers outside their runs {cpu_children - cpu_p:.1f} s"
          + (f"; dask settings {extra}" if extra else ""))
    print(f"efficiency = serial / ({a.workers} x parallel) = {100 * eff:.1f} %")
    if a.csv:
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
            fh.write(f"# serial wall {t_serial:.3f} s, parallel wall {t_par:.3f} s, efficiency {eff:.4f}; "
                     f"CPU beside the runs: main process {cpu_main:.3f} s, workers outside "
                     f"their runs {cpu_children - cpu_p:.3f} s{'; dask ' + repr(extra) if extra else ''}\n")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
