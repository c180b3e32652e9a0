"""Pictures of the scene at chosen frames, deformable cells coloured by a node field.

Deformable cells are filled by the nodal field (linear triangles, Gouraud shading; P2
elements as four triangles, quads as two) and every body is outlined; rigid bodies are grey polygons; grains ejected
by that frame (a node of theirs not ``active``) are left out.  With a periodic case every
body is moved by whole periods into [0, L) and the parts that stick out are drawn again
one period over, so the picture is the periodic cell.
"""

import numpy as np

from ..io.frames import body_wrap
from ..plot import periodic_copies

__all__ = ["draw_frame", "plot_snapshots", "write_movie", "field_range", "FIELD_LABELS"]

#: node field -> (colour bar label, colour map)
FIELD_LABELS = {"damage": ("damage D (-)", "inferno_r"),
                "von_mises": ("von Mises stress (MPa)", "viridis")}


def _cells_at(res, group, k, field):
    """Corner positions (C, 3, 2) and corner values (C, 3) of the active cells of a group."""
    geo = res.group(group)
    x, fields, active = res.group_frame(group, k)
    x = x + np.column_stack([body_wrap(x[:, 0], geo["body"], res.period), np.zeros(len(x))])
    cells = geo["cells"][np.all(active[geo["cells"]], axis=1)]
    p = res.unwrap(x, cells)
    v = fields[field][cells] if field in fields else np.full(cells.shape, np.nan)
    L = res.period
    if L and len(p):  # periodic: every cell into [0, L), and its image where it sticks out
        p[..., 0] -= L * np.floor(p[..., 0].mean(axis=1, keepdims=True) / L)
        right = p[..., 0].max(axis=1) > L
        left = p[..., 0].min(axis=1) < 0
        p = np.concatenate([p, p[right] - [L, 0.0], p[left] + [L, 0.0]])
        v = np.concatenate([v, v[right], v[left]])
    return p, v


