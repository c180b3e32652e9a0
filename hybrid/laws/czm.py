"""Triangular cohesive zone law with fatigue (paper Eqs. 1-3, Fig. 9), one bond at a time.

A bond joins a boundary node of one body to a segment of another.  Its state is a small
float64 history row (layout below); the law maps the current openings to tractions,
updates the row in place and reports the energy its damage dissipated.  The functions
take scalars and one row only, so the contact kernels call them from inside their own
``@njit`` loops.  Every modelling choice is explained in ``docs/physics.md`` (section 7.3).

Units: openings µm, tractions and strengths MPa, k0 MPa/µm, dD_f 1/MPa; energies per unit
boundary length MPa·µm (= N/m = J/m², a fracture energy): times a tributary length in µm
they become µJ/m per unit thickness, the energy unit of ``hybrid``.

The law
-------
delta_lim = p_lim / k0.  Envelope: p = k0 delta up to p_lim, then linear softening to
p_res at delta_res.  One damage D in [0, 1] is shared by the normal and the tangential
opening.  At damage D the bond has strength ``p_max(D) = (1 - D) p_lim + D p_res``, its
envelope point lies at ``delta_max(D) = delta_lim + D (delta_res - delta_lim)`` (Eq. 1
inverted), and it unloads and reloads along the secant ``k_D = p_max(D) / delta_max(D)``.
Tension and shear: ``p = k_D * opening``; compression: ``p_n = k0 * open_n`` (intact).

Per update, with D0 the damage before it:

1. an opening beyond the envelope, ``max(open_n, |open_t|) > delta_max(D0)``, sets D by
   Eq. 1 from that opening (monotonic damage, no fatigue increment in this update);
2. otherwise, if dD_f > 0, the fatigue increment (Eq. 3) is solved *implicitly*: the new
   D is the one for which ``D - D0 = dD_f * sum_c r_c (q_c - q_c_last)^+`` holds with the
   traction magnitudes q_c (normal and tangential, c = n, t) *returned by this update*
   (computed with the new D) and ``r_c = clip((q_c - p_f) / (p_max(D) - p_f), 0, 1)``.
   So Eq. 3 holds exactly, step by step, for the tractions the bond really carries; the
   counted normal magnitude is |p_n| in magnitude mode and max(p_n, 0) in tension mode;
3. D = 1 (or, with fatigue, p_max(D) <= p_f) breaks the bond: cohesive tractions zero
   from then on (the contact kernel switches the pair to Mohr-Coulomb).

Dissipation of an update: ``0.5 (k_D(D0) - k_D(D)) (a_n0 a_n + max(t0 t, 0))``, with a_n,
t the tensile normal and tangential openings of this update and a_n0, t0 those of the
previous one (``k_D(D) = 0`` for a bond that breaks in this update).  It is the drop of
stored energy caused by the fall of the secant stiffness, taken at the geometric mean of
the two openings: with the trapezoidal work of the tractions, 0.5 (p0 + p1) (o1 - o0), the
balance work = stored change + dissipation then holds exactly, update by update (the
current-opening form 0.5 dk o1^2 leaves a first-order residual -0.5 dk o1 (o1 - o0)).  The compressive energy
``0.5 k0 open_n^2`` is not dissipated on breaking: the Mohr-Coulomb contact that takes
over (k_n = k0) stores it.

History row (``HIST_SIZE`` float64, zeros = intact bond)
--------------------------------------------------------
``HIST_D``          damage D in [0, 1]
``HIST_OPEN_MAX_N`` largest normal opening reached, µm (diagnostic, not used by the law)
``HIST_OPEN_MAX_T`` largest |tangential opening| reached, µm (diagnostic)
``HIST_LAST_N``     normal traction magnitude counted for fatigue at the last update, MPa
``HIST_LAST_T``     tangential traction magnitude at the last update, MPa
``HIST_BROKEN``     1.0 once broken, else 0.0
``HIST_D_FATIGUE``  part of D that came from fatigue increments (diagnostic)
``HIST_LAST_OPEN_N`` tensile normal opening max(open_n, 0) at the last update, µm
``HIST_LAST_OPEN_T`` tangential opening at the last update, µm
"""

