"""Figures of ``hybrid study coupled-error``: error against run time, and the levels.

matplotlib (Agg) is imported inside the functions.
"""

__all__ = ["plot_error", "plot_levels"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


_MARKERS = "osD^v<>p*h"


def plot_error(rows, scatter, ref, cfg, path):
    """RMS error of h_w and h_d against wall time (filled) and CPU time (open), log-log.

    One colour per node spacing, one marker per dt_safety; the seed scatter (pairwise RMS
    differences between samples at the seed point) is the grey band.

    Parameters
    ----------
    rows : list of dict
        The study's rows.
    scatter : dict
        ``h_w``, ``h_d``: pairwise scatter arrays.
    ref : str
        The reference point's name.
    cfg : dict
        The configuration (window).
    path : str
    """
    import math

    import numpy as np

    plt = _plt()
    disc = [r for r in rows if r["kind"] == "discretisation"]
    hs = sorted({r["node_spacing"] for r in disc}, reverse=True)
    ss = sorted({r["dt_safety"] for r in disc}, reverse=True)
    cmap = plt.get_cmap("viridis")
    col = {h: cmap(i / max(len(hs) - 1, 1) * 0.85) for i, h in enumerate(hs)}
    mk = {s: _MARKERS[i % len(_MARKERS)] for i, s in enumerate(ss)}
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    refrow = next((r for r in rows if r["name"] == ref), None)
    for ax, key in zip(axes, ("h_w", "h_d")):
        e = scatter[key]
        e = e[np.isfinite(e)] if len(e) else e
        if len(e):
            ax.axhspan(max(e.min(), 1e-6), max(e.max(), 1e-6), color="0.85", zorder=0,
                       label=f"seed scatter ({len(e)} pairs of {len(scatter['points'])} samples)")
            ax.axhline(e.mean(), color="0.55", lw=1, ls=":", zorder=1)
        for r in rows:
            v = r[f"rms_{key}"]
            if r["name"] == ref or not (v > 0 and math.isfinite(v)):
                continue
            if r["kind"] == "seed":
                ax.loglog([r["wall_time_s"]], [v], "x", color="0.4", ms=7)
                continue
            c, m = col[r["node_spacing"]], mk[r["dt_safety"]]
            ax.loglog([r["wall_time_s"]], [v], m, color=c, ms=8)
            if r["cpu_time_s"] > 0:
                ax.loglog([r["cpu_time_s"]], [v], m, mfc="none", color=c, ms=8)
                ax.plot([r["cpu_time_s"], r["wall_time_s"]], [v, v], "-", color=c, lw=0.8, alpha=0.6)
            ax.annotate(f"h {r['node_spacing']:g}, s {r['dt_safety']:g}", (r["wall_time_s"], v),
                        textcoords="offset points", xytext=(6, 4), fontsize=8)
        if refrow is not None and refrow["wall_time_s"] > 0:
            ax.axvline(refrow["wall_time_s"], color="k", ls="--", lw=0.8)
            ax.text(refrow["wall_time_s"], 0.03, f" reference\n {ref}", fontsize=8,
                    transform=ax.get_xaxis_transform())
        ax.set_xlabel("run time (s): filled = wall, open = CPU")
        ax.set_ylabel(f"RMS error of {key} / h_m over t in [{cfg['window'][0]}, {cfg['window'][1]}] µs")
        ax.set_title(f"{key}: h = node spacing (µm), s = dt_safety; x = other seeds", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if len(e):
            ax.legend(fontsize=8, loc="best")
    fig.suptitle("Wear demo cut: error of the wear levels against run time", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_levels(levels, rows, ref, cfg, path):
    """h_w(t) and h_d(t) of every point (seeds grey, the reference black).

    Parameters
    ----------
    levels : dict
        ``{name: (t, h_w, h_d)}``.
    rows : list of dict
    ref : str
    cfg : dict
    path : str
    """
    plt = _plt()
    disc = [r for r in rows if r["kind"] == "discretisation"]
    hs = sorted({r["node_spacing"] for r in disc}, reverse=True)
    cmap = plt.get_cmap("viridis")
    col = {h: cmap(i / max(len(hs) - 1, 1) * 0.85) for i, h in enumerate(hs)}
    safeties = sorted({r["dt_safety"] for r in disc}, reverse=True)
    styles = ("-", "--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 3)))
    ls = {s: styles[i % len(styles)] for i, s in enumerate(safeties)}
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), sharex=True)
    for ax, j, key in ((axes[0], 1, "h_w"), (axes[1], 2, "h_d")):
        for r in rows:
            if r["name"] not in levels:
                continue
            lv = levels[r["name"]]
            if r["name"] == ref:
                ax.plot(lv[0], lv[j], "k-", lw=2.2, label=f"{r['name']} (reference)", zorder=5)
            elif r["kind"] == "seed":
                ax.plot(lv[0], lv[j], "-", color="0.6", lw=1.2, label=f"{r['name']} (other sample)")
            else:
                ax.plot(lv[0], lv[j], ls[r["dt_safety"]], color=col[r["node_spacing"]], lw=1.3,
                        label=r["name"])
        ax.axvspan(*cfg["window"], color="0.95", zorder=0)
        ax.set_xlabel("t (µs); shaded: the window of the error")
        ax.set_ylabel(f"{key} (µm)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Wear and damage levels of every point", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