def _outline(res, group, k):
    """Boundary edges (E, 2, 2) µm of a group's active bodies at frame k (wrapped as the cells)."""
    geo = res.group(group)
    if "edges" not in geo:  # edges of one cell only: body outlines (a periodic seam is inside)
        e = np.sort(geo["cells"][:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
        u, n = np.unique(e, axis=0, return_counts=True)
        geo["edges"] = u[n == 1]
    x, _, active = res.group_frame(group, k)
    x = x + np.column_stack([body_wrap(x[:, 0], geo["body"], res.period), np.zeros(len(x))])
    e = geo["edges"][np.all(active[geo["edges"]], axis=1)]
    p = res.unwrap(x, e)
    L = res.period
    if L and len(p):
        p[..., 0] -= L * np.floor(p[..., 0].mean(axis=1, keepdims=True) / L)
        p = np.concatenate([p, p[p[..., 0].max(axis=1) > L] - [L, 0.0], p[p[..., 0].min(axis=1) < 0] + [L, 0.0]])
    return p


def field_range(res, frames, field):
    """(vmin, vmax) of a node field over the given frames (von Mises: 0 to its 99.5th
    percentile, so one hot spot does not wash out the picture; damage: 0 to 1)."""
    if field == "damage":
        return 0.0, 1.0
    vals = [res.group_frame(g, k)[1][field] for g in res.groups if field in res.fields(g)
            for k in frames]
    vals = np.concatenate([np.ravel(v) for v in vals]) if vals else np.zeros(1)
    vals = vals[np.isfinite(vals)]
    hi = float(np.percentile(vals, 99.5)) if len(vals) else 1.0
    return 0.0, hi if hi > 0 else 1.0


def draw_frame(ax, res, k, field, vmin, vmax):
    """Draw frame k of a result file on ``ax``; returns the mappable of the field (or None)."""
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.tri import Triangulation

    cmap = FIELD_LABELS.get(field, (field, "viridis"))[1]
    mappable = None
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for g in res.groups:
        if res.group(g) is None or field not in res.fields(g):
            continue
        p, v = _cells_at(res, g, k, field)
        if not len(p):
            continue
        tri = Triangulation(p[..., 0].ravel(), p[..., 1].ravel(), np.arange(p.shape[0] * 3).reshape(-1, 3))
        mappable = ax.tripcolor(tri, v.ravel(), shading="gouraud", cmap=cmap, vmin=vmin, vmax=vmax,
                                rasterized=True)
        lo, hi = np.minimum(lo, p.reshape(-1, 2).min(axis=0)), np.maximum(hi, p.reshape(-1, 2).max(axis=0))
        ax.add_collection(LineCollection(_outline(res, g, k), colors="0.3", linewidths=0.4))
    polys = []
    for b in res.rigid_drawn:
        x, _ = res.rigid_frame(b, k)
        for c in periodic_copies(x, float(res.f[f"bodies/{b}/position"][k, 0]), res.period):
            polys.append(c)
            lo, hi = np.minimum(lo, c.min(axis=0)), np.maximum(hi, c.max(axis=0))
    if polys:
        ax.add_collection(PolyCollection(polys, facecolors="0.72", edgecolors="0.35", linewidths=0.3))
    ax.set_aspect("equal")
    if np.all(np.isfinite(lo)):
        pad = 0.02 * float(np.max(hi - lo))
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
    if res.period:
        ax.set_xlim(0.0, res.period)
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("y (µm)")
    ax.set_title(f"t = {res.time[k]:.4g} µs", fontsize=9)
    return mappable


def plot_snapshots(plt, res, frames, field, out):
    """One panel per frame (one column, or two for a tall scene), a shared colour bar."""
    vmin, vmax = field_range(res, frames, field)
    n = len(frames)
    aspect = _aspect(res)
    ncols = 1 if aspect < 0.45 or n == 1 else 2
    nrows = int(np.ceil(n / ncols))
    w = 8.0 if ncols == 2 else 7.0
    fig, axes = plt.subplots(nrows, ncols, figsize=(w, 0.9 + nrows * (0.8 * w / ncols) * aspect + 0.35 * nrows),
                             dpi=140, squeeze=False, sharex=True, sharey=True, layout="constrained")
    mappable = None
    for ax, k in zip(axes.ravel(), frames):
        m = draw_frame(ax, res, k, field, vmin, vmax)
        mappable = mappable or m
    for i, ax in enumerate(axes.ravel()):
        if i >= n:
            ax.set_visible(False)
            continue
        if i % ncols:
            ax.set_ylabel("")
        if i < n - ncols:
            ax.set_xlabel("")
    label = FIELD_LABELS.get(field, (field, None))[0]
    if mappable is not None:
        fig.colorbar(mappable, ax=axes.ravel().tolist(), label=label, shrink=min(1.0, 0.5 + 0.25 * nrows))
    fig.suptitle(f"{label.split(' (')[0]} in the deformable bodies; rigid bodies grey, ejected grains "
                 "omitted", fontsize=9.5)
    fig.savefig(out)
    plt.close(fig)


def _aspect(res):
    """Height / width of the scene at frame 0 (for the figure layout)."""
    fig_lo, fig_hi = np.full(2, np.inf), np.full(2, -np.inf)
    for g in res.groups:
        geo = res.group(g)
        if geo is not None and len(geo["X"]):
            fig_lo, fig_hi = np.minimum(fig_lo, geo["X"].min(axis=0)), np.maximum(fig_hi, geo["X"].max(axis=0))
    for b in res.rigid_drawn:
        x, _ = res.rigid_frame(b, 0)
        fig_lo, fig_hi = np.minimum(fig_lo, x.min(axis=0)), np.maximum(fig_hi, x.max(axis=0))
    if not np.all(np.isfinite(fig_lo)):
        return 0.5
    width = res.period or float(fig_hi[0] - fig_lo[0])
    return float(np.clip((fig_hi[1] - fig_lo[1]) / max(width, 1e-12), 0.1, 3.0))


def write_movie(plt, res, frames, field, out, fps=8):
    """An animated GIF of ``field`` over the frames (matplotlib's PillowWriter)."""
    from matplotlib.animation import PillowWriter

    vmin, vmax = field_range(res, frames, field)
    aspect = _aspect(res)
    fig, ax = plt.subplots(figsize=(7.0, 1.0 + 5.0 * aspect), dpi=90, layout="constrained")
    m = draw_frame(ax, res, frames[0], field, vmin, vmax)
    label = FIELD_LABELS.get(field, (field, None))[0]
    if m is not None:
        fig.colorbar(m, ax=ax, label=label, shrink=0.85)
    fig.suptitle(f"{label.split(' (')[0]}; rigid bodies grey, ejected grains omitted", fontsize=9)
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, out, dpi=90):
        for k in frames:
            ax.clear()
            draw_frame(ax, res, k, field, vmin, vmax)
            writer.grab_frame()
    plt.close(fig)
