"""Figures of ``hybrid study stability``: the axes, every point, the bisection (PNG)."""

import math
import os

import numpy as np

__all__ = ["plot_all", "plot_axes", "plot_points", "plot_bisection"]

_PASS = dict(marker="o", color="tab:green", ls="none", ms=7)
_FAIL = dict(marker="X", color="tab:red", ls="none", ms=9)


def _num(v):
    try:
        v = float(v)
    except (TypeError, ValueError):
        return math.nan
    return v


def _floor(v, lo):
    """A value for a log axis: non-positive values at the floor."""
    v = _num(v)
    return max(v, lo) if v == v else math.nan


def plot_all(folder, grid, bisection, runs, energy_tol, penetration_tol):
    """Every figure of the study into ``folder``; returns their paths."""
    paths = [plot_axes(os.path.join(folder, "axes.png"), grid, energy_tol, penetration_tol),
             plot_points(os.path.join(folder, "points.png"), grid, energy_tol, penetration_tol)]
    if runs:
        paths.append(plot_bisection(os.path.join(folder, "bisection.png"), bisection, runs, energy_tol))
    return paths


def _tick(v):
    """1e5 and 2.11e5 rather than 100000 and 211000; 0.05, 3.4 and 2110 as they are."""
    s = f"{v:.3g}" if v >= 1e4 else f"{v:g}"
    return s.replace("e+0", "e").replace("e+", "e")


def _value_ticks(ax, xs):
    """Ticks at the swept values, labelled plainly (no minor labels on a short log axis)."""
    from matplotlib.ticker import NullFormatter

    ax.set_xticks(sorted(set(xs)))
    ax.set_xticklabels([_tick(v) for v in sorted(set(xs))], fontsize=8)
    ax.xaxis.set_minor_formatter(NullFormatter())


def _x_span(ax, xs):
    """A log x axis over the swept values and a margin, set before anything is drawn: when
    every run failed only the base point's vertical line is, and autoscaling would make a
    zero-width axis of it."""
    ax.set_xscale("log")
    ax.set_xlim(min(xs) / 1.5, max(xs) * 1.5)


def _axis_rows(grid, key):
    """Rows of the base point and of the sweep of ``key``, sorted by its value."""
    rows = [r for r in grid if r["role"] in ("base", f"axis:{key}")]
    return sorted(rows, key=lambda r: r[key])


