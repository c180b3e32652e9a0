"""Independent integration of the fatigue law (paper Eq. 3) for verification tests.

Written apart from ``hybrid.laws.czm`` (which solves Eq. 3 step by step,
implicitly, on the tractions it returns) and sharing no code with it: here Eq. 3 is taken
in its continuum form

    dD = dD_f * r * dq,   r = clip((q - p_f) / (p_max(D) - p_f), 0, 1),   dq > 0,
    p_max(D) = p_lim - D (p_lim - p_res),

q the traction magnitude, and integrated exactly:

* **traction control** (the magnitude q is prescribed, rising from 0 to an amplitude and
  falling back each cycle): closed form per cycle.  With u = p_max(D) - p_f and
  s = q - p_f, ``u du = -(p_lim - p_res) dD_f s ds`` while r < 1, so u^2 + c s^2 is constant
  (c = (p_lim - p_res) dD_f); r reaches 1 where s = u, at s* = u0 / sqrt(1 + c).  A tensile
  traction cannot exceed the strength: the bond fails there (quasi-static force control).
  A compressive traction is carried by the intact penalty whatever D: beyond s*, r = 1 and
  u falls linearly, du = -c ds; the bond breaks when u reaches 0 (p_max = p_f).
  ``traction_ramp_ode`` integrates the same ramp with scipy as a cross-check.
* **opening control** (openings prescribed along a proportional path s in [0, 1]: open_n
  = s A_n >= 0, open_t = s A_t, below delta_lim so the envelope is never reached): the
  tractions are q_c = k(D) s A_c with the secant k(D) = p_max(D) / delta_max(D); Eq. 3 with
  dq_c = k A_c ds + k'(D) s A_c dD gives the ODE in s

      dD/ds = dD_f k sum_c r_c A_c / (1 - dD_f k'(D) s sum_c r_c A_c),

  integrated with scipy's DOP853 at tight tolerances.  Unloading never damages.
"""

import numpy as np
from scipy.integrate import solve_ivp

__all__ = [
    "strength",
    "traction_ramp",
    "traction_cycles",
    "traction_ramp_ode",
    "opening_ramp",
    "opening_cycles",
]


def strength(D, p_lim, p_res):
    """p_max(D), MPa."""
    return p_lim - D * (p_lim - p_res)


def _damage_of_strength(pm, p_lim, p_res):
    return (p_lim - pm) / (p_lim - p_res)


def traction_ramp(D0, amplitude, p_lim, p_res, dD_f, p_f, compressive=False):
    """Damage after the traction magnitude rises once from 0 to ``amplitude`` (closed form).

    Returns
    -------
    D1 : float
    failed : bool
        Tension: the traction reached the strength during the ramp.  Compression: p_max
        fell to p_f.  D1 = 1 then.
    """
    c = (p_lim - p_res) * dD_f
    u0 = strength(D0, p_lim, p_res) - p_f
    if u0 <= 0.0:
        return 1.0, True
    x = amplitude - p_f
    if x <= 0.0:
        return D0, False
    s_star = u0 / np.sqrt(1.0 + c)
    if x < s_star:
        u1 = np.sqrt(u0 * u0 - c * x * x)
        return _damage_of_strength(u1 + p_f, p_lim, p_res), False
    if not compressive:
        return 1.0, True
    u1 = s_star - c * (x - s_star)
    if u1 <= 0.0:
        return 1.0, True
    return _damage_of_strength(u1 + p_f, p_lim, p_res), False


def traction_cycles(amplitude, n_cycles, p_lim, p_res, dD_f, p_f, compressive=False):
    """Cycles 0 -> amplitude -> 0 of the traction magnitude.

    Returns
    -------
    D : (n_cycles,) float, damage after each cycle (1 from the failure on)
    fail_cycle : int, 1-based cycle in which the bond fails, 0 if it survives
    """
    D = np.ones(n_cycles)
    d = 0.0
    for i in range(n_cycles):
        d, failed = traction_ramp(d, amplitude, p_lim, p_res, dD_f, p_f, compressive)
        if failed:
            return D, i + 1
        D[i] = d
    return D, 0


def traction_ramp_ode(D0, amplitude, p_lim, p_res, dD_f, p_f, compressive=False):
    """The ramp of ``traction_ramp`` integrated numerically in q (scipy), as a cross-check."""

    def rhs(q, y):
        u = strength(y[0], p_lim, p_res) - p_f
        if q <= p_f:
            return [0.0]
        r = 1.0 if u <= 0.0 else min(1.0, (q - p_f) / u)
        return [dD_f * r]

    def reach_strength(q, y):
        return strength(y[0], p_lim, p_res) - q

    def reach_pf(q, y):
        return strength(y[0], p_lim, p_res) - p_f

    reach_strength.terminal = True
    reach_pf.terminal = True
    event = reach_pf if compressive else reach_strength
    q0 = max(p_f, 0.0)
    if amplitude <= q0:
        return D0, False
    sol = solve_ivp(rhs, (q0, amplitude), [D0], method="DOP853", rtol=1e-12, atol=1e-14,
                    events=event, max_step=(amplitude - q0) / 50.0)
    if sol.status == 1:
        return 1.0, True
    return float(sol.y[0, -1]), False


def opening_ramp(D0, amp_n, amp_t, k0, p_lim, delta_res, p_res, dD_f, p_f):
    """Damage after the openings rise once from 0 to (amp_n, amp_t) proportionally."""
    delta_lim = p_lim / k0
    span = delta_res - delta_lim
    amps = np.array([max(amp_n, 0.0), abs(amp_t)])
    if max(amps) >= delta_lim:
        raise ValueError("opening amplitudes must stay below delta_lim")

    def rhs(s, y):
        D = y[0]
        pm = strength(D, p_lim, p_res)
        dm = delta_lim + D * span
        k = pm / dm
        dk = (-(p_lim - p_res) * dm - pm * span) / (dm * dm)
        num = 0.0
        den = 0.0
        for a in amps:
            q = k * s * a
            if q <= p_f or a == 0.0:
                continue
            r = 1.0 if pm <= p_f else min(1.0, (q - p_f) / (pm - p_f))
            num += r * a
            den += r * a
        return [dD_f * k * num / (1.0 - dD_f * dk * s * den)]

    sol = solve_ivp(rhs, (0.0, 1.0), [D0], method="DOP853", rtol=1e-12, atol=1e-14,
                    max_step=0.02)
    return float(sol.y[0, -1])


def opening_cycles(amp_n, amp_t, n_cycles, k0, p_lim, delta_res, p_res, dD_f, p_f):
    """Damage after each of ``n_cycles`` opening cycles 0 -> (amp_n, amp_t) -> 0."""
    D = np.empty(n_cycles)
    d = 0.0
    for i in range(n_cycles):
        d = opening_ramp(d, amp_n, amp_t, k0, p_lim, delta_res, p_res, dD_f, p_f)
        D[i] = d
    return D
