"""Checkpoints: the whole State in one HDF5 write, and a scene restored from it.

The file holds the case text (and the folder its relative paths resolve from), every array
of ``State.arrays()`` and the scalars of ``State.scalars()``.  Restoring rebuilds the
frozen Model from the case and replaces the state, so stepping on is bit for bit the same
as if the run had never stopped.
"""

import json
import os

import h5py
import numpy as np

__all__ = ["save_checkpoint", "load_checkpoint", "write_checkpoint", "checkpoint_path",
           "read_position", "RESUMABLE_RUN_KEYS"]

#: ``[run]`` keys a resumed run may change: how long, how often it checkpoints, its guard,
#: its step (a resume after an instability takes a smaller step), its threads and where the
#: rebuild rule measures motion from
RESUMABLE_RUN_KEYS = ("duration", "checkpoint_interval", "max_energy_error", "dt", "dt_safety",
                      "threads", "dt_estimate", "dt_contact_reach", "motion_frame")


def checkpoint_path(result_path):
    """The checkpoint beside a result file: ``OUT.h5`` -> ``OUT.h5.checkpoint``."""
    return f"{os.fspath(result_path)}.checkpoint"

#: 2: the contact history g_hist has 7 columns and groups carry g_vtx, g_grad
#: 3: meshfree states carry body_ejected, bonded interfaces their corner guards
#: 4: the runner position (attribute "runner"), the wear probe's radius and sample_step,
#:    what bounds the step (group "timestep")
#: 5: one prefix for the candidate groups (grp_*), bond_ptan, the contact length per body
#:    (body_contact_len) and the meshfree imposed mask in the state
_SCHEMA = 5


def save_checkpoint(path, scene):
    """Write the scene's state to ``path`` (atomically: a temporary file renamed).

    Parameters
    ----------
    path : str
    scene : hybrid.scene.Scene
    """
    write_checkpoint(path, scene.model, scene.state)


def write_checkpoint(path, model, state, runner=None):
    """Write ``state`` to ``path`` atomically (a temporary file, flushed, then renamed).

    Parameters
    ----------
    path : str
    model : hybrid.model.Model
    state : hybrid.state.State
    runner : dict, optional
        The runner's position (frames written, next checkpoint time, wall time so far, the
        probes' flags), JSON-serialisable; read back by `load_checkpoint` as ``scene.runner``.
    """
    from .. import __version__

    path = os.fspath(path)
    tmp = f"{path}.tmp"
    with h5py.File(tmp, "w", libver="v108", locking=False) as f:
        f.attrs["runner"] = json.dumps(runner or {})
        f.attrs["checkpoint_schema"] = _SCHEMA
        f.attrs["hybrid_version"] = __version__
        f.attrs["case"] = model.case.text
        f.attrs["base_dir"] = model.case.base_dir
        f.attrs["scalars"] = json.dumps({k: float(v) for k, v in state.scalars().items()})
        f.attrs["n_components"] = len(state.comp)
        for name, a in state.arrays().items():
            f.create_dataset(name, data=a)
        f.flush()
    with open(tmp, "rb+") as fh:  # on disk before the rename (a power cut keeps the old one)
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def read_position(path):
    """``{"t", "step", "frames", ...}`` of a checkpoint written by a run, or None (no file,
    not a checkpoint, or another schema)."""
    try:
        with h5py.File(path, "r") as f:
            if int(f.attrs.get("checkpoint_schema", 0)) != _SCHEMA:
                return None
            sc = json.loads(f.attrs["scalars"])
            pos = json.loads(f.attrs["runner"]) if "runner" in f.attrs else {}
    except (OSError, KeyError, ValueError):
        return None
    return dict(pos, t=sc["t"], step=int(sc["step"]))


def _differences(a, b):
    """Where cases ``a`` and ``b`` differ, outside `RESUMABLE_RUN_KEYS` of ``[run]``:
    a list of ``"run.key"`` and table names (empty when the model is the same)."""
    import dataclasses

    out = [f"run.{k}" for k in sorted(set(a.run) | set(b.run))
           if k not in RESUMABLE_RUN_KEYS and a.run.get(k) != b.run.get(k)]
    for fld in dataclasses.fields(a):
        if fld.compare and fld.name != "run" and getattr(a, fld.name) != getattr(b, fld.name):
            out.append(fld.name)
    return out


def load_checkpoint(path, case=None):
    """Rebuild the scene of a checkpoint and restore its state.

    Parameters
    ----------
    path : str
    case : hybrid.case.Case, optional
        Resume under this case instead of the checkpoint's own: it may differ only in the
        ``[run]`` keys of `RESUMABLE_RUN_KEYS` (a longer duration, a smaller step, ...);
        anything else is refused with a `CaseError`.

    Returns
    -------
    hybrid.scene.Scene
        With ``scene.runner``, the runner's position saved with the checkpoint (``{}`` when
        saved by `save_checkpoint`).
    """
    import tomllib

    from ..case import load_case
    from ..errors import CaseError
    from ..scene import build_scene

    path = os.fspath(path)
    if not os.path.isfile(path) or not h5py.is_hdf5(path):
        raise CaseError("not a checkpoint file (missing or not HDF5)", path)
    with h5py.File(path, "r") as f:
        schema = int(f.attrs.get("checkpoint_schema", 0))
        if schema != _SCHEMA:
            raise CaseError(f"checkpoint schema {schema}, this hybrid reads {_SCHEMA} "
                            f"(written by hybrid {f.attrs.get('hybrid_version', '?')}); "
                            "rerun from the case file", path)
        own = load_case(tomllib.loads(f.attrs["case"]), base_dir=f.attrs["base_dir"])
        if case is None:
            case = own
        elif _differences(case, own):
            raise CaseError("the case differs from the checkpoint's in "
                            + ", ".join(_differences(case, own)) + " (a resumed run may change only "
                            + ", ".join(RESUMABLE_RUN_KEYS) + " of [run]; output_interval defaults "
                            "to duration / 100: set it to extend a run)", case.path)
        runner = json.loads(f.attrs["runner"]) if "runner" in f.attrs else {}
        scene = build_scene(case)
        state = scene.state
        if int(f.attrs["n_components"]) != len(state.comp):
            raise ValueError("the checkpoint does not match its case (components differ)")
        for k in range(len(state.comp)):
            state.comp[k] = {n: np.array(a) for n, a in f[f"comp{k}"].items()}
        state.iface = {n: np.array(a) for n, a in f["iface"].items()} if "iface" in f else {}
        state.wear = {n: np.array(a) for n, a in f["wear"].items()} if "wear" in f else {}
        state.timestep = {n: np.array(a) for n, a in f["timestep"].items()} if "timestep" in f else {}
        sc = json.loads(f.attrs["scalars"])
    # objects derived from the arrays of the scene's first state (the factorised mass of
    # bond_mass_scaling reads and writes that state's arrays): rebuilt from the restored ones
    state.scratch.clear()
    state.t = sc.pop("t")
    state.step = int(sc.pop("step"))
    state.dt = sc.pop("dt")
    state.dt_critical = sc.pop("dt_critical")
    state.dt_min = sc.pop("dt_min")
    state.ledger = {k.split("/", 1)[1]: v for k, v in sc.items()}
    return type(scene)(scene.model, state, runner)
