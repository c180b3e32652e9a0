"""Run many independent points (one case, one result file each) on dask.distributed.

:func:`run_points` is the one runner every sweep and study uses (docs/sweeps.md): a
LocalCluster of one single-threaded worker process per core by default, an existing
cluster by its scheduler address, or in process and serially (``workers=0``).  A point
whose result file is complete is skipped, an incomplete one resumed from its checkpoint
(or rerun when it has none), a failing one reported with its error while the others go on.
"""

import os
import sys
import time

__all__ = ["run_points", "point_case", "result_state", "local_cluster", "THREAD_ENV", "WORKER_CONFIG"]

#: environment of every worker process: numba's pool (and the BLAS pools numpy may use)
#: sized to the worker's thread count, so that workers x threads <= cores
THREAD_ENV = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def point_case(case, threads):
    """The case of one point as ``(tables, base_dir)``, ``[run] threads`` set.

    Parameters
    ----------
    case : dict or hybrid.Case
        A dict of case tables (relative paths resolve from the current folder) or a loaded
        case (its own text and folder).
    threads : int
        numba threads of the worker: ``[run] threads`` is set to it unless the case sets
        the key itself (then the worker's pool, of ``threads`` threads, caps it).

    Returns
    -------
    (dict, str): plain tables (picklable) and the absolute folder paths resolve from.
    """
    import copy
    import tomllib

    from ..case import Case

    if isinstance(case, Case):
        tables = tomllib.loads(case.text)
        base_dir = case.base_dir
    elif isinstance(case, dict):
        tables = copy.deepcopy(case)
        base_dir = os.getcwd()
    else:
        raise TypeError(f"a point's case is a dict or a hybrid.Case, not a {type(case).__name__}")
    run = tables.setdefault("run", {})
    if isinstance(run, dict) and "threads" not in run:
        run["threads"] = int(threads)
    return tables, os.path.abspath(base_dir)


def result_state(path):
    """``"missing"``, ``"complete"`` (``/stats`` ``completed`` true) or ``"incomplete"``
    (anything else: a killed run, a failed one, a file that is not a result file)."""
    if not os.path.exists(path):
        return "missing"
    try:
        import h5py

        with h5py.File(path, "r", locking=False) as f:
            if "stats" in f and bool(f["stats"].attrs.get("completed", False)):
                return "complete"
    except OSError:
        pass
    return "incomplete"


def _same_case(path, tables):
    """Whether the result file was made from these case tables (``[run] threads`` aside).

    Returns None when they match, else one line saying so."""
    import tomllib

    import h5py

    def plain(t):
        t = {k: v for k, v in t.items()}
        t["run"] = {k: v for k, v in t.get("run", {}).items() if k != "threads"}
        return t

    from ..case.text import dumps, plain as plain_tables

    with h5py.File(path, "r", locking=False) as f:
        text = f.attrs.get("case", "")
    try:
        old = plain(tomllib.loads(text))
        new = plain(tomllib.loads(dumps(plain_tables(tables), "<point>")))
    except Exception:  # noqa: BLE001 - an unreadable case text: not the same case
        old, new = None, True
    if old == new:
        return None
    return (f"{path} holds the result of another case (the sweep's base case or keys changed "
            "since it was made): move it away, or run into another folder")


