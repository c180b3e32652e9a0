"""Time curves of a result file: wear levels with their phases, roughness, energy ledger."""

import numpy as np

from ..io.results import ENERGY_KEYS
from ..phases import RATIO, detect_phases

__all__ = ["plot_wear", "plot_roughness", "plot_energy", "WEAR_KEYS", "ROUGHNESS"]

WEAR_KEYS = ("h_d", "h_w")
#: roughness moment -> axis label
ROUGHNESS = {"Ra": "Ra (µm)", "Rq": "Rq (µm)", "Rsk": "Rsk (-)", "Rku": "Rku (-)"}

_PHASE_COLOURS = {"run_in": "tab:green", "steady": "tab:orange", "plateau": "tab:purple"}
_PHASE_NAMES = {"run_in": "run-in", "steady": "steady state", "plateau": "plateau"}


def _fig(plt, *shape, **kw):
    return plt.subplots(*shape, dpi=130, **kw)


def plot_wear(plt, t, h_d, h_w, out):
    """h_d and h_w against time, the detected phases shaded; returns the phases dict.

    Parameters
    ----------
    plt : matplotlib.pyplot (Agg)
    t, h_d, h_w : (F,) float, µs and µm
    out : str, PNG path
    """
    ph = detect_phases(t, h_w)
    fig, ax = _fig(plt, figsize=(9.5, 4.2))
    for key in ("run_in", "steady", "plateau"):
        span = ph[key]
        if span is not None:
            ax.axvspan(span[0], span[1], color=_PHASE_COLOURS[key], alpha=0.13,
                       label=f"{_PHASE_NAMES[key]} {span[0]:.3g}-{span[1]:.3g} µs")
    ax.plot(t, h_d, color="tab:red", lw=1.3, label="h_d (damage level)")
    ax.plot(t, h_w, color="tab:blue", lw=1.6, label="h_w (wear level)")
    if ph["rate"] is not None:
        a, b = ph["steady"]
        m = (t >= a) & (t <= b) & np.isfinite(h_w)
        c = np.polyfit(t[m], h_w[m], 1)
        ax.plot([a, b], np.polyval(c, [a, b]), "k--", lw=1.0,
                label=f"steady rate dh_w/dt = {ph['rate']:.4g} µm/µs")
    missing = [_PHASE_NAMES[k] for k in ("run_in", "steady", "plateau") if ph[k] is None]
    for name in missing:
        ax.plot([], [], " ", label=f"{name}: not detected")
    ax.set_xlabel("time t (µs)")
    ax.set_ylabel("depth below the initial mean surface (µm)")
    ax.set_title("Damage and wear levels (phases from a two-breakpoint fit of h_w, "
                 f"side phases below {RATIO:g} x the steady rate)", fontsize=8.5)
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.85)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return ph


def plot_roughness(plt, t, moments, out):
    """Ra, Rq, Rsk, Rku against time (2 x 2 panels).

    Parameters
    ----------
    moments : dict of str -> (F,) float (keys of ROUGHNESS)
    """
    fig, axes = _fig(plt, 2, 2, figsize=(8.0, 5.2), sharex=True)
    for ax, (key, label) in zip(axes.ravel(), ROUGHNESS.items()):
        ax.plot(t, moments[key], color="tab:blue", lw=1.3)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time t (µs)")
    fig.suptitle("Roughness of the matrix surface profile (z outward, about its mean)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def plot_energy(plt, t, e, out):
    """Every /energy term against time, and the balance error below.

    Parameters
    ----------
    e : dict of str -> (F,) float, µJ/m (ENERGY_KEYS)
    """
    bal = e["kinetic"] + e["elastic"] + e["contact"] + e["dissipated"] + e["removed"] - e["external_work"]
    err = bal - bal[0]
    scale = max(float(np.max(np.abs(np.concatenate([e[k] for k in ENERGY_KEYS])))), 1e-300)
    fig, (a, b) = _fig(plt, 2, 1, figsize=(7.5, 6.0), sharex=True,
                       gridspec_kw={"height_ratios": [2.2, 1]})
    for k in ENERGY_KEYS:
        a.plot(t, e[k], lw=1.3, label=k.replace("_", " "))
    a.set_ylabel("energy per unit thickness (µJ/m)")
    a.set_title("Energy ledger: kinetic + elastic + contact + dissipated + removed - external work "
                "is conserved", fontsize=8.5)
    a.legend(fontsize=7.5, ncol=2)
    a.grid(alpha=0.3)
    b.plot(t, err, color="k", lw=1.2)
    b.set_ylabel("balance - initial (µJ/m)")
    b.set_xlabel("time t (µs)")
    b.set_title(f"balance error: max {np.max(np.abs(err)) / scale:.2e} of the largest energy", fontsize=8.5)
    b.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return float(np.max(np.abs(err)) / scale)
