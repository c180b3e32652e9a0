"""Run a case: build the scene, step it to the end, write frames, report."""

import math
import os
import sys
import time

import numpy as np

from .case import Case, load_case
from .errors import CaseError, RunInterrupted, SimulationError
from .integrate import energies, step
from .scene import build_scene

__all__ = ["run", "RunResult", "SimulationError", "RunInterrupted", "load_reactions"]


class RunResult:
    """What ``run`` returns: the scene at the end, the output path and the run statistics."""

    def __init__(self, scene, path, stats):
        self.scene = scene
        self.path = path
        self.stats = stats

    def __repr__(self):
        return f"RunResult(path={self.path!r}, stats={self.stats!r})"


def load_reactions(model, state):
    """(n_loads, 2) float, N/m: the force each ``[[loads]]`` entry exerts on its body."""
    out = np.zeros((len(model.case.loads), 2))
    per_comp = {}
    for k, slot in enumerate(model.load_slots):
        if slot is None:
            continue
        ci, row = slot
        if ci not in per_comp:
            comp = model.components[ci]
            cs = state.comp[ci]
            per_comp[ci] = comp.load_reactions(cs, state.t)
        out[k] = per_comp[ci][row]
    return out


class _Signals:
    """SIGINT and SIGTERM during a run set a flag; the loop stops after its current step."""

    def __init__(self):
        self.caught = None
        self.old = {}

    def __enter__(self):
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self.old[sig] = signal.signal(sig, self._catch)
        return self

    def _catch(self, signum, frame):
        self.caught = signum

    def __exit__(self, *exc):
        import signal

        for sig, h in self.old.items():
            signal.signal(sig, h)
        return False


def _frame_times(run_table):
    duration = float(run_table["duration"])
    interval = float(run_table["output_interval"])
    n_frames = int(math.floor(duration / interval + 1e-9)) + 1
    times = interval * np.arange(n_frames)
    if times[-1] < duration * (1 - 1e-12):
        times = np.append(times, duration)
    return times


def _snapshot(state):
    import copy

    return copy.deepcopy(state)