def _one_line(exc):
    """An exception as one line: a CaseError's own line, else ``Type: message``."""
    from ..errors import CaseError

    if isinstance(exc, CaseError):
        return exc.line()
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _run_point(name, tables, base_dir, path):
    """Run one point where it is called (a worker, or this process); never raises.

    Returns the row of :func:`run_points` (without ``point_summary``'s scalars).
    """
    import warnings

    t0, c0 = time.perf_counter(), time.process_time()
    row = {"name": name, "status": "failed", "error": None, "result": path,
           "wall_time_s": 0.0, "cpu_time_s": 0.0, "warnings": ""}
    caught = []
    try:
        state = result_state(path)
        if state == "complete":
            other = _same_case(path, tables)
            if other is not None:
                row["error"] = other
                return row
            row["status"] = "skipped"
            return row
        from ..case import load_case
        from ..errors import CaseError
        from ..io.checkpoint import checkpoint_path
        from ..runner import run

        case = load_case(tables, base_dir=base_dir)
        resume = state == "incomplete" and os.path.isfile(checkpoint_path(path))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if resume:
                try:
                    run(case, out=path, resume=True, progress=False)
                except CaseError as e:  # a checkpoint this code cannot take: start again
                    row["warnings"] = f"checkpoint not resumed ({_one_line(e)}): run from the start"
                    resume = False
            if not resume:
                run(case, out=path, overwrite=True, progress=False)
        row["status"] = "done"
        row["resumed"] = bool(resume)
        row["cpu_time_s"] = time.process_time() - c0
        _store_cpu(path, row["cpu_time_s"])
    except BaseException as e:  # noqa: BLE001 - a point's failure is a row, not a crash
        from ..errors import RunInterrupted

        if isinstance(e, (KeyboardInterrupt, SystemExit, RunInterrupted)) and threading_main():
            raise  # Ctrl-C of a serial sweep stops the sweep (the point resumes next time)
        row["error"] = _one_line(e)
    finally:
        row["wall_time_s"] = time.perf_counter() - t0
        if row["status"] != "done":  # a done point's CPU time is the one stored in its file
            row["cpu_time_s"] = time.process_time() - c0
        ours = sorted({" ".join(str(w.message).split()) for w in caught
                       if w.category.__module__.startswith("hybrid")})
        row["warnings"] = "; ".join(([row["warnings"]] if row["warnings"] else []) + ours)
    return row


def _store_cpu(path, cpu):
    """Add the run's CPU time (s) to its ``/stats`` (``sweep_cpu_time_s``), so that a
    skipped point still reports it."""
    import h5py

    from .summary import CPU_KEY

    with h5py.File(path, "a", libver="v108", locking=False) as f:
        f["stats"].attrs[CPU_KEY] = float(cpu)


def threading_main():
    """Whether this is the main thread of the main process (Ctrl-C belongs to the user)."""
    import multiprocessing
    import threading

    return (threading.current_thread() is threading.main_thread()
            and multiprocessing.parent_process() is None)


def _summarise(row):
    if row["status"] == "failed":
        return row
    from .summary import point_summary

    try:
        measured = {k: row[k] for k in ("wall_time_s", "cpu_time_s")}
        row.update(point_summary(row["result"]))
        if row["status"] == "done":  # this call's own figures; a skipped point the file's
            row.update(measured)
    except Exception as e:  # noqa: BLE001 - an unreadable file is a failed point
        row["status"] = "failed"
        row["error"] = f"summary: {_one_line(e)}"
    return row


#: dask settings of the LocalCluster that runs the points (its scheduler, nannies and
#: workers; docs/sweeps.md "Efficiency"):
#:
#: - the workers' statistical profiler samples the running task's stack every 10 ms: each
#:   run of 0.1 µs of the wear demo cost 20 % more CPU than alone (26.3-27.1 s against
#:   22.1 s; 23.0-24.0 s without it);
#: - the event loops' tick (20 ms), the nannies' memory monitor (100 ms) and the system
#:   monitor (500 ms) wake the five processes of a 2-worker cluster about 300 times a second
#:   on cores the runs need: 9.5 % of a core with the defaults on the loaded machine, 1.4 %
#:   with these.  A worker past its memory limit is then stopped within 1 s, not 0.1 s.
WORKER_CONFIG = {"distributed.worker.profile.enabled": False,
                 "distributed.admin.tick.interval": "1s",
                 "distributed.worker.memory.monitor-interval": "1s",
                 "distributed.admin.system-monitor.interval": "5s"}


def local_cluster(workers, threads, dashboard=":0"):
    """A LocalCluster of ``workers`` processes of ``threads`` threads each for the runs: numba's
    and the BLAS pools sized to ``threads``, `WORKER_CONFIG` set in the scheduler, the
    nannies and every worker."""
    import dask
    from dask.distributed import LocalCluster

    env = {k: str(threads) for k in THREAD_ENV}
    with dask.config.set(WORKER_CONFIG):  # read at start; the nannies pass it to their workers
        return LocalCluster(n_workers=workers, threads_per_worker=threads, processes=True,
                            dashboard_address=dashboard, env=env, silence_logs=40)


