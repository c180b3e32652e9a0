"""Read a result file frame by frame: the scene's geometry and fields (export, figures).

:func:`open_result` checks that a path is a result file and returns a :class:`Result`;
``Result.group(name)`` gives a deformable group's cells and ``Result.group_frame(name, k)``
its node positions and fields at frame k; ``Result.rigid_frame(k)`` the rigid polygons in
the world frame.  Files written before the geometry extension (no ``cells``, no
``vertices``) are read too: what is missing is listed in ``Result.notes``.
"""

import os
import tomllib

import h5py
import numpy as np

from .cells import linear_cells, unwrap_cells

__all__ = ["open_result", "Result", "ResultFileError", "body_wrap", "NODE_META", "NODE_STATIC"]

#: datasets of /nodes/<group> written once (not per frame)
NODE_STATIC = ("reference_position", "cells", "body", "body_names")
#: datasets of /nodes/<group> that are not node fields
NODE_META = NODE_STATIC + ("active",)


class ResultFileError(ValueError):
    """The path is not a result file (not HDF5, or no ``schema_version`` and ``/time``), or
    what is asked of it does not exist in it (a time outside the run)."""


def open_result(path):
    """Open a result file for reading (SWMR: a running file can be read).

    Raises
    ------
    FileNotFoundError
        No such file.
    ResultFileError
        Not a result file.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(path)
    if not os.path.isfile(path) or not h5py.is_hdf5(path):
        raise ResultFileError(f"{path}: not a result file (not HDF5)")
    f = h5py.File(path, "r", swmr=True)
    if "schema_version" not in f.attrs or "time" not in f:
        f.close()
        raise ResultFileError(f"{path}: not a result file (no schema_version attribute or /time)")
    return Result(path, f)


def body_wrap(x, body, period):
    """x shift (whole periods) of every node that puts its body's mean x into [0, period).

    Parameters
    ----------
    x : (N,) float, µm, node x
    body : (N,) int64, the body of each node
    period : float or None, µm

    Returns
    -------
    (N,) float, µm (zeros when not periodic)
    """
    if not period or not len(x):
        return np.zeros(len(x))
    n = np.bincount(body)
    cx = np.bincount(body, weights=x) / np.maximum(n, 1)
    return (-period * np.floor(cx / period))[body]


def _rotation(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


class Result:
    """An open result file (see :func:`open_result`); use as a context manager.

    Attributes
    ----------
    path : str
    time : (F,) float, µs (frames every dataset already holds)
    period : float or None, µm (``periodic_x`` of the case)
    groups : list of str, deformable groups (``/nodes``)
    rigid : list of str, rigid bodies (``/bodies``)
    notes : list of str, one line per thing missing from the file
    """

    def __init__(self, path, f):
        self.path = path
        self.f = f
        self.notes = []
        self.period = None
        try:
            run = tomllib.loads(str(f.attrs.get("case", ""))).get("run", {})
            self.period = float(run["periodic_x"]) if run.get("periodic_x") else None
        except (tomllib.TOMLDecodeError, TypeError, ValueError):
            self.notes.append("the case text does not parse: x is taken as not periodic")
        self.groups = sorted(f["nodes"]) if "nodes" in f else []
        self.rigid = list(f["bodies"]) if "bodies" in f else []
        n = [f["time"].shape[0]]
        for g in self.groups:
            n += [d.shape[0] for k, d in f[f"nodes/{g}"].items() if k not in NODE_STATIC]
        for b in self.rigid:
            n += [f[f"bodies/{b}/{k}"].shape[0] for k in ("position", "angle", "velocity",
                                                        "angular_velocity") if k in f[f"bodies/{b}"]]
        self.n_frames = int(min(n))
        self.time = f["time"][: self.n_frames]
        self._groups = {}
        for g in self.groups:
            if "cells" not in f[f"nodes/{g}"]:
                self.notes.append(f"/nodes/{g}/cells missing (file older than the geometry extension): {g} not drawn")
            elif "displacement" not in f[f"nodes/{g}"]:
                self.notes.append(f"/nodes/{g}/displacement not saved: {g} is shown in its reference configuration")
        missing = [b for b in self.rigid if "vertices" not in f[f"bodies/{b}"]]
        if missing:
            self.notes.append(f"/bodies/<name>/vertices missing for {len(missing)} rigid bodies: not drawn")
        self.rigid_drawn = [b for b in self.rigid if b not in missing]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.f.close()

    def has(self, name):
        """True when the dataset ``name`` exists."""
        return name in self.f

    def fields(self, group):
        """Names of the per-frame node fields saved for a group (``active`` aside)."""
        return [k for k in self.f[f"nodes/{group}"] if k not in NODE_META]

    def group(self, name, keep_quads=False):
        """A deformable group's static geometry, or None when it has no cells.

        Returns
        -------
        dict with ``X`` (N, 2) reference positions µm, ``cells`` (C, 3 or 4) linear cells
        (``cell_type`` "triangle" or "quad"), ``parent`` (C,) the saved cell of each,
        ``body`` (N,) int64, ``body_names`` list of str.
        """
        key = (name, keep_quads)
        if key in self._groups:
            return self._groups[key]
        g = self.f[f"nodes/{name}"]
        if "cells" not in g:
            return None
        ct, cells, parent = linear_cells(str(g["cells"].attrs["cell_type"]), g["cells"][:], keep_quads)
        X = g["reference_position"][:]
        body = g["body"][:] if "body" in g else np.zeros(len(X), np.int64)
        names = list(g["body_names"].asstr()[:]) if "body_names" in g else [name]
        out = {"X": X, "cells": cells, "cell_type": ct, "parent": parent, "body": body,
               "body_names": names}
        self._groups[key] = out
        return out

    def group_frame(self, name, k):
        """Node positions (N, 2) µm, fields {name: (N, ...)} and ``active`` (N,) bool at frame k."""
        g = self.f[f"nodes/{name}"]
        X = g["reference_position"][:]
        x = X + g["displacement"][k] if "displacement" in g else X.copy()
        fields = {key: g[key][k] for key in self.fields(name)}
        active = g["active"][k].astype(bool) if "active" in g else np.ones(len(X), bool)
        return x, fields, active

    def rigid_vertices(self, name):
        """A rigid body's polygon in its body frame, (V, 2) µm, and its group."""
        ds = self.f[f"bodies/{name}/vertices"]
        return ds[:], str(ds.attrs.get("group", ""))

    def rigid_frame(self, name, k):
        """World polygon (V, 2) µm, and the velocity (V, 2) m/s of its vertices, at frame k."""
        b = self.f[f"bodies/{name}"]
        v, _ = self.rigid_vertices(name)
        r = v @ _rotation(float(b["angle"][k])).T
        x = r + b["position"][k]
        w = float(b["angular_velocity"][k])
        vel = b["velocity"][k] + w * np.column_stack([-r[:, 1], r[:, 0]])
        return x, vel

    def unwrap(self, x, cells):
        """Corner positions (C, k, 2) of cells, minimum-imaged in x (see `unwrap_cells`)."""
        return unwrap_cells(x, cells, self.period)

    def frame_index(self, t):
        """Index of the frame nearest to time t (µs)."""
        return int(np.argmin(np.abs(self.time - t)))