import numpy as np
from numba import njit

__all__ = [
    "HIST_SIZE",
    "HIST_D",
    "HIST_OPEN_MAX_N",
    "HIST_OPEN_MAX_T",
    "HIST_LAST_N",
    "HIST_LAST_T",
    "HIST_BROKEN",
    "HIST_D_FATIGUE",
    "HIST_LAST_OPEN_N",
    "HIST_LAST_OPEN_T",
    "czm_bond_update",
    "czm_stored_energy",
    "czm_strength",
    "czm_envelope_opening",
    "czm_secant_stiffness",
    "czm_new_history",
    "czm_law_params",
]

HIST_D = 0
HIST_OPEN_MAX_N = 1
HIST_OPEN_MAX_T = 2
HIST_LAST_N = 3
HIST_LAST_T = 4
HIST_BROKEN = 5
HIST_D_FATIGUE = 6
HIST_LAST_OPEN_N = 7
HIST_LAST_OPEN_T = 8
HIST_SIZE = 9

_NEWTON_MAX_IT = 100
_D_TOL = 1e-15


@njit(cache=True)
def czm_strength(D, p_lim, p_res):
    """Damaged strength ``p_max(D) = (1 - D) p_lim + D p_res`` (MPa)."""
    return p_lim + D * (p_res - p_lim)


@njit(cache=True)
def czm_envelope_opening(D, k0, p_lim, delta_res):
    """Opening of the envelope point at damage D, Eq. 1 inverted (µm)."""
    delta_lim = p_lim / k0
    return delta_lim + D * (delta_res - delta_lim)


@njit(cache=True)
def czm_secant_stiffness(D, k0, p_lim, delta_res, p_res):
    """Secant stiffness ``k_D = p_max(D) / delta_max(D)`` (MPa/µm); exactly k0 at D = 0."""
    if D <= 0.0:
        return k0
    return czm_strength(D, p_lim, p_res) / czm_envelope_opening(D, k0, p_lim, delta_res)


@njit(cache=True)
def _ratio_term(q, dq, last, pm, dpm, p_f):
    """One component's fatigue term ``r (q - last)^+`` of Eq. 3 and its D-derivative.

    q, dq : counted traction magnitude at the trial D and dq/dD; last : the magnitude at
    the previous update; pm, dpm : strength p_max(D) and dp_max/dD.
    """
    if q <= last or q <= p_f:
        return 0.0, 0.0
    inc = q - last
    num = q - p_f
    den = pm - p_f
    if den <= 0.0 or num >= den:
        return inc, dq  # r clipped to 1
    r = num / den
    dr = (dq * den - num * dpm) / (den * den)
    return r * inc, dr * inc + r * dq


@njit(cache=True)
def _fatigue_residual(D, D0, a_n, q_c, a_t, last_n, last_t, k0, p_lim, delta_res, p_res,
                      dD_f, p_f):
    """Residual ``g(D) = D - D0 - dD_f sum_c r_c (q_c - last_c)^+`` and dg/dD."""
    delta_lim = p_lim / k0
    span = delta_res - delta_lim
    pm = p_lim + D * (p_res - p_lim)
    dpm = p_res - p_lim
    dm = delta_lim + D * span
    k = k0 if D <= 0.0 else pm / dm
    dk = (dpm * dm - pm * span) / (dm * dm)
    tn, dtn = _ratio_term(k * a_n + q_c, dk * a_n, last_n, pm, dpm, p_f)
    tt, dtt = _ratio_term(k * a_t, dk * a_t, last_t, pm, dpm, p_f)
    return D - D0 - dD_f * (tn + tt), 1.0 - dD_f * (dtn + dtt)


