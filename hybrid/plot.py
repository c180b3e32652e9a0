"""Figures: the generated sample of a case, coloured by group (``hybrid plot``)."""

import numpy as np

from .geometry import min_image

__all__ = ["plot_case", "plot_scene", "periodic_copies"]


def periodic_copies(p, centre_x, period):
    """A polygon moved by whole periods so that ``centre_x`` falls in [0, period), and its
    images one period left and right when it crosses x = period or x = 0.

    Parameters
    ----------
    p : (n, 2) float, µm
    centre_x : float, µm, the x that decides the shift (a centre of mass, a centroid)
    period : float or None, µm

    Returns
    -------
    list of (n, 2) float arrays
    """
    if not period:
        return [p]
    p = p - [period * np.floor(centre_x / period), 0.0]
    out = [p]
    if p[:, 0].max() > period:
        out.append(p - [period, 0.0])
    if p[:, 0].min() < 0.0:
        out.append(p + [period, 0.0])
    return out


def plot_scene(scene, ax=None, title=None):
    """Draw every body of a scene: rigid polygons filled, boundaries of all bodies drawn.

    Parameters
    ----------
    scene : hybrid.scene.Scene
    ax : matplotlib Axes, optional
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PolyCollection

    model, state = scene.model, scene.state
    if ax is None:
        _, ax = plt.subplots(figsize=(10, 5), dpi=150)
    iface = model.interface
    colours = plt.get_cmap("tab10")
    groups = model.group_names
    period = model.case.run["periodic_x"]
    rig = model.component("rigid")
    if rig is not None:
        cs = state.comp[model.components.index(rig)]
        polys, cols = [], []
        for k, v in enumerate(rig.vertices):
            c0 = rig.q0[k, :2]
            th = cs["q"][k, 2]
            R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
            p = (v - c0) @ R.T + cs["q"][k, :2]
            g = model.interface.body_group[rig.body_index[k]]
            for c in periodic_copies(p, cs["q"][k, 0], period):
                polys.append(c)
                cols.append(colours(g % 10))
        ax.add_collection(PolyCollection(polys, facecolors=[(*c[:3], 0.55) for c in cols],
                                         edgecolors=[c for c in cols], linewidths=0.4))
    x = iface.boundary_positions(state.comp)
    if x is not None and len(iface.seg):
        a, b = iface.seg[:, 0], iface.seg[:, 1]
        d = x[b] - x[a]
        d[:, 0] = min_image(d[:, 0], period or 0.0)
        xa = x[a].copy()
        if period:
            xa[:, 0] -= period * np.floor(xa[:, 0] / period)
        lines = np.stack([xa, xa + d], axis=1)
        g = iface.pt_group[a]
        deform = ~iface.pt_rigid[a]
        if np.any(deform):
            ax.add_collection(LineCollection(lines[deform], colors=[colours(k % 10) for k in g[deform]],
                                             linewidths=0.6))
    for k, name in enumerate(groups):
        ax.plot([], [], color=colours(k % 10), lw=6, alpha=0.6, label=name)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    ax.set_aspect("equal")
    ax.autoscale_view()
    if period:
        ax.axvline(0.0, color="k", lw=0.5, ls=":")
        ax.axvline(period, color="k", lw=0.5, ls=":")
        ax.set_xlim(-0.02 * period, 1.02 * period)
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("y (µm)")
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def plot_case(case, out):
    """Build a case's scene (generators included) and save a picture of it.

    Parameters
    ----------
    case : path, dict or Case
    out : str, PNG (or any matplotlib format) path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .case import Case, load_case
    from .scene import build_scene

    if not isinstance(case, Case):
        case = load_case(case)
    scene = build_scene(case)
    n = len(scene.model.body_names)
    ax = plot_scene(scene, title=f"{case.path}: {n} bodies, groups {', '.join(scene.model.group_names)}")
    ax.figure.tight_layout()
    ax.figure.savefig(out)
    plt.close(ax.figure)
    return out
