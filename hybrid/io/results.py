"""HDF5 result files, schema v1 (docs/case-format.md): written frame by frame, crash-safe.

Every dataset exists from the start and grows along its first axis; the file is flushed
after every frame.  It is written in the HDF5 1.8 file format (``libver="v108"``) without
HDF5's file locks: that format keeps no "open for writing" mark in the file, so a run
killed at any moment (even SIGKILL) leaves a file that plain ``h5py.File(path)``, h5dump
and ParaView open, holding every frame up to the last flush, and a reader may follow a
running file (plainly or with ``swmr=True``).  Between frames the writer makes no HDF5
call, so the file on disk is the last flushed one; only a kill during the flush of a
frame itself (milliseconds) can leave that one frame half-written.
"""

import os

import h5py
import numpy as np

from ..units import UNITS_LINE

__all__ = ["ResultWriter", "read_summary", "ENERGY_KEYS"]

ENERGY_KEYS = ("kinetic", "elastic", "contact", "dissipated", "removed", "external_work")
#: per-frame datasets of a rigid body (and their shape after the frame axis), of /wear
RIGID_KEYS = (("position", (2,)), ("velocity", (2,)), ("angle", ()), ("angular_velocity", ()),
              ("force", (2,)))
WEAR_KEYS = ("h_d", "h_w", "Ra", "Rq", "Rsk", "Rku", "ejected")


def _grow(ds, row):
    n = ds.shape[0]
    ds.resize(n + 1, axis=0)
    ds[n] = row


