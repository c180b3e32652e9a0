"""Hertz 2D (a rigid cylinder pressed on an elastic half-plane): the one measurement.

The FEM and the meshfree verifications (`hybrid/verify/fem.py`, `hybrid/verify/meshfree.py`)
each find the contact forces on their block's surface and their positions; this module turns
them into the half-width and the peak pressure, and compares them with Hertz.
"""

import numpy as np

__all__ = ["hertz_exact", "hertz_measure"]


def hertz_exact(E, nu, R, P):
    """Hertz half-width and peak pressure of a cylinder on a half-plane (plane strain).

    Parameters
    ----------
    E : float, MPa
    nu : float
    R : float, µm
        Cylinder radius.
    P : float, N/m
        Load per unit thickness.

    Returns
    -------
    a_h : float, µm
        ``sqrt(4 P R / (pi E*))``, ``E* = E / (1 - nu^2)``.
    p0 : float, MPa
        ``2 P / (pi a_h)``.
    """
    Es = E / (1.0 - nu * nu)
    a_h = np.sqrt(4.0 * P * R / (np.pi * Es))
    return a_h, 2.0 * P / (np.pi * a_h)


def hertz_measure(F, x, length, E, nu, R, P):
    """Half-width, peak pressure and total force of a measured contact, against Hertz.

    The half-width is ``a = 2 sqrt(sum F x^2 / sum F)`` (the second moment of the Hertz
    pressure is a^2 / 4), robust to the sampling; the peak pressure is the largest force over
    its tributary length.

    Parameters
    ----------
    F : (n,) float, N/m
        Normal contact force at each surface point (positive: compressive).
    x : (n,) float, µm
        Position of each point along the surface, from the cylinder's axis.
    length : (n,) float, µm
        Tributary length of each point.
    E, nu, R, P : float
        As in :func:`hertz_exact`.

    Returns
    -------
    dict with ``a`` (µm), ``p_max`` (MPa), ``force`` (N/m), the ratios to Hertz ``a_ratio,
    p_ratio, force_ratio``, ``error`` = max(|a_ratio - 1|, |p_ratio - 1|), and the samples
    ``x`` (µm), ``p`` (MPa).
    """
    a = 2.0 * np.sqrt(np.sum(F * x * x) / np.sum(F))
    a_h, p0 = hertz_exact(E, nu, R, P)
    p = F / length
    p_max = float(p.max())
    force = float(F.sum())
    out = {"a": a, "p_max": p_max, "force": force, "a_ratio": a / a_h, "p_ratio": p_max / p0,
           "force_ratio": force / P, "x": x, "p": p}
    out["error"] = max(abs(out["a_ratio"] - 1), abs(out["p_ratio"] - 1))
    return out
