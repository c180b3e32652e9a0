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

__all__ = ["save_checkpoint", "load_checkpoint"]

#: 2: the contact history g_hist has 7 columns and groups carry g_vtx, g_grad
#: 3: meshfree states carry body_ejected, bonded interfaces their corner guards
_SCHEMA = 3


def save_checkpoint(path, scene):
    """Write the scene's state to ``path`` (atomically: a temporary file renamed).

    Parameters
    ----------
    path : str
    scene : hybrid.scene.Scene
    """
    from .. import __version__

    state = scene.model, scene.state
    model, state = state
    tmp = f"{path}.tmp"
    with h5py.File(tmp, "w") as f:
        f.attrs["checkpoint_schema"] = _SCHEMA
        f.attrs["hybrid_version"] = __version__
        f.attrs["case"] = model.case.text
        f.attrs["base_dir"] = model.case.base_dir
        f.attrs["scalars"] = json.dumps({k: float(v) for k, v in state.scalars().items()})
        f.attrs["n_components"] = len(state.comp)
        for name, a in state.arrays().items():
            f.create_dataset(name, data=a)
    os.replace(tmp, path)


def load_checkpoint(path):
    """Rebuild the scene of a checkpoint and restore its state.

    Returns
    -------
    hybrid.scene.Scene
    """
    import tomllib

    from ..case import load_case
    from ..scene import build_scene

    with h5py.File(path, "r") as f:
        schema = int(f.attrs.get("checkpoint_schema", 0))
        if schema != _SCHEMA:
            raise ValueError(f"{path}: checkpoint schema {schema}, this hybrid reads {_SCHEMA} "
                             f"(written by hybrid {f.attrs.get('hybrid_version', '?')}); "
                             "rerun from the case file")
        case = load_case(tomllib.loads(f.attrs["case"]), base_dir=f.attrs["base_dir"])
        scene = build_scene(case)
        state = scene.state
        if int(f.attrs["n_components"]) != len(state.comp):
            raise ValueError("the checkpoint does not match its case (components differ)")
        for k in range(len(state.comp)):
            state.comp[k] = {n: np.array(a) for n, a in f[f"comp{k}"].items()}
        state.iface = {n: np.array(a) for n, a in f["iface"].items()} if "iface" in f else {}
        state.wear = {n: np.array(a) for n, a in f["wear"].items()} if "wear" in f else {}
        sc = json.loads(f.attrs["scalars"])
    state.t = sc.pop("t")
    state.step = int(sc.pop("step"))
    state.dt = sc.pop("dt")
    state.dt_critical = sc.pop("dt_critical")
    state.dt_min = sc.pop("dt_min")
    state.ledger = {k.split("/", 1)[1]: v for k, v in sc.items()}
    # arrays the interface keeps aside for speed are rebuilt from the restored state
    iface = scene.model.interface
    if iface.active:
        iface.body_clen = np.zeros(len(iface.body_group))
    return scene
