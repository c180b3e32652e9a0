"""Mohr-Coulomb penalty contact, one contact at a time (docs/physics.md section 3).

Normal: ``p_n = k_n pen + c_n v_close`` for a penetration ``pen > 0``, never tensile
overall.  Tangential: an elastic-slip spring ``p_t = -k_t s`` whose magnitude is capped at
the Coulomb limit ``mu p_n``; when the cap is hit the elastic slip ``s`` is reset to the
cap (the rest of the increment is sliding).  Used for debris contacts, for broken cohesive
bonds and for pairs of a cohesive group that were never bonded (with ``k_n = k0``).

Units: pen, slip µm; k_n, k_t MPa/µm; c_n MPa per (m/s) = MPa·µs/µm; v_close m/s
(= µm/µs); tractions MPa.

Contact history (``MC_HIST_SIZE`` float64 columns per candidate group, the interface's
``grp_hist``), the state of the last step that the contact kernel
(``hybrid/kernels/contact_forces.py``) needs for the dissipation and for the onset and
release corrections of the next one:

``MC_HIST_PEN``     penetration, µm (0: open)
``MC_HIST_PN``      normal traction, MPa
``MC_HIST_PT``      tangential traction, MPa
``MC_HIST_E_T``     tangential spring energy, µJ/m (times the tributary length)
``MC_HIST_SEG``     contact segment (a float holding an index; -1 open)
``MC_HIST_LEN``     tributary length, µm
``MC_HIST_GAP``     gap of an open contact, µm (-1 unknown)

The elastic tangential slip ``s`` (µm) is the group's ``grp_slip``.
"""

import numpy as np
from numba import njit

__all__ = [
    "MC_HIST_PEN",
    "MC_HIST_PN",
    "MC_HIST_PT",
    "MC_HIST_E_T",
    "MC_HIST_SEG",
    "MC_HIST_LEN",
    "MC_HIST_GAP",
    "MC_HIST_SIZE",
    "mc_new_history",
    "mc_tractions",
    "mc_law_params",
]

MC_HIST_PEN = 0
MC_HIST_PN = 1
MC_HIST_PT = 2
MC_HIST_E_T = 3
MC_HIST_SEG = 4
MC_HIST_LEN = 5
MC_HIST_GAP = 6
MC_HIST_SIZE = 7


def mc_new_history(n):
    """History rows of ``n`` new (open) contacts: ``(n, MC_HIST_SIZE)`` float64, zeros but
    the segment and the open gap, -1 (unknown)."""
    hist = np.zeros((int(n), MC_HIST_SIZE))
    hist[:, MC_HIST_SEG] = -1.0
    hist[:, MC_HIST_GAP] = -1.0
    return hist


@njit(cache=True)
def mc_tractions(pen, slip, slip_inc, k_n, k_t, mu, c_n, v_close):
    """Tractions of one closed Mohr-Coulomb contact and its new elastic slip.

    Parameters
    ----------
    pen : float, µm
        Penetration, > 0 (the caller handles open contacts).
    slip : float, µm
        Elastic tangential slip before this step.
    slip_inc : float, µm
        Tangential relative displacement increment of this step (of the side on which
        ``p_t`` acts, relative to the other side).
    k_n, k_t : float, MPa/µm
        Normal penalty and tangential spring stiffness (k_t > 0).
    mu : float
        Coulomb friction coefficient.
    c_n : float, MPa·µs/µm
        Normal damping coefficient per unit boundary length (traction per unit closing
        velocity); 0 for none.  The contact kernel derives it from the damping ratio and
        the effective masses of the two sides.
    v_close : float, m/s
        Closing normal velocity (> 0 approaching).

    Returns
    -------
    p_n : float, MPa
        Normal contact pressure, ``max(k_n pen + c_n v_close, 0)`` (pushes the sides apart).
    p_t : float, MPa
        Tangential traction on the slipping side, ``-k_t s``, with ``|p_t| <= mu p_n``
        (opposes the elastic slip).
    slip_new : float, µm
        Elastic slip after the step: ``slip + slip_inc``, or ``-p_t / k_t`` when the
        Coulomb cap is hit (the rest of the increment is sliding).
    """
    p_n = k_n * pen
    if c_n > 0.0:
        p_n += c_n * v_close
    if p_n < 0.0:
        p_n = 0.0
    s = slip + slip_inc
    p_t = -k_t * s
    cap = mu * p_n
    if abs(p_t) > cap:
        p_t = cap if p_t > 0.0 else -cap
        s = -p_t / k_t
    return p_n, p_t, s


def mc_law_params(contacts):
    """The Mohr-Coulomb parameters of every ``[[contacts]]`` entry, as kernel arrays.

    A cohesive entry gives its after-break law (``k_n = k_t = k0``, ``mu`` and ``damping``
    of its ``after_break`` table): the law of its broken bonds and of its never-bonded pairs.

    Parameters
    ----------
    contacts : list of dict
        The normalised ``[[contacts]]`` tables of a loaded case (every default filled).

    Returns
    -------
    dict of (n_laws,) float arrays: ``k_n``, ``k_t`` (MPa/µm), ``mu``, ``damping`` (ratio).
    """
    rows = []
    for ct in contacts:
        if ct["law"] == "mohr-coulomb":
            rows.append((ct["k_n"], ct["k_t"], ct["mu"], ct["damping"]))
        else:
            ab = ct["after_break"]
            rows.append((ct["k0"], ct["k0"], ab["mu"], ab["damping"]))
    arr = np.array(rows, float).reshape(-1, 4)
    return {"k_n": arr[:, 0].copy(), "k_t": arr[:, 1].copy(), "mu": arr[:, 2].copy(),
            "damping": arr[:, 3].copy()}