@njit(cache=True)
def _fatigue_solve(D0, a_n, q_c, a_t, last_n, last_t, k0, p_lim, delta_res, p_res, dD_f,
                   p_f, D_cap):
    """Root of the implicit Eq. 3 in [D0, D_cap]; D_cap if g < 0 on the whole interval.

    Newton's method from D0, safeguarded by bisection on a bracket [lo, hi] with
    g(lo) < 0; hi is D_cap until a point with g > 0 is found.
    """
    g, dg = _fatigue_residual(D0, D0, a_n, q_c, a_t, last_n, last_t, k0, p_lim, delta_res,
                              p_res, dD_f, p_f)
    if g >= 0.0:
        return D0  # no traction magnitude rose above p_f: no fatigue
    lo = D0
    hi = D_cap
    bracketed = False
    x = D0
    for _ in range(_NEWTON_MAX_IT):
        if dg > 0.0:
            xn = x - g / dg
        else:
            xn = 0.5 * (lo + hi)
        if not (lo < xn < hi):
            xn = 0.5 * (lo + hi)
        gn, dgn = _fatigue_residual(xn, D0, a_n, q_c, a_t, last_n, last_t, k0, p_lim,
                                    delta_res, p_res, dD_f, p_f)
        if abs(gn) <= _D_TOL or abs(xn - x) <= _D_TOL:
            return xn
        if gn > 0.0:
            hi = xn
            bracketed = True
        else:
            lo = xn
        if hi - lo <= _D_TOL:
            break
        x = xn
        g = gn
        dg = dgn
    if bracketed:
        return 0.5 * (lo + hi)
    return D_cap


@njit(cache=True, inline="never")
def czm_bond_update(open_n, open_t, k0, p_lim, delta_res, p_res, dD_f, p_f, magnitude_mode,
                    hist):
    """Tractions of one cohesive bond at the current openings; history updated in place.

    Parameters
    ----------
    open_n : float, µm
        Normal opening: > 0 opening (tension), < 0 interpenetration (compression).
    open_t : float, µm
        Signed tangential opening (relative tangential displacement since bonding).
    k0 : float, MPa/µm
        Intact penalty stiffness (normal and tangential, and compression at any D).
    p_lim : float, MPa
        Strength of the intact bond, reached at ``delta_lim = p_lim / k0``.
    delta_res : float, µm
        Opening at the end of the softening branch (D = 1 there); > delta_lim.
    p_res : float, MPa
        Traction at the end of the softening branch, 0 <= p_res <= p_lim.
    dD_f : float, 1/MPa
        Fatigue rate of Eq. 3; 0 gives the plain CZM (no fatigue branch runs).
    p_f : float, MPa
        Fatigue threshold: traction magnitudes <= p_f do not count; 0 <= p_f < p_lim.
    magnitude_mode : bool
        True: the magnitude of the normal traction counts for fatigue, compressive or
        tensile (MELODY_2D); False ("tension"): only tensile normal tractions count.
        Tangential magnitudes count in both modes.
    hist : (HIST_SIZE,) float
        Bond history, layout in the module docstring; all zeros for a new intact bond.

    Returns
    -------
    p_n : float, MPa
        Normal traction, > 0 tensile (resists the opening: pulls the faces together),
        < 0 compressive (``k0 * open_n``).  0 once broken.
    p_t : float, MPa
        Tangential traction, signed like ``open_t`` (the bond resists with ``-p_t`` on
        the side whose displacement ``open_t`` measures).  0 once broken.
    d_diss : float, MPa·µm
        Energy per unit boundary length dissipated by the damage of this update,
        ``0.5 (k_D(D0) - k_D(D)) (a_n0 a_n + max(t0 t, 0))`` with the openings of the previous
        update (a_n0, t0) and of this one (k_D(D) = 0 when the bond breaks in this update).
    """
    if hist[HIST_BROKEN] != 0.0:
        return 0.0, 0.0, 0.0
    a_n = open_n if open_n > 0.0 else 0.0
    a_t = abs(open_t)
    if a_n > hist[HIST_OPEN_MAX_N]:
        hist[HIST_OPEN_MAX_N] = a_n
    if a_t > hist[HIST_OPEN_MAX_T]:
        hist[HIST_OPEN_MAX_T] = a_t
    delta_lim = p_lim / k0
    D0 = hist[HIST_D]
    k_old = czm_secant_stiffness(D0, k0, p_lim, delta_res, p_res)
    fatigue = dD_f > 0.0
    # damage at which the bond breaks: 1, or earlier where p_max(D) <= p_f (fatigue on)
    D_cap = 1.0
    if fatigue and p_f > p_res:
        D_cap = (p_lim - p_f) / (p_lim - p_res)
        if D_cap < 0.0:
            D_cap = 0.0
    q_c = 0.0
    if magnitude_mode and open_n < 0.0:
        q_c = -k0 * open_n  # compressive magnitude, independent of D
    a = a_n if a_n > a_t else a_t
    D = D0
    if a > czm_envelope_opening(D0, k0, p_lim, delta_res):
        # beyond the envelope: monotonic damage, Eq. 1
        D = (a - delta_lim) / (delta_res - delta_lim)
        if D < D0:
            D = D0
    elif fatigue:
        D = _fatigue_solve(D0, a_n, q_c, a_t, hist[HIST_LAST_N], hist[HIST_LAST_T], k0,
                           p_lim, delta_res, p_res, dD_f, p_f, D_cap)
        if D >= D_cap:
            hist[HIST_D_FATIGUE] += 1.0 - D0
        else:
            hist[HIST_D_FATIGUE] += D - D0
    mix = a_n * hist[HIST_LAST_OPEN_N] + max(open_t * hist[HIST_LAST_OPEN_T], 0.0)
    hist[HIST_LAST_OPEN_N] = a_n
    hist[HIST_LAST_OPEN_T] = open_t
    if D >= D_cap:
        hist[HIST_D] = 1.0
        hist[HIST_BROKEN] = 1.0
        hist[HIST_LAST_N] = 0.0
        hist[HIST_LAST_T] = 0.0
        return 0.0, 0.0, 0.5 * k_old * mix
    k = czm_secant_stiffness(D, k0, p_lim, delta_res, p_res)
    hist[HIST_D] = D
    hist[HIST_LAST_N] = k * a_n + q_c
    hist[HIST_LAST_T] = k * a_t
    p_n = k * open_n if open_n > 0.0 else k0 * open_n
    return p_n, k * open_t, 0.5 * (k_old - k) * mix