def run_points(points, folder, *, workers=None, scheduler=None, progress=True, threads_per_worker=None):
    """Run every point, each into ``folder/NAME.h5``; one failure does not stop the others.

    Parameters
    ----------
    points : list of (str, dict or hybrid.Case)
        ``(name, case)``: a file-safe name (letters, digits, ``. _ - +``) and the case.
    folder : str
        Created if missing.  A complete result file there is reused (status
        ``"skipped"``); an incomplete one is resumed from its checkpoint
        (``NAME.h5.checkpoint``) when there is one, else rerun.
    workers : int, optional
        ``None``: a dask LocalCluster of ``os.cpu_count()`` worker processes; ``N >= 1``: of
        N; ``0``: in this process, serially (tests, debugging).
    scheduler : str, optional
        Address of a running dask scheduler (``tcp://host:8786``, a SLURMCluster's
        ``scheduler_address``): its workers run the points (``workers`` is ignored).
    progress : bool
        A tqdm bar counting points (on stderr).  Runs themselves show no bar.
    threads_per_worker : int, optional
        numba threads of each run (default 1): a LocalCluster's workers each get that many
        threads (numba's pool and the BLAS pools sized to it), and each point's ``[run]
        threads`` is set to it unless the case sets the key itself.

    Returns
    -------
    list of dict, one per point in the order given: ``name``, ``status`` (``"done"``,
    ``"skipped"``, ``"failed"``), ``error`` (one line or None), ``result`` (path),
    ``wall_time_s`` and ``cpu_time_s`` (s, of the run in its process: 0 when skipped),
    ``warnings`` (the run's own warnings, one line), and the scalars of
    :func:`hybrid.sweep.point_summary` unless failed.
    """
    from .names import check_name

    threads = int(threads_per_worker or 1)
    if threads < 1:
        raise ValueError(f"threads_per_worker must be >= 1, got {threads_per_worker!r}")
    names = [n for n, _ in points]
    for n in names:
        check_name(n)
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"point names must be unique: {', '.join(dup)}")
    folder = os.path.abspath(os.fspath(folder))
    os.makedirs(folder, exist_ok=True)
    jobs = [(n, *point_case(c, threads), os.path.join(folder, f"{n}.h5")) for n, c in points]
    bar = None
    if progress and jobs:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), unit="point", desc="sweep", file=sys.stderr)
    try:
        rows = [None] * len(jobs)
        todo = []
        for k, job in enumerate(jobs):  # complete points need no worker (nor a cluster)
            if result_state(job[3]) == "complete":
                rows[k] = _summarise(_run_point(*job))
                _tick(bar, rows[k])
            else:
                todo.append(k)
        if scheduler is None and workers == 0:
            for k in todo:
                rows[k] = _summarise(_run_point(*jobs[k]))
                _tick(bar, rows[k])
        elif todo:
            for k, row in zip(todo, _run_dask([jobs[k] for k in todo], workers, scheduler, threads, bar)):
                rows[k] = row
        return rows
    finally:
        if bar is not None:
            bar.close()


def _tick(bar, row):
    if bar is not None:
        bar.set_postfix_str(f"{row['name']} {row['status']}", refresh=False)
        bar.update(1)


def _run_dask(jobs, workers, scheduler, threads, bar):
    import dask
    from dask.distributed import Client, as_completed

    cluster = None
    if scheduler is None:
        n = (os.cpu_count() or 1) if workers is None else int(workers)
        if n < 1:
            raise ValueError(f"workers must be >= 0, got {workers!r}")
        cluster = local_cluster(min(n, len(jobs)) or 1, threads)
        with dask.config.set(WORKER_CONFIG):
            client = Client(cluster)
    else:
        client = Client(scheduler)
    rows = [None] * len(jobs)
    try:
        futs = {}
        for k, job in enumerate(jobs):
            fut = client.submit(_run_point, *job, key=f"hybrid-point-{job[0]}-{os.getpid()}-{time.time_ns()}",
                                pure=False, retries=0)
            futs[fut] = k
        for fut in as_completed(list(futs)):
            k = futs[fut]
            try:
                row = fut.result()
            except Exception as e:  # noqa: BLE001 - a lost worker fails its point only
                row = {"name": jobs[k][0], "status": "failed", "error": f"worker: {_one_line(e)}",
                       "result": jobs[k][3], "wall_time_s": float("nan"),
                       "cpu_time_s": float("nan"), "warnings": ""}
            rows[k] = _summarise(row)
            _tick(bar, rows[k])
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return rows