class ResultWriter:
    """Write a run's frames to an HDF5 file.

    Parameters
    ----------
    path : str
    model : hybrid.model.Model
    state : hybrid.state.State
    version : str
    extras : list, optional
        Writers of extension groups (e.g. `hybrid.scaling.ScalingProbe`): ``create(f)`` is
        called when the file is made, ``frame(f, state, reactions)`` at every frame.
    resume : int, optional
        Reopen the existing file of an interrupted run instead, cut every growing dataset
        back to its first ``resume`` frames (those of the checkpoint) and go on from there;
        the root attribute ``case`` takes the resumed case's text.
    """

    def __init__(self, path, model, state, version, extras=(), resume=None):
        self.path = path
        self.model = model
        self.extras = list(extras)
        if resume is not None:
            self._reopen(path, model, version, int(resume))
            return
        f = h5py.File(path, "w", libver="v108", locking=False)
        self.f = f
        case = model.case
        f.attrs["schema_version"] = 1
        f.attrs["hybrid_version"] = version
        f.attrs["units"] = UNITS_LINE
        f.attrs["case"] = case.text
        f.attrs["seed"] = int(case.run["seed"])
        if model.prepack is not None:  # what [prepack] did (extension to v1)
            g = f.create_group("prepack")
            for k, v in model.prepack.items():
                g.attrs[k] = v
        f.create_dataset("time", (0,), maxshape=(None,), dtype="f8", chunks=(256,))
        for k in ENERGY_KEYS:
            f.create_dataset(f"energy/{k}", (0,), maxshape=(None,), dtype="f8", chunks=(256,))
        self.rigid = model.component("rigid")
        self.rigid_ds = []
        if self.rigid is not None:
            for name in self.rigid.body_names:
                g = f.create_group(f"bodies/{name}")
                ds = {}
                for key, shape in RIGID_KEYS:
                    ds[key] = g.create_dataset(key, (0,) + shape, maxshape=(None,) + shape,
                                               dtype="f8", chunks=(64,) + shape)
                self.rigid_ds.append(ds)
        self.node_ds = {}
        fields = case.output["fields"]
        for comp, cs in zip(model.components, state.comp):
            if not comp.deformable:
                continue
            ref = comp.node_reference()
            out = comp.node_output(cs, fields)
            for group, arrs in out.items():
                g = f.require_group(f"nodes/{group}")
                g.create_dataset("reference_position", data=ref[group])
                for key, a in arrs.items():
                    a = np.asarray(a)
                    self.node_ds[(group, key)] = g.create_dataset(
                        key, (0,) + a.shape, maxshape=(None,) + a.shape, dtype=a.dtype,
                        chunks=(1,) + a.shape)
        from .geometry import write_geometry

        write_geometry(f, model)  # cells, node bodies, rigid polygons (extension to v1)
        self.load_ds = []
        for k in range(len(case.loads)):
            self.load_ds.append(f.create_dataset(f"loads/{k}/reaction", (0, 2), maxshape=(None, 2),
                                                 dtype="f8", chunks=(256, 2)))
        self.wear_ds = {}
        if case.wear is not None:
            for key in WEAR_KEYS:
                self.wear_ds[key] = f.create_dataset(f"wear/{key}", (0,), maxshape=(None,),
                                                     dtype="f8", chunks=(256,))
        from ..integrate import LIMIT_TERMS

        g = f.create_group("timestep")
        g.attrs["terms"] = list(LIMIT_TERMS)
        g.attrs["components"] = [c.kind for c in model.components]
        g.create_dataset("dt", (0,), maxshape=(None,), dtype="f8", chunks=(256,))
        g.create_dataset("dt_critical", (0,), maxshape=(None,), dtype="f8", chunks=(256,))
        g.create_dataset("limit", (0, 5), maxshape=(None, 5), dtype="i8", chunks=(256, 5))
        g.create_dataset("estimates", (0, len(LIMIT_TERMS)), maxshape=(None, len(LIMIT_TERMS)),
                         dtype="i8", chunks=(256, len(LIMIT_TERMS)))
        g.create_dataset("bound", (0,), maxshape=(None,), dtype=h5py.string_dtype(), chunks=(256,))
        self.contacts = bool(case.output["contacts"])
        if self.contacts:
            f.create_dataset("contacts/offset", data=np.zeros(1, np.int64), maxshape=(None,), chunks=(256,))
            f.create_dataset("contacts/position", (0, 2), maxshape=(None, 2), dtype="f8", chunks=(4096, 2))
            f.create_dataset("contacts/normal_force", (0,), maxshape=(None,), dtype="f8", chunks=(4096,))
            f.create_dataset("contacts/tangential_force", (0,), maxshape=(None,), dtype="f8", chunks=(4096,))
            f.create_dataset("contacts/bodies", (0, 2), maxshape=(None, 2), dtype="i8", chunks=(4096, 2))
        for e in self.extras:
            e.create(f)
        f.flush()
        self.n_frames = 0

    def _bind(self, f):
        """Dataset handles of an existing file (the layout ``__init__`` creates)."""
        self.rigid = self.model.component("rigid")
        self.rigid_ds = [{key: f[f"bodies/{name}/{key}"] for key, _ in RIGID_KEYS}
                         for name in (self.rigid.body_names if self.rigid is not None else [])]
        self.node_ds = {}
        if "nodes" in f:
            for group, g in f["nodes"].items():
                for key, ds in g.items():
                    if isinstance(ds, h5py.Dataset) and ds.maxshape[0] is None:
                        self.node_ds[(group, key)] = ds
        self.load_ds = [f[f"loads/{k}/reaction"] for k in range(len(self.model.case.loads))]
        self.wear_ds = {key: f[f"wear/{key}"] for key in WEAR_KEYS
                        if self.model.case.wear is not None}
        self.contacts = "contacts" in f

    def _reopen(self, path, model, version, n):
        f = h5py.File(path, "a", libver="v108", locking=False)
        self.f = f
        have = len(f["time"])
        if have < n:
            f.close()
            from ..errors import CaseError

            raise CaseError(f"{have} frames, the checkpoint needs {n}: the result file is not "
                            "the one the checkpoint was written with", path)
        self._bind(f)
        m = int(f["contacts/offset"][n]) if self.contacts else 0
        growing = []
        f.visititems(lambda name, ob: growing.append((name, ob))
                     if isinstance(ob, h5py.Dataset) and ob.maxshape and ob.maxshape[0] is None else None)
        for name, ds in growing:
            if name == "contacts/offset":
                ds.resize(n + 1, axis=0)
            elif name.startswith("contacts/"):
                ds.resize(m, axis=0)
            else:
                ds.resize(n, axis=0)
        if "stats" in f:
            del f["stats"]
        f.attrs["case"] = model.case.text
        f.attrs["hybrid_version"] = version
        f.flush()
        self.n_frames = n

    def frame(self, state, energies, reactions, wear=None):
        """Append one frame.

        Parameters
        ----------
        state : State
        energies : dict of float (ENERGY_KEYS)
        reactions : (n_loads, 2) float, N/m
        wear : dict of float, optional
        """
        f = self.f
        _grow(f["time"], state.t)
        for k in ENERGY_KEYS:
            _grow(f[f"energy/{k}"], energies[k])
        if self.rigid is not None:
            cs = state.comp[self.model.components.index(self.rigid)]
            q, u, fi = cs["q"], cs["u"], cs["f_if"]
            for b, ds in enumerate(self.rigid_ds):
                _grow(ds["position"], q[b, :2])
                _grow(ds["velocity"], u[b, :2])
                _grow(ds["angle"], q[b, 2])
                _grow(ds["angular_velocity"], u[b, 2])
                _grow(ds["force"], fi[b, :2])
        if self.node_ds:
            fields = self.model.case.output["fields"]
            for comp, cs in zip(self.model.components, state.comp):
                if comp.deformable:
                    out = comp.node_output(cs, fields)
                    if "damage" in fields:
                        self._fill_damage(comp, state, out)
                    for group, arrs in out.items():
                        for key, a in arrs.items():
                            _grow(self.node_ds[(group, key)], a)
        for k, ds in enumerate(self.load_ds):
            _grow(ds, reactions[k])
        if wear is not None:
            for key, ds in self.wear_ds.items():
                _grow(ds, wear[key])
        if self.contacts:
            rec = self.model.interface.active_contacts(state.iface)
            off = f["contacts/offset"]
            m0 = int(off[-1])
            m = len(rec["normal_force"])
            for key in ("position", "normal_force", "tangential_force", "bodies"):
                ds = f[f"contacts/{key}"]
                ds.resize(m0 + m, axis=0)
                ds[m0:] = rec[key]
            _grow(off, m0 + m)
        self._timestep(state)
        for e in self.extras:
            e.frame(f, state, reactions)
        self.n_frames += 1
        f.flush()

    def _timestep(self, state):
        """``/timestep``: the step, the smallest critical step since the last frame, what
        bounded it (codes and words) and the count of estimates per term so far."""
        from ..integrate import LIMIT_TERMS, limit_text

        g = self.f["timestep"]
        ts = state.timestep
        lim = ts["frame_limit"] if "frame_limit" in ts else np.full(5, -1, np.int64)
        dtc = float(ts["frame_min"][0]) if "frame_min" in ts else float(state.dt_critical)
        _grow(g["dt"], state.dt)
        _grow(g["dt_critical"], dtc)
        _grow(g["limit"], lim)
        _grow(g["estimates"], ts["counts"] if "counts" in ts else np.zeros(len(LIMIT_TERMS), np.int64))
        _grow(g["bound"], limit_text(self.model, lim))

    def _fill_damage(self, comp, state, out):
        """Node damage from the interface's bonds (the components do not know their bonds)."""
        iface = self.model.interface
        if not iface.active:
            return
        pd = iface.point_damage(state.iface)[comp.point_offset:comp.point_offset + comp.n_boundary]
        for group, d in comp.node_damage(pd).items():
            if group in out and "damage" in out[group]:
                out[group]["damage"] = d

    def close(self, stats):
        """Write ``/stats`` attributes and close the file."""
        g = self.f.require_group("stats")
        for k, v in stats.items():
            g.attrs[k] = v
        self.f.flush()
        self.f.close()


