"""Mohr-Coulomb penalty contact, one contact at a time (PHYSICS.md section 3).

Normal: ``p_n = k_n pen + c_n v_n`` for a penetration ``pen > 0``, never tensile overall.
Tangential: an elastic-slip spring ``p_t = -k_t s`` whose magnitude is capped at the
Coulomb limit ``mu p_n``; when the cap is hit the elastic slip ``s`` is reset to the cap
(the rest of the increment is sliding).  Used for debris contacts, for broken cohesive
bonds and for pairs of a cohesive group that were never bonded (with ``k_n = k0``).

Units: pen, slip µm; k_n, k_t MPa/µm; c_n MPa per (m/s) = MPa·µs/µm; v_n m/s (= µm/µs);
tractions MPa; energies per unit boundary length MPa·µm (multiply by a tributary length in
µm for µJ/m per unit thickness).

History row (``MC_HIST_SIZE`` float64, zeros for a new contact)
---------------------------------------------------------------
``MC_HIST_SLIP``    elastic tangential slip s, µm
"""

from numba import njit

__all__ = [
    "MC_HIST_SIZE",
    "MC_HIST_SLIP",
    "mc_contact",
    "mc_stored_energy",
    "mc_damping_power",
]

MC_HIST_SLIP = 0
MC_HIST_SIZE = 1


@njit(cache=True, inline="never")
def mc_contact(pen, slip_inc, k_n, k_t, mu, c_n, v_n, hist):
    """Tractions of one Mohr-Coulomb contact; the elastic slip in ``hist`` is updated.

    Parameters
    ----------
    pen : float, µm
        Penetration, > 0 in contact; <= 0 means no contact (zeros returned, slip reset).
    slip_inc : float, µm
        Tangential relative displacement increment of this step (of the side on which
        ``p_t`` acts, relative to the other side).
    k_n, k_t : float, MPa/µm
        Normal penalty and tangential spring stiffness (k_t > 0).
    mu : float
        Coulomb friction coefficient.
    c_n : float, MPa·µs/µm
        Normal damping coefficient (traction per unit closing velocity); 0 for none.
    v_n : float, m/s
        Closing normal velocity (> 0 approaching).
    hist : (MC_HIST_SIZE,) float
        ``[s]``, the elastic tangential slip, µm.

    Returns
    -------
    p_n : float, MPa
        Normal contact pressure, >= 0 (pushes the two sides apart).
    p_t : float, MPa
        Tangential traction on the slipping side, ``-k_t s``, with ``|p_t| <= mu p_n``
        (opposes the elastic slip).
    d_diss : float, MPa·µm
        Friction dissipation of this step: ``mu p_n * |sliding part of the increment|``
        (exactly ``mu p_n |slip_inc|`` in steady sliding).  On separation, the elastic
        tangential energy that the reset releases, ``0.5 k_t s^2``.  The damping
        dissipation is the caller's: ``mc_damping_power(pen, k_n, p_n, v_n) * dt``.
    """
    s = hist[MC_HIST_SLIP]
    if pen <= 0.0:
        hist[MC_HIST_SLIP] = 0.0
        return 0.0, 0.0, 0.5 * k_t * s * s
    p_n = k_n * pen + c_n * v_n
    if p_n < 0.0:
        p_n = 0.0
    s_trial = s + slip_inc
    p_t = -k_t * s_trial
    cap = mu * p_n
    d_diss = 0.0
    if abs(p_t) > cap:
        p_t = cap if p_t > 0.0 else -cap
        s_new = -p_t / k_t
        d_diss = cap * abs(s_trial - s_new)
        s_trial = s_new
    hist[MC_HIST_SLIP] = s_trial
    return p_n, p_t, d_diss


@njit(cache=True, inline="never")
def mc_stored_energy(pen, k_n, k_t, hist):
    """Elastic energy per unit boundary length of the contact (MPa·µm); 0 without contact."""
    if pen <= 0.0:
        return 0.0
    s = hist[MC_HIST_SLIP]
    return 0.5 * k_n * pen * pen + 0.5 * k_t * s * s


@njit(cache=True, inline="never")
def mc_damping_power(pen, k_n, p_n, v_n):
    """Power dissipated by the normal damping, per unit boundary length (MPa·µm/µs).

    ``(p_n - k_n pen) v_n``: the damping part of the pressure actually applied (after the
    no-tension clip) times the closing velocity.  It is >= 0, also when the clip cuts
    the damping force; multiply by dt (µs) for the energy of the step.
    """
    if pen <= 0.0:
        return 0.0
    return (p_n - k_n * pen) * v_n
