"""Law-level verification of the triangular CZM with fatigue (hybrid.laws.czm).

The fatigue references come from ``fatigue_reference.py`` (closed form per cycle and scipy
ODEs), an integration of Eq. 3 independent of the law's step-by-step implicit update.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from numba import njit

from hybrid.laws.czm import (
    HIST_BROKEN,
    HIST_D,
    HIST_D_FATIGUE,
    HIST_SIZE,
    czm_bond_update,
    czm_envelope_opening,
    czm_new_history,
    czm_stored_energy,
    czm_strength,
)

sys.path.insert(0, os.path.dirname(__file__))
import fatigue_reference as ref  # noqa: E402

K0 = 1e6  # MPa/µm
P_LIM = 800.0  # MPa
DELTA_RES = 0.002  # µm
DELTA_LIM = P_LIM / K0


def law(p_res=0.0, dD_f=0.0, p_f=0.0, magnitude=True):
    return dict(k0=K0, p_lim=P_LIM, delta_res=DELTA_RES, p_res=p_res, dD_f=dD_f, p_f=p_f,
                magnitude_mode=magnitude)


def run_path(open_n, open_t, prm, hist=None):
    """Drive one bond along an opening path; tractions, dissipation and D per step."""
    if hist is None:
        hist = czm_new_history(1)[0]
    n = len(open_n)
    out = np.zeros((n, 4))
    for i in range(n):
        p_n, p_t, d = czm_bond_update(open_n[i], open_t[i], prm["k0"], prm["p_lim"],
                                      prm["delta_res"], prm["p_res"], prm["dD_f"],
                                      prm["p_f"], prm["magnitude_mode"], hist)
        out[i] = p_n, p_t, d, hist[HIST_D]
    return out, hist


def ramp(a, b, n):
    """n points from a (excluded) to b (included)."""
    return np.linspace(a, b, n + 1)[1:]


def cycle_path(amplitude, n_steps, n_cycles):
    one = np.concatenate([ramp(0.0, amplitude, n_steps), ramp(amplitude, 0.0, n_steps)])
    return np.tile(one, n_cycles)


def trapezoid_work(p, x, p0=0.0, x0=0.0):
    pp = np.concatenate([[p0], p])
    xx = np.concatenate([[x0], x])
    return float(np.sum(0.5 * (pp[1:] + pp[:-1]) * np.diff(xx)))


@njit(cache=True)
def traction_controlled_cycles(amplitude, n_steps, n_cycles, k0, p_lim, delta_res, p_res,
                               dD_f, p_f, D_out):
    """Tensile traction cycled 0 -> amplitude -> 0 on one bond (quasi-static force control).

    Each step finds the opening carrying the target traction by regula falsi on trial copies
    of the history, then commits it.  Returns the 1-based failure cycle (0: survived);
    ``D_out[c]`` is the damage after cycle c.
    """
    hist = np.zeros(HIST_SIZE)
    trial = np.zeros(HIST_SIZE)
    for c in range(n_cycles):
        for half in range(2):
            for j in range(1, n_steps + 1):
                f = j / n_steps
                target = amplitude * f if half == 0 else amplitude * (1.0 - f)
                hi = czm_envelope_opening(hist[0], k0, p_lim, delta_res) * (1.0 - 1e-13)
                trial[:] = hist
                p_hi, _, _ = czm_bond_update(hi, 0.0, k0, p_lim, delta_res, p_res, dD_f,
                                             p_f, True, trial)
                if p_hi < target:  # the traction exceeds what the bond can carry
                    D_out[c:] = 1.0
                    return c + 1
                # Illinois (regula falsi) on p(opening) - target, bracketed by [lo, hi]
                lo = 0.0
                g_lo = -target
                g_hi = p_hi - target
                side = 0
                for _ in range(100):
                    if g_hi - g_lo <= 0.0:
                        break
                    mid = hi - g_hi * (hi - lo) / (g_hi - g_lo)
                    trial[:] = hist
                    p, _, _ = czm_bond_update(mid, 0.0, k0, p_lim, delta_res, p_res, dD_f,
                                              p_f, True, trial)
                    g = p - target
                    if abs(g) <= 1e-10 * amplitude:
                        hi = mid
                        break
                    if g < 0.0:
                        lo = mid
                        g_lo = g
                        if side == -1:
                            g_hi *= 0.5
                        side = -1
                    else:
                        hi = mid
                        g_hi = g
                        if side == 1:
                            g_lo *= 0.5
                        side = 1
                czm_bond_update(hi, 0.0, k0, p_lim, delta_res, p_res, dD_f, p_f, True, hist)
        D_out[c] = hist[0]
    return 0


# ----------------------------------------------------------------------------- envelope

def _envelope(delta, p_res=0.0):
    """The triangle of the paper's Fig. 9 (the reference the law's path must follow):
    k0 delta up to delta_lim, linear softening to p_res at delta_res, 0 beyond."""
    if delta <= DELTA_LIM:
        return K0 * delta
    if delta < DELTA_RES:
        return P_LIM + (p_res - P_LIM) * (delta - DELTA_LIM) / (DELTA_RES - DELTA_LIM)
    return 0.0


def test_czm_monotonic_opening_peak_and_zero_beyond_res():
    d = ramp(0.0, 1.5 * DELTA_RES, 6000)
    out, hist = run_path(d, np.zeros_like(d), law())
    i = np.argmax(out[:, 0])
    assert out[i, 0] == pytest.approx(P_LIM, rel=1e-3)
    assert d[i] == pytest.approx(DELTA_LIM, rel=1e-3)
    env = np.array([_envelope(x) for x in d])
    np.testing.assert_allclose(out[:, 0], env, rtol=1e-12, atol=1e-9)
    assert np.all(out[d >= DELTA_RES, 0] == 0.0)
    assert hist[HIST_BROKEN] == 1.0 and hist[HIST_D] == 1.0
    # Eq. 1 on the softening branch
    soft = (d > DELTA_LIM) & (d < DELTA_RES)
    np.testing.assert_allclose(out[soft, 3], (d[soft] - DELTA_LIM) / (DELTA_RES - DELTA_LIM),
                               rtol=1e-12)


def _fracture_energy_error(n, p_res=0.0, shear=False):
    d = ramp(0.0, 1.2 * DELTA_RES, n)
    z = np.zeros_like(d)
    out, _ = run_path(z if shear else d, d if shear else z, law(p_res=p_res))
    g_c = 0.5 * P_LIM * DELTA_RES + 0.5 * p_res * (DELTA_RES - DELTA_LIM)
    return out[:, 2].sum() / g_c - 1.0


def test_czm_monotonic_opening_dissipates_fracture_energy_and_converges():
    # the dissipation 0.5 dk o_{i-1} o_i sums to the area under the softening line exactly,
    # at any opening step (with the secant stiffness linear in the opening on that branch)
    errs = [_fracture_energy_error(n) for n in (150, 1500, 6000)]
    assert max(abs(e) for e in errs) < 1e-12
    # a residual traction: triangle + trapezoid area, all dissipated once broken
    assert abs(_fracture_energy_error(6000, p_res=200.0)) < 1e-3


def test_czm_secant_unloading_returns_to_zero_and_reloads_on_secant():
    d_max = 0.5 * (DELTA_LIM + DELTA_RES)
    load = ramp(0.0, d_max, 2000)
    unload = ramp(d_max, 0.0, 500)
    reload = ramp(0.0, d_max, 500)
    further = ramp(d_max, 0.9 * DELTA_RES, 500)
    d = np.concatenate([load, unload, reload, further])
    out, _ = run_path(d, np.zeros_like(d), law())
    D1 = (d_max - DELTA_LIM) / (DELTA_RES - DELTA_LIM)
    k_d = czm_strength(D1, P_LIM, 0.0) / d_max
    n1 = len(load)
    back = slice(n1, n1 + len(unload) + len(reload))
    np.testing.assert_allclose(out[back, 0], k_d * d[back], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out[back, 3], D1, rtol=1e-12)
    assert out[n1 + len(unload) - 1, 0] == 0.0
    assert np.all(out[back, 2] == 0.0)
    env = np.array([_envelope(x) for x in further])
    np.testing.assert_allclose(out[-len(further):, 0], env, rtol=1e-12)


def test_czm_pure_shear_same_as_normal():
    assert abs(_fracture_energy_error(6000, shear=True)) < 1e-3
    d_max = 0.5 * (DELTA_LIM + DELTA_RES)
    d = np.concatenate([ramp(0.0, d_max, 1000), ramp(d_max, 0.0, 300)])
    for sign in (1.0, -1.0):
        out_t, _ = run_path(np.zeros_like(d), sign * d, law())
        out_n, _ = run_path(d, np.zeros_like(d), law())
        np.testing.assert_allclose(out_t[:, 1], sign * out_n[:, 0], rtol=1e-14, atol=1e-12)
        np.testing.assert_allclose(out_t[:, 3], out_n[:, 3], rtol=1e-14)
        assert np.all(out_t[:, 0] == 0.0)


def test_czm_compression_never_damages_monotonically():
    d = ramp(0.0, -20 * DELTA_RES, 1000)
    out, hist = run_path(d, np.zeros_like(d), law())
    np.testing.assert_allclose(out[:, 0], K0 * d, rtol=1e-14)
    assert hist[HIST_D] == 0.0 and hist[HIST_BROKEN] == 0.0
    # a damaged bond still carries compression with the intact k0
    d_max = 0.5 * (DELTA_LIM + DELTA_RES)
    d = np.concatenate([ramp(0.0, d_max, 1000), ramp(d_max, -5 * DELTA_RES, 1000)])
    out, hist = run_path(d, np.zeros_like(d), law())
    neg = d < 0
    np.testing.assert_allclose(out[neg, 0], K0 * d[neg], rtol=1e-14)
    assert hist[HIST_D] == pytest.approx((d_max - DELTA_LIM) / (DELTA_RES - DELTA_LIM), rel=1e-12)


def test_czm_broken_bond_carries_nothing():
    d = np.concatenate([ramp(0.0, 1.1 * DELTA_RES, 500), ramp(1.1 * DELTA_RES, -DELTA_RES, 200)])
    prm = law(dD_f=1e-3)
    out, hist = run_path(d, 0.3 * d, prm)
    after = d >= DELTA_RES
    first = np.argmax(after)
    assert np.all(out[first:, :2] == 0.0)
    # the breaking update dissipates what was still stored, later ones nothing
    assert out[first, 2] > 0.0 and np.all(out[first + 1:, 2] == 0.0)
    assert czm_stored_energy(-DELTA_RES, 0.0, K0, P_LIM, DELTA_RES, 0.0, hist) == 0.0
    assert hist[HIST_BROKEN] == 1.0 and hist[HIST_D] == 1.0


def test_czm_plain_law_runs_no_fatigue():
    d = cycle_path(0.9 * DELTA_LIM, 50, 20)
    out, hist = run_path(d, 0.5 * d, law(dD_f=0.0))
    assert np.all(out[:, 3] == 0.0)
    np.testing.assert_allclose(out[:, 0], K0 * d, rtol=1e-14)
    assert hist[HIST_D_FATIGUE] == 0.0


# ----------------------------------------------------------------------------- fatigue

def _discrete_eq3_residual(out, prm, magnitude):
    """max |D_i - D_{i-1} - dD_f sum_c r_c (q_c,i - q_c,i-1)^+| along a computed path."""
    p_f = prm["p_f"]
    q_n = np.abs(out[:, 0]) if magnitude else np.maximum(out[:, 0], 0.0)
    q_t = np.abs(out[:, 1])
    D = out[:, 3]
    worst = 0.0
    for i in range(1, len(D)):
        pm = czm_strength(D[i], P_LIM, prm["p_res"])
        inc = 0.0
        for q in (q_n, q_t):
            if q[i] > q[i - 1] and q[i] > p_f:
                r = min(1.0, (q[i] - p_f) / (pm - p_f))
                inc += r * (q[i] - q[i - 1])
        worst = max(worst, abs(D[i] - D[i - 1] - prm["dD_f"] * inc))
    return worst


def test_czm_fatigue_eq3_holds_exactly_step_by_step():
    rng = np.random.default_rng(3)
    s = np.linspace(0.0, 30.0, 3000)
    open_n = 0.5 * DELTA_LIM * (np.sin(s) + 0.3 * np.sin(2.7 * s + 1.0))
    open_t = 0.4 * DELTA_LIM * np.sin(1.3 * s + 0.5) + 1e-6 * rng.standard_normal(s.size)
    for magnitude in (True, False):
        prm = law(p_res=50.0, dD_f=2e-4, p_f=30.0, magnitude=magnitude)
        out, hist = run_path(open_n, open_t, prm)
        assert 0.1 < hist[HIST_D] < 1.0 and hist[HIST_BROKEN] == 0.0
        assert np.all(np.diff(out[:, 3]) >= 0.0)
        assert _discrete_eq3_residual(out, prm, magnitude) < 1e-13


def _traction_failure_cycle(amplitude, dD_f, p_f=0.0, n_steps=300, n_cycles=400):
    D_out = np.zeros(n_cycles)
    fail = traction_controlled_cycles(amplitude, n_steps, n_cycles, K0, P_LIM, DELTA_RES, 0.0,
                                      dD_f, p_f, D_out)
    return fail, D_out


def test_czm_fatigue_traction_control_failure_cycle_matches_reference_and_scales():
    amplitude = 400.0
    fails = {}
    for dD_f in (6e-5, 3e-5):
        fail, D = _traction_failure_cycle(amplitude, dD_f)
        D_ref, fail_ref = ref.traction_cycles(amplitude, 400, P_LIM, 0.0, dD_f, 0.0)
        assert fail_ref >= 50 and fail > 0
        assert fail == pytest.approx(fail_ref, rel=0.02)
        np.testing.assert_allclose(D[: fail_ref - 2], D_ref[: fail_ref - 2], rtol=0.02)
        fails[dD_f] = fail
    ratio = fails[3e-5] / fails[6e-5]
    assert ratio == pytest.approx(2.0, rel=0.03)


def test_czm_fatigue_threshold_traction_control():
    p_f = 150.0
    fail, D = _traction_failure_cycle(400.0, 1e-4, p_f=p_f, n_cycles=200)
    D_ref, fail_ref = ref.traction_cycles(400.0, 200, P_LIM, 0.0, 1e-4, p_f)
    assert fail_ref >= 50
    assert fail == pytest.approx(fail_ref, rel=0.02)
    # peak traction below p_f: no damage at all
    fail, D = _traction_failure_cycle(0.95 * p_f, 1e-2, p_f=p_f, n_steps=50, n_cycles=20)
    assert fail == 0 and np.all(D == 0.0)


def test_czm_fatigue_no_damage_below_threshold_opening_control():
    p_f = 300.0
    d = cycle_path(0.99 * p_f / K0, 100, 30)
    out, hist = run_path(d, -0.5 * d, law(dD_f=0.05, p_f=p_f))
    assert np.all(out[:, 3] == 0.0) and hist[HIST_D_FATIGUE] == 0.0


def _opening_cycles_kernel(amp_n, amp_t, n_steps, n_cycles, prm):
    hist = czm_new_history(1)[0]
    D = np.empty(n_cycles)
    peaks = np.empty(n_cycles)
    one_n = cycle_path(amp_n, n_steps, 1)
    one_t = cycle_path(amp_t, n_steps, 1) if amp_t != 0.0 else np.zeros_like(one_n)
    for c in range(n_cycles):
        out, _ = run_path(one_n, one_t, prm, hist)
        D[c] = hist[HIST_D]
        peaks[c] = np.max(np.abs(out[:, 0]) + np.abs(out[:, 1]))
    return D, peaks, hist


def test_czm_fatigue_opening_control_approaches_one():
    amp = 0.75 * DELTA_LIM
    prm = law(dD_f=1e-3)
    D, peaks, hist = _opening_cycles_kernel(amp, 0.0, 300, 100, prm)
    D_ref = ref.opening_cycles(amp, 0.0, 100, K0, P_LIM, DELTA_RES, 0.0, 1e-3, 0.0)
    for n in (10, 100):
        assert D[n - 1] == pytest.approx(D_ref[n - 1], rel=0.02)
    assert D_ref[99] > 0.9
    assert hist[HIST_BROKEN] == 0.0 and D[-1] < 1.0
    assert np.all(np.diff(D) > 0.0) and np.all(np.diff(peaks) < 0.0)
    assert hist[HIST_D_FATIGUE] == pytest.approx(hist[HIST_D], rel=1e-12)


def test_czm_fatigue_normal_and_tangential_increments_add():
    amp = 0.6 * DELTA_LIM
    prm = law(dD_f=1e-3, p_f=50.0)
    D, _, _ = _opening_cycles_kernel(amp, -0.8 * amp, 300, 10, prm)
    D_ref = ref.opening_cycles(amp, -0.8 * amp, 10, K0, P_LIM, DELTA_RES, 0.0, 1e-3, 50.0)
    np.testing.assert_allclose(D, D_ref, rtol=0.02)
    D_n, _, _ = _opening_cycles_kernel(amp, 0.0, 300, 10, prm)
    assert D[-1] > D_n[-1] * 1.1


def test_czm_fatigue_converges_as_step_shrinks():
    amp = 0.75 * DELTA_LIM
    prm = law(p_res=100.0, dD_f=1e-3, p_f=100.0)
    D_ref = ref.opening_cycles(amp, 0.0, 5, K0, P_LIM, DELTA_RES, 100.0, 1e-3, 100.0)[-1]
    errs = []
    for n in (50, 100, 200, 400):
        D, _, _ = _opening_cycles_kernel(amp, 0.0, n, 5, prm)
        errs.append(abs(D[-1] / D_ref - 1.0))
    assert errs[-1] < 5e-3
    rates = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((rates > 1.7) & (rates < 2.3)), (errs, rates)


def test_czm_fatigue_compression_counts_in_magnitude_mode_only():
    amp = 600.0 / K0  # compressive traction magnitude 600 MPa, cycled from 0
    dD_f = 1e-4
    d = -cycle_path(amp, 300, 1)
    hist = czm_new_history(1)[0]
    D = []
    for _ in range(40):
        out, _ = run_path(d, np.zeros_like(d), law(dD_f=dD_f), hist)
        D.append(hist[HIST_D])
        if hist[HIST_BROKEN]:
            break
    D = np.array(D)
    D_ref, fail_ref = ref.traction_cycles(600.0, 40, P_LIM, 0.0, dD_f, 0.0, compressive=True)
    assert fail_ref > 3
    np.testing.assert_allclose(D[: fail_ref - 1], D_ref[: fail_ref - 1], rtol=0.02)
    assert abs(len(D) - fail_ref) <= 1 and hist[HIST_BROKEN] == 1.0
    # the compressive traction stays k0 * open_n while the bond is intact
    d2 = -cycle_path(amp, 300, 2)
    out, _ = run_path(d2, np.zeros_like(d2), law(dD_f=dD_f))
    np.testing.assert_allclose(out[:, 0], K0 * d2, rtol=1e-14)
    # tension mode: compressive cycles never damage
    out, hist = run_path(-cycle_path(amp, 100, 40), np.zeros(8000), law(dD_f=dD_f, magnitude=False))
    assert hist[HIST_D] == 0.0


def test_czm_fatigue_reloading_along_secant_then_envelope():
    """Fig. 9d: monotonic damage, fatigue on the secant reload, then the envelope again."""
    prm = law(dD_f=2e-4)
    d1 = 0.4 * DELTA_LIM + 0.6 * DELTA_RES
    d = np.concatenate([ramp(0.0, d1, 1500), ramp(d1, 0.0, 500), ramp(0.0, d1, 500)])
    out, hist = run_path(d, np.zeros_like(d), prm)
    D_mono = out[1499, 3]
    n2 = 2000
    # the reload damages by fatigue, so it stays below the secant of D_mono ...
    k_d = czm_strength(D_mono, P_LIM, 0.0) / d1
    assert np.all(out[n2:, 0] <= k_d * d[n2:] * (1 + 1e-12))
    assert out[-1, 3] > D_mono
    # ... and D never falls; the envelope at damage D is where the reload ends
    assert np.all(np.diff(out[:, 3]) >= 0.0)
    assert out[-1, 0] < czm_strength(out[-1, 3], P_LIM, 0.0)


# ----------------------------------------------------------------------------- energy

def _energy_balance_error(n):
    """Load-unload cycle with softening, compression, shear and fatigue; relative error."""
    s = ramp(0.0, 1.0, n)
    open_n = DELTA_RES * (0.8 * np.sin(np.pi * s) ** 2 - 0.3 * np.sin(3 * np.pi * s) ** 2)
    open_t = 0.4 * DELTA_RES * np.sin(2 * np.pi * s) * np.sin(np.pi * s)
    prm = law(p_res=50.0, dD_f=2e-4, p_f=20.0)
    out, hist = run_path(open_n, open_t, prm)
    work = trapezoid_work(out[:, 0], open_n) + trapezoid_work(out[:, 1], open_t)
    stored = czm_stored_energy(open_n[-1], open_t[-1], K0, P_LIM, DELTA_RES, 50.0, hist)
    diss = out[:, 2].sum()
    assert 0.0 < hist[HIST_D] < 1.0 and hist[HIST_D_FATIGUE] > 0.01
    assert np.all(out[:, 2] >= 0.0)
    return (work - stored - diss) / diss


def test_czm_energy_balance_over_load_unload_cycle_converges():
    errs = [abs(_energy_balance_error(n)) for n in (4000, 8000, 16000)]
    assert errs[-1] < 1e-3
    assert errs[0] > errs[1] > errs[2]


def test_czm_energy_balance_until_broken():
    d = ramp(0.0, 1.3 * DELTA_RES, 8000)
    out, hist = run_path(d, 0.5 * d, law(p_res=100.0, dD_f=1e-4))
    work = trapezoid_work(out[:, 0], d) + trapezoid_work(out[:, 1], 0.5 * d)
    assert hist[HIST_BROKEN] == 1.0
    assert out[:, 2].sum() == pytest.approx(work, rel=1e-3)


# ----------------------------------------------------------------------------- no JIT

_NOJIT_SCRIPT = r"""
import json, sys
import numpy as np
from hybrid.laws.czm import czm_bond_update, czm_stored_energy, HIST_SIZE
path = json.loads(sys.argv[1])
hist = np.zeros(HIST_SIZE)
rows = []
for dn, dt, mag in path:
    pn, pt, d = czm_bond_update(dn, dt, 1e6, 800.0, 0.002, 50.0, 1e-3, 20.0, bool(mag), hist)
    e = czm_stored_energy(dn, dt, 1e6, 800.0, 0.002, 50.0, hist)
    rows.append([pn, pt, d, e] + list(hist))