def plot_axes(path, grid, energy_tol, penetration_tol):
    """Energy error, penetration / h and the step against each swept axis, pass / fail marked.

    One column per axis (the others at the base point), three rows: the energy balance
    error, the largest penetration over the node spacing, and the mean step with the
    smallest critical-step estimate (µs).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ._stability_grid import BASE, LABELS, UNITS

    keys = [k for k in BASE if any(r["role"] == f"axis:{k}" for r in grid)]
    # a log axis needs a positive value: a grid whose every run failed before its first
    # frame has no step to show (the row says so instead of failing the figure)
    steps = any(_num(r[c]) > 0.0 for r in grid for c in ("dt_mean_us", "dt_critical_us"))
    fig, axs = plt.subplots(3, len(keys), figsize=(3.1 * len(keys), 8.2), squeeze=False, sharey="row")
    for j, key in enumerate(keys):
        rows = _axis_rows(grid, key)
        xs = [r[key] for r in rows]
        for i, (col, lo, tol) in enumerate((("balance_error", 1e-7, energy_tol),
                                            ("penetration_over_h", 1e-5, penetration_tol))):
            ax = axs[i, j]
            _x_span(ax, xs)
            ys = [_floor(r[col], lo) for r in rows]
            ax.plot(xs, ys, color="0.6", lw=1)
            for x, y, r in zip(xs, ys, rows):
                ax.plot([x], [y if y == y else lo], **(_PASS if r["passed"] else _FAIL))
            ax.axhline(tol, color="tab:red", ls="--", lw=1)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.axvline(BASE[key], color="0.5", ls=":", lw=1)
            ax.grid(True, which="major", alpha=0.3)
        ax = axs[2, j]
        _x_span(ax, xs)
        ax.plot(xs, [_num(r["dt_mean_us"]) for r in rows], "o-", color="tab:blue", label="mean dt")
        ax.plot(xs, [_num(r["dt_critical_us"]) for r in rows], "v--", color="tab:orange",
                label="smallest critical estimate")
        ax.set_xscale("log")
        if steps:
            ax.set_yscale("log")
        else:
            ax.text(0.5, 0.5, "no step recorded", transform=ax.transAxes, ha="center", va="center",
                    color="0.4")
        ax.axvline(BASE[key], color="0.5", ls=":", lw=1)
        ax.grid(True, which="major", alpha=0.3)
        ax.set_xlabel(f"{LABELS[key]} ({UNITS[key]})")
        for i in range(3):
            _value_ticks(axs[i, j], xs)
    axs[0, 0].set_ylabel("energy balance error")
    axs[1, 0].set_ylabel("largest penetration / h")
    axs[2, 0].set_ylabel("step (us)")
    axs[2, 0].legend(fontsize=8, loc="lower left")
    axs[0, 0].plot([], [], **_PASS, label="pass")
    axs[0, 0].plot([], [], **_FAIL, label="fail")
    axs[0, 0].plot([], [], color="tab:red", ls="--", label="bound")
    axs[0, 0].plot([], [], color="0.5", ls=":", label="base point")
    axs[0, 0].legend(fontsize=8, loc="upper left")
    fig.suptitle('Stability grid, dt = "auto" (each axis swept with the others at the base point)')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_points(path, grid, energy_tol, penetration_tol):
    """Every grid point (corners included) in the plane energy error x penetration / h."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.5, 6.5))
    placed = []  # labelled points (log10 x, log10 y): a label near one is moved down a line
    for r in grid:
        x = _floor(r["penetration_over_h"], 1e-5)
        y = _floor(r["balance_error"], 1e-7)
        corner = r["role"].startswith("corner") or r["role"] == "base"
        style = dict(_PASS if r["passed"] else _FAIL)
        if corner:
            style.update(mec="black", mew=1.2)
        ax.plot([x if x == x else 1e-5], [y if y == y else 1e-7], **style)
        if corner or not r["passed"]:
            lx, ly = np.log10(x if x == x else 1e-5), np.log10(y if y == y else 1e-7)
            near = sum(abs(lx - px) < 0.6 and abs(ly - py) < 0.15 for px, py in placed)
            placed.append((lx, ly))
            ax.annotate(r["name"], (x, y), textcoords="offset points", xytext=(5, 4 - 11 * near), fontsize=8)
    ax.axvline(penetration_tol, color="tab:red", ls="--", lw=1)
    ax.axhline(energy_tol, color="tab:red", ls="--", lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("largest penetration / node spacing (over the saved frames)")
    ax.set_ylabel("energy balance error (max |change| / max energy)")
    n_pass = sum(bool(r["passed"]) for r in grid)
    ax.set_title(f'Every grid point, dt = "auto": {n_pass} of {len(grid)} pass (bounds dashed; '
                 "corners and base outlined)", fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_bisection(path, bisection, runs, energy_tol):
    """The bisection's runs: energy error against s = dt / dt_critical, per corner."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(bisection)
    fig, axs = plt.subplots(1, n, figsize=(4.6 * n, 4.4), squeeze=False, sharey=True)
    for ax, b in zip(axs[0], bisection):
        rs = sorted([r for r in runs if r["corner"] == b["corner"]], key=lambda r: r["s"])
        for r in rs:
            # a run the guard stopped is drawn at 1 (its error is of its last good frame)
            y = 1.0 if r.get("status") == "failed" else _floor(r["balance_error"], 1e-7)
            ax.plot([r["s"]], [y if y == y else 1.0], **(_PASS if r["passed"] else _FAIL))
        ax.axhline(energy_tol, color="tab:red", ls="--", lw=1)
        ax.axvline(1.0, color="0.4", ls=":", lw=1)
        if b["s_stable"] == b["s_stable"]:
            ax.axvline(b["s_stable"], color="tab:green", lw=1.5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        if rs:
            _value_ticks(ax, [round(r["s"], 2) for r in rs])
            for label in ax.get_xticklabels():
                label.set_rotation(45)
        ax.set_xlabel("s = fixed dt / smallest critical estimate")
        ax.set_title(f"{b['corner']}: largest stable s = {b['ratio']:.3g}\n"
                     f"(dt_c = {b['dt_critical_us']:.3g} us)", fontsize=10)
        ax.grid(True, which="major", alpha=0.3)
    axs[0, 0].set_ylabel("energy balance error (runs the guard stopped: at 1)")
    axs[0, 0].plot([], [], **_PASS, label="stable")
    axs[0, 0].plot([], [], **_FAIL, label="unstable")
    axs[0, 0].legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
