"""Run a case: build the scene, step it to the end, write frames, report."""

import math
import os
import sys
import time

import numpy as np

from .case import Case, load_case
from .errors import CaseError
from .integrate import energies, step
from .scene import build_scene

__all__ = ["run", "RunResult", "SimulationError", "load_reactions"]


class SimulationError(RuntimeError):
    """The run could not go on (non-finite state); the result file keeps what was written."""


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
            per_comp[ci] = (comp.load_reactions_at(cs, state.t) if hasattr(comp, "load_reactions_at")
                            else comp.load_reactions(cs))
        out[k] = per_comp[ci][row]
    return out


def _finite(state):
    for d in state.comp:
        for a in d.values():
            if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                return False
    return True


def run(case, out=None, *, overwrite=False, progress=None, version=None, profile=False):
    """Run a case to its end.

    Parameters
    ----------
    case : Case, dict or path
    out : str, optional
        HDF5 result file; refused if it exists unless ``overwrite``.
    progress : bool, optional
        Show a progress bar (default: when stderr is a terminal).
    profile : bool
        Time every component and phase of the step; the table is ``result.profile``.

    Returns
    -------
    RunResult
    """
    from . import __version__

    if not isinstance(case, Case):
        case = load_case(case)
    if out is not None:
        out = os.fspath(out)
        if os.path.exists(out) and not overwrite:
            raise CaseError("the result file exists (use --overwrite / overwrite=True)", out)
        folder = os.path.dirname(os.path.abspath(out))
        if not os.path.isdir(folder):
            raise CaseError("the folder of the result file does not exist", out)
    wall0 = time.perf_counter()
    scene = build_scene(case)
    model, state = scene.model, scene.state
    if profile:
        from .integrate import Profile

        model.extras["profile"] = Profile()
    duration = float(case.run["duration"])
    interval = float(case.run.get("output_interval", duration / 100))
    n_frames = int(math.floor(duration / interval + 1e-9)) + 1
    frame_times = interval * np.arange(n_frames)
    if frame_times[-1] < duration * (1 - 1e-12):
        frame_times = np.append(frame_times, duration)
    wear = scaling = None
    if case.wear is not None:
        from .scaling import ScalingProbe
        from .wear import WearProbe

        wear = WearProbe(model, state)
        scaling = ScalingProbe.build(model, state, wear)  # /scaling: None without debris or sliding
    writer = None
    if out is not None:
        from .io.results import ResultWriter

        writer = ResultWriter(out, model, state, version or __version__,
                              extras=[scaling] if scaling is not None else [])
    show = sys.stderr.isatty() if progress is None else progress
    bar = None
    if show:
        import shutil

        from tqdm import tqdm

        cols = shutil.get_terminal_size((100, 20)).columns
        bar = tqdm(total=duration, unit="us", unit_scale=False, ncols=cols if cols >= 40 else 100,
                   bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} us [{elapsed}<{remaining}{postfix}]")

    def write_frame():
        if writer is not None:
            w = wear.measure(model, state) if wear is not None else None
            writer.frame(state, energies(model, state), load_reactions(model, state), w)

    write_frame()
    k_frame = 1
    completed = False
    err = None
    last_bar_t, last_bar_step, last_wall = 0.0, 0, time.perf_counter()
    try:
        while k_frame < len(frame_times):
            target = frame_times[k_frame]
            while state.t < target - 1e-12 * max(1.0, target):
                h = min(state.dt, target - state.t)
                step(model, state, h)
                if wear is not None:
                    wear.after_step(model, state)
                if bar is not None and state.step % 200 == 0:
                    now = time.perf_counter()
                    if now - last_wall > 0.2:
                        bar.set_postfix_str(f"{(state.step - last_bar_step) / (now - last_wall):.3g} steps/s")
                        bar.update(state.t - last_bar_t)
                        last_bar_t, last_bar_step, last_wall = state.t, state.step, now
            if not _finite(state):
                raise SimulationError(
                    f"the state became non-finite at t = {state.t:.6g} us (step {state.step}, "
                    f"dt = {state.dt:.3g} us, critical step {state.dt_critical:.3g} us): the step is "
                    "too large for the stiffest spring, or a body was launched through another")
            write_frame()
            k_frame += 1
        completed = True
    except SimulationError as e:
        err = e
    finally:
        if bar is not None:
            bar.update(state.t - last_bar_t)
            bar.close()
        wall = time.perf_counter() - wall0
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
    res.profile = model.extras["profile"].report() if profile else None
    return res