def read_summary(path):
    """Frames, steps, dt, wall time and the energy balance of a result file.

    Returns
    -------
    dict
    """
    from .frames import ResultFileError

    if not os.path.exists(path):
        raise FileNotFoundError(path)
    if not os.path.isfile(path) or not h5py.is_hdf5(path):
        raise ResultFileError(f"{path}: not a result file (not HDF5)")
    with h5py.File(path, "r", swmr=True) as f:
        if "checkpoint_schema" in f.attrs:
            raise ResultFileError(f"{path}: a checkpoint, not a result file (hybrid run CASE -o "
                                  "RESULT.h5 --resume goes on from the checkpoint beside RESULT.h5)")
        if "schema_version" not in f.attrs or "time" not in f:
            raise ResultFileError(f"{path}: not a result file (no schema_version attribute or /time)")
        t = f["time"][:]
        e = {k: f[f"energy/{k}"][:] for k in ENERGY_KEYS}
        stats = dict(f["stats"].attrs) if "stats" in f else {}
        prepack = dict(f["prepack"].attrs) if "prepack" in f else None
        attrs = dict(f.attrs)
        step = None
        if "timestep" in f and len(f["timestep/dt_critical"]) == len(t) and len(t):
            g = f["timestep"]
            dtc = g["dt_critical"][:]
            k = int(np.argmin(dtc))
            bound = g["bound"][k]
            step = {"terms": [str(x) for x in g.attrs["terms"]], "estimates": g["estimates"][-1],
                    "smallest": float(dtc[k]), "at": float(t[k]),
                    "bound": bound.decode() if isinstance(bound, bytes) else str(bound)}
    bal = e["kinetic"] + e["elastic"] + e["contact"] + e["dissipated"] + e["removed"] - e["external_work"]
    scale = max(np.max(np.abs(np.concatenate([v for v in e.values()] + [bal]))) if len(t) else 0.0, 1e-300)
    return {
        "frames": len(t),
        "t_end": float(t[-1]) if len(t) else 0.0,
        "stats": stats,
        "schema_version": int(attrs.get("schema_version", 0)),
        "hybrid_version": str(attrs.get("hybrid_version", "")),
        "energy_last": {k: float(v[-1]) for k, v in e.items()} if len(t) else {},
        "balance_error": float(np.max(np.abs(bal - bal[0])) / scale) if len(t) else 0.0,
        "timestep": step,
        "prepack": prepack,
    }