print(json.dumps(rows))
"""


def _mixed_path():
    s = np.linspace(0.0, 6.0, 120)
    open_n = 0.6 * DELTA_LIM * np.sin(s) + np.where(s > 4.5, 1.2 * DELTA_LIM, 0.0)
    open_t = 0.3 * DELTA_LIM * np.cos(2 * s)
    mag = (s < 3.0).astype(float)
    return np.column_stack([open_n, open_t, mag])


def test_czm_law_same_without_jit():
    path = _mixed_path()
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    res = subprocess.run([sys.executable, "-c", _NOJIT_SCRIPT, json.dumps(path.tolist())],
                         env=env, capture_output=True, text=True, check=True, timeout=120)
    nojit = np.array(json.loads(res.stdout))
    hist = np.zeros(HIST_SIZE)
    rows = []
    for dn, dt, mag in path:
        pn, pt, d = czm_bond_update(dn, dt, K0, P_LIM, DELTA_RES, 50.0, 1e-3, 20.0, bool(mag), hist)
        e = czm_stored_energy(dn, dt, K0, P_LIM, DELTA_RES, 50.0, hist)
        rows.append([pn, pt, d, e] + list(hist))
    jit = np.array(rows)
    assert jit[:, HIST_D + 4].max() > 0.0
    np.testing.assert_allclose(nojit, jit, rtol=1e-10, atol=1e-12)


def test_fatigue_reference_closed_form_matches_ode():
    for compressive in (False, True):
        for p_f, p_res in ((0.0, 0.0), (100.0, 0.0), (100.0, 50.0)):
            for D0 in (0.0, 0.35):
                for amplitude in (300.0, 450.0, 700.0):
                    a = ref.traction_ramp(D0, amplitude, P_LIM, p_res, 1e-3, p_f, compressive)
                    b = ref.traction_ramp_ode(D0, amplitude, P_LIM, p_res, 1e-3, p_f, compressive)
                    assert a[1] == b[1]
                    assert a[0] == pytest.approx(b[0], rel=1e-8)


def test_czm_fatigue_breaks_when_strength_falls_to_threshold():
    p_f = 100.0
    amp = 500.0 / K0
    d = -cycle_path(amp, 300, 1)
    hist = czm_new_history(1)[0]
    n = 0
    D_before = 0.0
    while not hist[HIST_BROKEN] and n < 200:
        D_before = hist[HIST_D]
        run_path(d, np.zeros_like(d), law(dD_f=1e-4, p_f=p_f), hist)
        n += 1
    _, fail_ref = ref.traction_cycles(500.0, 200, P_LIM, 0.0, 1e-4, p_f, compressive=True)
    assert fail_ref > 20 and abs(n - fail_ref) <= 1
    # the bond broke although D had not reached 1: p_max(D) reached p_f first
    assert D_before < (P_LIM - p_f) / P_LIM < 1.0 and hist[HIST_D] == 1.0


def test_czm_law_params_from_normalised_tables():
    import hybrid
    from hybrid.laws.czm import czm_law_params
    from tests.helpers import mc, rigid_case

    czm = {"between": ["wall", "wall"], "law": "czm-fatigue", "k0": K0, "p_lim": P_LIM,
           "delta_res": DELTA_RES, "dD_f": 0.05, "fatigue_mode": "tension"}
    case = hybrid.load_case(rigid_case(
        bodies=[{"name": "a", "group": "debris", "rectangle": [0.0, 0.0, 1.0, 1.0], "node_spacing": 0.5},
                {"name": "b", "group": "wall", "rectangle": [2.0, 0.0, 3.0, 1.0], "node_spacing": 0.5}],
        contacts=[mc("debris", "wall"), czm]))
    p = czm_law_params(case.contacts)
    np.testing.assert_array_equal(p["is_czm"], [False, True])
    np.testing.assert_array_equal(p["k0"], [0.0, K0])
    np.testing.assert_array_equal(p["dD_f"], [0.0, 0.05])
    np.testing.assert_array_equal(p["p_res"], [0.0, 0.0])
    np.testing.assert_array_equal(p["magnitude"], [False, False])
    assert p["bond_gap"][1] == 0.01  # the case's default, filled by load_case