@njit(cache=True, inline="never")
def czm_stored_energy(open_n, open_t, k0, p_lim, delta_res, p_res, hist):
    """Elastic energy per unit boundary length stored in the bond (MPa·µm).

    ``0.5 k_D (max(open_n, 0)^2 + open_t^2) + 0.5 k0 min(open_n, 0)^2``; 0 once broken.
    """
    if hist[HIST_BROKEN] != 0.0:
        return 0.0
    k = czm_secant_stiffness(hist[HIST_D], k0, p_lim, delta_res, p_res)
    if open_n > 0.0:
        return 0.5 * k * (open_n * open_n + open_t * open_t)
    return 0.5 * k * open_t * open_t + 0.5 * k0 * open_n * open_n


def czm_new_history(n_bonds):
    """History rows of ``n_bonds`` intact bonds: ``(n_bonds, HIST_SIZE)`` float64 zeros."""
    return np.zeros((int(n_bonds), HIST_SIZE), dtype=np.float64)


def czm_law_params(contacts):
    """The cohesive parameters of every ``[[contacts]]`` entry, as kernel arrays.

    Parameters
    ----------
    contacts : list of dict
        The normalised ``[[contacts]]`` tables of a loaded case (every default filled).

    Returns
    -------
    dict of (n_laws,) arrays, zeros (``is_czm`` False) for a Mohr-Coulomb entry:
    ``k0`` (MPa/µm), ``p_lim``, ``p_res`` (MPa), ``delta_res`` (µm), ``dD_f`` (1/MPa,
    0 for law "czm"), ``p_f`` (MPa), ``bond_gap`` (µm), ``magnitude`` (bool: the
    fatigue_mode "magnitude"), ``is_czm`` (bool).
    """
    keys = ("k0", "p_lim", "delta_res", "p_res", "dD_f", "p_f", "bond_gap")
    out = {k: np.zeros(len(contacts)) for k in keys}
    out["magnitude"] = np.zeros(len(contacts), bool)
    out["is_czm"] = np.zeros(len(contacts), bool)
    for j, ct in enumerate(contacts):
        if ct["law"] == "mohr-coulomb":
            continue
        for k in keys:
            out[k][j] = ct[k]
        out["magnitude"][j] = ct["fatigue_mode"] == "magnitude"
        out["is_czm"][j] = True
    return out
