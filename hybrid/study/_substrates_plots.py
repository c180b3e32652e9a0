"""Figures of ``hybrid study substrates``: work-precision, stress profiles, damage.

matplotlib (Agg) is imported inside the functions.
"""

__all__ = ["plot_work_precision", "plot_profiles", "plot_damage"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _colors(names):
    plt = _plt()
    cmap = plt.get_cmap("tab10")
    return {n: cmap(i % 10) for i, n in enumerate(names)}


def plot_work_precision(rows, path, checks=()):
    """Stress and damage error against wall time (filled) and CPU time (open), log-log.

    Parameters
    ----------
    rows : list of dict
        The study's rows (``model``, ``label``, ``stress_error``, ``damage_node_error``,
        ``wall_time_s``, ``cpu_time_s``).
    path : str
        PNG to write.
    checks : sequence of dict
        ``what``, ``stress_error``, ``damage_node_error`` of the checks (drawn as
        horizontal lines: the error levels the comparison cannot resolve).
    """
    import math

    from ._substrates_scene import REFERENCE

    plt = _plt()
    col = _colors([r["model"] for r in rows])
    fig, axes = plt.subplots(1, 2, figsize=(13, 6))
    keys = (("stress_error", "stress error under the grain (relative L2 of the sigma_yy profiles)"),
            ("damage_node_error", "damage error: mean |D - D_ref| over the bonded nodes"))
    ref = next((r for r in rows if r["model"] == REFERENCE), None)
    for ax, (key, title) in zip(axes, keys):
        for r in rows:
            e, w, c = r[key], r["wall_time_s"], r["cpu_time_s"]
            if r["model"] == REFERENCE or not (e > 0 and math.isfinite(e)):
                continue
            ax.loglog([w], [e], "o", color=col[r["model"]], ms=8)
            if c > 0:
                ax.loglog([c], [e], "o", mfc="none", color=col[r["model"]], ms=8)
                ax.plot([c, w], [e, e], "-", color=col[r["model"]], lw=0.8, alpha=0.6)
            up = 4 if r["model"] not in {c["check"] for c in checks} else -11
            ax.annotate(r["label"], (w, e), textcoords="offset points", xytext=(6, up), fontsize=8)
        for c, ls in zip(checks, (":", "-.", "--")):
            if c[key] > 0 and math.isfinite(c[key]):
                ax.axhline(c[key], color="0.4", ls=ls, lw=1.0, label=f"{c['what']}: {c[key]:.3g}")
        if checks:
            ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1)
        if ref is not None and ref["wall_time_s"] > 0:
            ax.axvline(ref["wall_time_s"], color="k", ls="--", lw=0.8)
            ax.text(ref["wall_time_s"], 0.02, " wall time of the reference (P2, h/2)", transform=ax.get_xaxis_transform(),
                    fontsize=8, va="bottom", ha="right", rotation=90)
        ax.set_xlabel("run time (s): filled = wall, open = CPU")
        ax.set_ylabel(key.replace("_", " "))
        ax.set_title(title, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("Base models against the reference (FEM P2 at half the spacing)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_profiles(profiles, path):
    """sigma_yy under the grain: lateral profile (x - x_grain) and depth profile.

    Parameters
    ----------
    profiles : dict
        ``{model: stress_profiles(...)}``.
    path : str
    """
    from ._substrates_analysis import BAND, UNDER
    from ._substrates_scene import MODEL_LABELS, REFERENCE

    plt = _plt()
    col = _colors(list(profiles))
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.6, 1]})
    for m, p in profiles.items():
        style = dict(color="k", lw=2.2, zorder=5) if m == REFERENCE else dict(color=col[m], lw=1.2)
        a.plot(p["x"], p["lateral"], "-", label=MODEL_LABELS[m], **style)
        b.plot(p["depth"], p["y"], "-", label=MODEL_LABELS[m], **style)
    a.set_xlabel("x - x_grain (µm), minimum image")
    a.set_ylabel("mean sigma_yy (MPa)")
    a.set_title(f"layer nodes {BAND[0]}-{BAND[1]} µm above the ploughed face", fontsize=9)
    b.set_xlabel("mean sigma_yy (MPa)")
    b.set_ylabel("reference y (µm): 0 ploughed face, 2 the base")
    b.set_title(f"nodes within {UNDER} µm of the grain in x", fontsize=9)
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.axvline(0.0, color="0.6", lw=0.6)
    a.legend(fontsize=8)
    fig.suptitle("Stress under the ploughing grain, averaged over the frames of full-speed sliding",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_damage(damage, path):
    """Histogram of the layer's bonded-node damage after the passes, one bar group per model.

    Parameters
    ----------
    damage : dict
        ``{model: damage_summary(...)}``.
    path : str
    """
    import numpy as np

    from ._substrates_analysis import HIST_BINS
    from ._substrates_scene import MODEL_LABELS

    plt = _plt()
    col = _colors(list(damage))
    mid = [f"{HIST_BINS[i]:.1f}-{HIST_BINS[i + 1]:.1f}" for i in range(2, 10)]
    labels = ["0", "<0.1"] + mid + ["0.9-1", "1"]
    labels = labels[:len(HIST_BINS) - 1]
    n = len(damage)
    w = 0.8 / max(n, 1)
    fig, ax = plt.subplots(figsize=(12, 4.8))
    x = np.arange(len(HIST_BINS) - 1)
    for i, (m, d) in enumerate(damage.items()):
        frac = d["hist"] / max(d["hist"].sum(), 1)
        ax.bar(x + (i - 0.5 * (n - 1)) * w, frac, w, color=col[m],
               label=f"{MODEL_LABELS[m]} (mean D {d['mean_D']:.3f})")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, fontsize=8)
    ax.set_xlabel("damage D of a bonded node of the layer (bins; '0': D < 1e-3, '1': broken)")
    ax.set_ylabel("fraction of the bonded nodes")
    ax.set_title("Damage of the layer after the passes", fontsize=11)
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