def run(case, out=None, *, overwrite=False, resume=False, progress=None, version=None, profile=False):
    """Run a case to its end.

    Parameters
    ----------
    case : Case, dict or path
    out : str, optional
        HDF5 result file; refused if it exists unless ``overwrite`` (or ``resume``).
    resume : bool
        Go on from the checkpoint beside ``out`` (``OUT.h5.checkpoint``), appending to
        ``out``.  The case may differ from the checkpoint's only in the ``[run]`` keys
        ``duration``, ``checkpoint_interval``, ``max_energy_error``, ``dt``, ``dt_safety``;
        with the same case the result is bit for bit the one of an uninterrupted run.
    progress : bool, optional
        Show a progress bar (default: when stderr is a terminal).
    profile : bool
        Time every component and phase of the step; the table is ``result.profile``.

    Checkpoints (``[run] checkpoint_interval``, µs) are written atomically beside ``out``;
    SIGINT and SIGTERM stop the run after its current step with a checkpoint and raise
    `RunInterrupted`; the instability guard (`hybrid.guard`) raises `InstabilityError`
    and keeps the last good frame's state as the checkpoint.  Either way the result file
    holds every frame so far with ``/stats completed = false``.

    Returns
    -------
    RunResult
    """
    import warnings

    from . import __version__
    from .guard import InstabilityError, check_frame, check_step, setup_warnings
    from .io.checkpoint import checkpoint_path, load_checkpoint, write_checkpoint

    if not isinstance(case, Case):
        case = load_case(case)
    ckpt = None
    if out is not None:
        out = os.fspath(out)
        ckpt = checkpoint_path(out)
        if resume:
            if not os.path.isfile(out):
                raise CaseError("nothing to resume: the result file does not exist", out)
            if not os.path.isfile(ckpt):
                raise CaseError("nothing to resume: no checkpoint beside the result file (a run "
                                "writes one with [run] checkpoint_interval, or when interrupted)", ckpt)
        elif os.path.exists(out) and not overwrite:
            raise CaseError("the result file exists (use --overwrite / overwrite=True, "
                            "or --resume to go on from its checkpoint)", out)
        folder = os.path.dirname(os.path.abspath(out))
        if not os.path.isdir(folder):
            raise CaseError("the folder of the result file does not exist", out)
    elif resume:
        raise CaseError("resume needs the result file of the run (out=...)")
    wall0 = time.perf_counter()
    run_table = case.run
    if resume:
        scene = load_checkpoint(ckpt, case=case)
        pos = scene.runner
        if not pos:
            raise CaseError("the checkpoint was not written by a run (no runner position): "
                            "it cannot be appended to a result file", ckpt)
        model, state = scene.model, scene.state
        old = pos.get("run", {})
        if (old.get("dt") != run_table["dt"] or old.get("dt_safety") != run_table["dt_safety"]
                or old.get("dt_estimate", "bounds") != run_table["dt_estimate"]
                or old.get("dt_contact_reach", "candidates") != run_table["dt_contact_reach"]
                or old.get("motion_frame", "lab") != run_table["motion_frame"]):
            from .integrate import _choose_dt

            _choose_dt(model, state)  # the resumed run's own step from here on
    else:
        scene = build_scene(case)
        model, state = scene.model, scene.state
        pos = {}
        if os.path.exists(ckpt or ""):
            os.remove(ckpt)  # a new run: a stale checkpoint must not be resumed into it
    setup_warnings(model, state)
    prof = None
    if profile:
        from .integrate import Profile

        prof = Profile()
    duration = float(run_table["duration"])
    frame_times = _frame_times(run_table)
    ck_every = run_table["checkpoint_interval"]
    max_err = float(run_table["max_energy_error"])
    wear = scaling = None
    with warnings.catch_warnings():
        if resume:  # set-up warnings were given when the run started
            warnings.simplefilter("ignore")
        if case.wear is not None:
            from .scaling import ScalingProbe
            from .wear import WearProbe

            wear = WearProbe(model, state)
            scaling = ScalingProbe.build(model, state, wear)  # /scaling: None without debris or sliding
    if scaling is not None and pos:
        scaling.warned = bool(pos.get("scaling_warned", False))
        scaling.was_inside = bool(pos.get("scaling_was_inside", False))
    writer = None
    if out is not None:
        from .io.results import ResultWriter

        writer = ResultWriter(out, model, state, version or __version__,
                              extras=[scaling] if scaling is not None else [],
                              resume=pos["frames"] if resume else None)
    show = sys.stderr.isatty() if progress is None else progress
    bar = None
    if show:
        import shutil

        from tqdm import tqdm

        cols = shutil.get_terminal_size((100, 20)).columns
        bar = tqdm(total=duration, initial=state.t, unit="us", unit_scale=False,
                   ncols=cols if cols >= 40 else 100,
                   bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} us [{elapsed}<{remaining}{postfix}]")

    wall_before = float(pos.get("wall_time_s", 0.0))
    k_frame = int(pos.get("frames", 0))
    next_ck = float(pos["next_checkpoint"]) if pos.get("next_checkpoint") is not None else (
        ck_every if ck_every else None)
    if ck_every and resume and pos.get("checkpoint_interval") != ck_every:
        next_ck = state.t + ck_every

    def position(frames):
        return {"frames": int(frames), "next_checkpoint": next_ck, "checkpoint_interval": ck_every,
                "wall_time_s": wall_before + time.perf_counter() - wall0,
                "run": {k: run_table[k] for k in ("dt", "dt_safety", "dt_estimate", "dt_contact_reach",
                                                   "motion_frame")},
                "scaling_warned": bool(scaling.warned) if scaling is not None else False,
                "scaling_was_inside": bool(scaling.was_inside) if scaling is not None else False,
                "energy_over": bool(over)}

    def checkpoint(st, frames):
        if ckpt is not None:
            write_checkpoint(ckpt, model, st, position(frames))

    def write_frame(e):
        if writer is not None:
            w = wear.measure(model, state) if wear is not None else None
            writer.frame(state, e, load_reactions(model, state), w)
        ts = state.timestep  # the next frame's smallest estimate starts from the current one
        if "frame_min" in ts:
            ts["frame_min"][0] = state.dt_critical
            ts["frame_limit"][:] = ts["limit"]

    over = bool(pos.get("energy_over", False))  # the last frame's balance was over the limit
    if k_frame == 0:
        e = energies(model, state)
        check_frame(model, state, e, max_err)
        write_frame(e)
        k_frame = 1
    good = (_snapshot(state), k_frame)  # the last state that passed the guard, at a frame
    completed = False
    err = None
    last_bar_t, last_bar_step, last_wall = state.t, state.step, time.perf_counter()
    sigs = _Signals()
    try:
        with sigs:
            while k_frame < len(frame_times):
                target = frame_times[k_frame]
                while state.t < target - 1e-12 * max(1.0, target):
                    h = min(state.dt, target - state.t)
                    step(model, state, h, prof)
                    if wear is not None:
                        wear.after_step(model, state)
                    check_step(model, state)
                    if next_ck is not None and state.t >= next_ck - 1e-12 * max(1.0, next_ck):
                        while next_ck <= state.t + 1e-12 * max(1.0, next_ck):
                            next_ck += ck_every
                        checkpoint(state, k_frame)
                    if sigs.caught is not None:
                        break
                    if bar is not None and state.step % 200 == 0:
                        now = time.perf_counter()
                        if now - last_wall > 0.2:
                            bar.set_postfix_str(f"{(state.step - last_bar_step) / (now - last_wall):.3g} steps/s")
                            bar.update(state.t - last_bar_t)
                            last_bar_t, last_bar_step, last_wall = state.t, state.step, now
                if sigs.caught is not None:
                    break
                e = energies(model, state)
                over = check_frame(model, state, e, max_err, over, last=k_frame == len(frame_times) - 1)
                write_frame(e)
                k_frame += 1
                if not over:
                    good = (_snapshot(state), k_frame)
            if sigs.caught is not None:
                import signal

                name = signal.Signals(sigs.caught).name
                e = energies(model, state)
                try:
                    check_frame(model, state, e, max_err, over)
                    checkpoint(state, k_frame)
                    at = state.t
                except InstabilityError:
                    checkpoint(good[0], good[1])
                    at = good[0].t
                src = case.path if case.path and case.path != "<dict>" else "CASE"
                how = (f"; resume with: hybrid run {src} -o {out} --resume (checkpoint at t = {at:.6g} us)"
                       if ckpt is not None else "")
                raise RunInterrupted(f"stopped by {name} at t = {state.t:.6g} us (step {state.step}); "
                                     f"the result file holds {k_frame} frames (/stats completed = false)"
                                     + how, sigs.caught)
            completed = True
            if ck_every:
                checkpoint(state, k_frame)  # a longer duration can resume from the end
    except InstabilityError as e:
        if ckpt is not None:
            over = False  # the good state's own frame was within the limit
            checkpoint(good[0], good[1])
            e.args = (e.args[0] + f"; the last good state (t = {good[0].t:.6g} us, frame "
                      f"{good[1] - 1}) is kept in {ckpt} (resume with a smaller dt_safety or dt)",)
        err = e
    except SimulationError as e:
        err = e
    finally:
        if bar is not None:
            bar.update(state.t - last_bar_t)
            bar.close()
        wall = wall_before + time.perf_counter() - wall0
        stats = {
            "steps": int(state.step),
            "dt": float(state.dt),
            "dt_critical": float(state.dt_min),
            "dt_mean": float(state.t / state.step) if state.step else 0.0,
            "wall_time_s": float(wall),
            "completed": bool(completed),
            "rebuilds": int(state.iface.get("n_rebuilds", [0])[0]),
        }
        if writer is not None:
            writer.close(stats)
    if err is not None:
        raise err
    res = RunResult(scene, out, stats)
    res.profile = prof.report() if prof is not None else None
    return res
