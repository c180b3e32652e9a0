"""ParaView export of a result file: one XDMF time series (``hybrid export``).

meshio's ``TimeSeriesWriter`` writes one mesh (points and cells) and, per frame, point and
cell fields on it; the topology is fixed across frames.  So the export is one mesh holding
every deformable group and every rigid body (see docs/postprocessing.md):

- points: the reference configuration (rigid bodies: their polygons at frame 0); the point
  field ``displacement`` carries each point to its position in the frame (ParaView: *Warp
  By Vector* with ``displacement``).  A body whose mean x leaves [0, L) of a periodic case
  is moved back by whole periods, so the scene stays in the cell; a rigid body spanning
  the period (a workpiece) keeps its x of frame 0 (its slide shows in ``velocity``);
- cells: linear triangles and quads (P2 elements as four triangles each); rigid polygons
  as triangles (meshio's XDMF writer knows no polygon cell), every cell of a periodic
  body's seam whole (its nodes on the far side duplicated);
- point fields: every node field of the file (``displacement``, ``velocity``,
  ``von_mises``, ``damage``, ...; 2-vectors as 3-vectors with z = 0), NaN where a part has
  none (rigid bodies: everything but ``velocity``), and ``active``;
- cell fields: ``active`` (1, 0 from the frame a grain is ejected: ParaView's *Threshold*
  on ``active`` >= 0.5 drops ejected grains), ``group`` (index into the sorted deformable
  groups, then one per rigid group) and ``body`` (every body numbered through the groups).
"""

import os

import h5py
import numpy as np

from .cells import unwrap_cells
from .frames import body_wrap, open_result, ResultFileError
from ..rigid.geometry import triangulate_polygon

__all__ = ["export_xdmf", "default_output"]


def default_output(result_path):
    """``run.h5`` -> ``run.xdmf`` (its data goes to ``run.xdmf.h5``)."""
    return os.path.splitext(os.fspath(result_path))[0] + ".xdmf"


def _writer(xdmf_path, h5_path):
    import meshio

    class Writer(meshio.xdmf.TimeSeriesWriter):
        """meshio's writer with its HDF5 data at a path of our choice (meshio 5.3 writes
        ``<stem>.h5`` into the current directory, which would be the result file itself)."""

        def __enter__(self):
            self.h5_filename = h5_path
            self.h5_file = h5py.File(h5_path, "w")
            return self

    return Writer(xdmf_path)


def _seam_points(X, cells, period):
    """Whole cells across a periodic seam: extra points for the corners on the far side.

    Returns
    -------
    src : (P,) int64, the node of each point (nodes first, then the extra points)
    shift : (P,) float, µm, x shift of each point
    cells : (C, k) int64, in point indices
    """
    n = len(X)
    if not period or not len(cells):
        return np.arange(n), np.zeros(n), cells
    px = unwrap_cells(X, cells, period)[..., 0]
    px += -period * np.floor(px.min(axis=1, keepdims=True) / period)  # seam cells stick out right
    s = np.rint((px - X[cells, 0]) / period).astype(np.int64).ravel()
    far = s != 0
    if not np.any(far):
        return np.arange(n), np.zeros(n), cells
    flat = cells.ravel()
    extra, inv = np.unique(np.column_stack([flat[far], s[far]]), axis=0, return_inverse=True)
    out = flat.copy()
    out[far] = n + inv.ravel()
    return (np.concatenate([np.arange(n), extra[:, 0]]),
            np.concatenate([np.zeros(n), extra[:, 1] * period]), out.reshape(cells.shape))


def _as_point_field(a):
    """{name suffix: (P,) or (P, 3) float64} of a node field ``a (P, ...)``."""
    a = np.asarray(a, np.float64)
    if a.ndim == 1:
        return {"": a}
    a = a.reshape(len(a), -1)
    if a.shape[1] == 1:
        return {"": a[:, 0]}
    if a.shape[1] == 2:
        return {"": np.column_stack([a, np.zeros(len(a))])}
    if a.shape[1] == 3:
        return {"": a}
    return {f"_{c}": a[:, c] for c in range(a.shape[1])}


def _mesh(res):
    """The fixed mesh: points (P, 2) µm, cell blocks, and one record per part (group or
    rigid body) saying where its points and cells are."""
    L = res.period
    parts, points, blocks = [], [], {"triangle": [], "quad": []}
    n_pts = body_id = 0
    groups = [g for g in res.groups if res.group(g) is not None]
    rigid_groups = sorted({res.rigid_vertices(b)[1] for b in res.rigid_drawn} - set(groups))
    group_index = {g: i for i, g in enumerate(groups + rigid_groups)}
    for g in groups:
        geo = res.group(g, keep_quads=True)
        src, shift, cells = _seam_points(geo["X"], geo["cells"], L)
        x0 = geo["X"][src] + np.column_stack([shift, np.zeros(len(src))])
        blk = blocks[geo["cell_type"]]
        parts.append({"kind": "group", "name": g, "src": src, "shift": shift, "x0": x0,
                      "block": geo["cell_type"], "rows": (len(blk), len(blk) + len(cells)),
                      "offset": n_pts, "cell_nodes": src[cells], "group": group_index[g],
                      "cell_body": body_id + geo["body"][src[cells[:, 0]]]})
        blk.extend(cells + n_pts)
        points.append(x0)
        n_pts += len(src)
        body_id += len(geo["body_names"])
    for b in res.rigid_drawn:
        v, grp = res.rigid_vertices(b)
        t = triangulate_polygon(v)
        x0 = _rigid_world(res, b, 0)[0]
        blk = blocks["triangle"]
        parts.append({"kind": "rigid", "name": b, "x0": x0, "block": "triangle",
                      "rows": (len(blk), len(blk) + len(t)), "offset": n_pts,
                      "group": group_index[grp], "cell_body": np.full(len(t), body_id)})
        blk.extend(t + n_pts)
        points.append(x0)
        n_pts += len(v)
        body_id += 1
    blocks = [(k, np.asarray(c, np.int64)) for k, c in blocks.items() if len(c)]
    return (np.vstack(points) if points else np.zeros((0, 2))), blocks, parts, list(group_index)


def _rigid_world(res, name, k):
    """A rigid polygon at frame k, moved by whole periods so its centre is in [0, L); a
    body spanning the period (a workpiece) keeps its x of frame 0, so it stays over the
    cell (its slide is in its ``velocity``)."""
    x, vel = res.rigid_frame(name, k)
    L = res.period
    if L:
        px = res.f[f"bodies/{name}/position"]
        if np.ptp(x[:, 0]) >= L * (1.0 - 1e-9):
            x = x + [px[0, 0] - px[k, 0], 0.0]
        else:
            x = x + [-L * np.floor(px[k, 0] / L), 0.0]
    return x, vel


def _layout(res):
    """{field: trailing shape} of every node field in the file, plus the rigid velocity."""
    out = {"velocity": (2,)}
    for g in res.groups:
        for key in res.fields(g):
            out.setdefault(key, res.f[f"nodes/{g}/{key}"].shape[2:])
    out.pop("displacement", None)
    return out


def _cell_field(blocks, parts, values, dtype):
    """One array per cell block from one array per part (``values[i]`` for ``parts[i]``)."""
    out = {k: np.zeros(len(c), dtype) for k, c in blocks}
    for p, v in zip(parts, values):
        out[p["block"]][p["rows"][0]:p["rows"][1]] = v
    return [out[k] for k, _ in blocks]


def _frame(res, k, P, blocks, parts, layout):
    """Point and cell data of frame k."""
    n = len(P)
    pdata = {"displacement": np.zeros((n, 3)), "active": np.ones(n)}
    for key, shape in layout.items():
        for s, a in _as_point_field(np.full((n,) + shape, np.nan)).items():
            pdata[key + s] = a
    active = []
    for p in parts:
        o = p["offset"]
        if p["kind"] == "group":
            geo = res.group(p["name"], keep_quads=True)
            x, fields, act = res.group_frame(p["name"], k)
            x = x + np.column_stack([body_wrap(x[:, 0], geo["body"], res.period), np.zeros(len(x))])
            xs = x[p["src"]] + np.column_stack([p["shift"], np.zeros(len(p["src"]))])
            m = len(xs)
            for key, a in fields.items():
                if key != "displacement":
                    for s, v in _as_point_field(a[p["src"]]).items():
                        pdata[key + s][o:o + m] = v
            pdata["active"][o:o + m] = act[p["src"]]
            active.append(np.all(act[p["cell_nodes"]], axis=1))
        else:
            xs, vel = _rigid_world(res, p["name"], k)
            m = len(xs)
            pdata["velocity"][o:o + m, :2] = vel
            active.append(True)
        pdata["displacement"][o:o + m, :2] = xs - p["x0"]
    cdata = {"active": _cell_field(blocks, parts, active, np.float64),
             "group": _cell_field(blocks, parts, [p["group"] for p in parts], np.int32),
             "body": _cell_field(blocks, parts, [p["cell_body"] for p in parts], np.int32)}
    return pdata, cdata


def export_xdmf(result_path, out=None, every=1, log=print):
    """Write the XDMF time series of a result file.

    Parameters
    ----------
    result_path : str
    out : str, optional
        The ``.xdmf`` file (default: beside the result, see `default_output`); its data goes
        to ``out + ".h5"``.
    every : int
        Export every k-th frame (the last frame always).
    log : callable
        Receives one line per note (what is missing) and a last line (what was written).

    Returns
    -------
    dict with ``xdmf``, ``h5`` (paths), ``points``, ``cells``, ``frames`` (ints) and
    ``groups`` (the names the cell field ``group`` indexes)
    """
    out = os.fspath(out) if out is not None else default_output(result_path)
    h5_out = out + ".h5"
    folder = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(folder):
        raise FileNotFoundError(folder)
    with open_result(result_path) as res:
        for p in (out, h5_out):
            if os.path.exists(p) and os.path.samefile(p, result_path):
                raise ResultFileError(f"{p}: the export would overwrite its own result file")
        for note in res.notes:
            log(f"note: {note}")
        P, blocks, parts, groups = _mesh(res)
        if not parts:
            raise ResultFileError(f"{res.path}: nothing to export (no cells, no rigid polygons: "
                                  "a file older than the geometry extension)")
        layout = _layout(res)
        frames = list(range(0, res.n_frames, max(1, int(every))))
        if frames[-1] != res.n_frames - 1:
            frames.append(res.n_frames - 1)
        with _writer(out, h5_out) as w:
            w.write_points_cells(np.column_stack([P, np.zeros(len(P))]), blocks)
            for k in frames:
                pdata, cdata = _frame(res, k, P, blocks, parts, layout)
                w.write_data(float(res.time[k]), point_data=pdata, cell_data=cdata)
    n_cells = sum(len(c) for _, c in blocks)
    log(f"{out}: {len(P)} points, {n_cells} cells, {len(frames)} frames (data in {h5_out}); "
        f"cell field group: " + ", ".join(f"{i} {g}" for i, g in enumerate(groups)))
    return {"xdmf": out, "h5": h5_out, "points": len(P), "cells": n_cells, "frames": len(frames),
            "groups": groups}
