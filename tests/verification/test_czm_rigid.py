"""The cohesive law through the whole interface, between two rigid blocks (issue 5, section 4).

A rigid block of width L = 10 um is bonded on a fixed, wider one (11 bonds, one per node of
its bottom face).  Kinematic loads (velocity, velocity_table) open the bond line at a fixed
dt; force-controlled fatigue pulls a free block with a force_table.  Figures are printed
(``pytest -s``).
"""

import numpy as np
import pytest

from hybrid.laws.czm import HIST_D
from hybrid.runner import load_reactions
from tests.interface import fatigue_reference as ref
from tests.verification.czm_cases import build, rigid_line_case

L, K0, PLIM, DRES = 10.0, 1e6, 800.0, 0.002
DLIM = PLIM / K0


def _opened(vel, n, dt=1e-4, table=None, **kw):
    """Open (or shear) the line at constant velocity ``vel`` (m/s) for n steps, or along a
    velocity_table; return openings (um) and load reactions (N/m) per step, and the scene."""
    load = {"body": "up", "velocity_table": table} if table else {"body": "up", "velocity": list(vel)}
    sc = build(rigid_line_case(loads=[load], **kw))
    q0 = sc.state.comp[0]["q"][1, :2].copy()
    d, f = [], []
    for _ in range(n):
        sc.step(dt=dt)
        d.append(sc.state.comp[0]["q"][1, :2] - q0)
        f.append(load_reactions(sc.model, sc.state)[0])
    return np.array(d), np.array(f), sc


@pytest.mark.parametrize("mode", ["normal", "shear"])
def test_czm_rigid_line_peak_residual_and_fracture_energy(mode):
    c = 1 if mode == "normal" else 0
    v = [0.0, 0.01] if mode == "normal" else [0.01, 0.0]
    d, f, sc = _opened(v, 2400)  # 1e-6 um per step, to 1.2 delta_res
    k = int(np.argmax(f[:, c]))
    err_peak = f[k, c] / (PLIM * L) - 1
    err_at = d[k, c] / DLIM - 1
    diss = sc.state.iface["bond_diss"][0]
    err_g = diss / (0.5 * PLIM * DRES * L) - 1
    print(f"\n{mode}: peak {f[k, c]:.2f} N/m (err {err_peak:.2e}) at {d[k, c]:.3e} um "
          f"(err {err_at:.2e}); dissipated {diss:.4f} (err {err_g:.2e})")
    assert abs(err_peak) < 0.01 and abs(err_at) < 0.01
    beyond = d[:, c] > DRES * 1.0005
    assert beyond.sum() > 100 and np.all(f[beyond] == 0.0)
    assert abs(err_g) < 0.01
    assert np.all(sc.state.iface["bond_hist"][:, 5] == 1.0)


@pytest.mark.parametrize("mode", ["normal", "shear"])
def test_czm_rigid_line_secant_unloading(mode):
    """Opened to 0.7 delta_res (softening), then closed: the force falls along the secant
    p_max(D) / delta_max(D) to zero at zero opening; reloading climbs the same line."""
    c = 1 if mode == "normal" else 0
    v, n, dt = 0.01, 1400, 1e-4
    T = n * dt
    row = (lambda t, s: [t, 0.0, s * v]) if mode == "normal" else (lambda t, s: [t, s * v, 0.0])
    table = [row(0.0, 1), row(T, 1), row(T + 1e-12, -1), row(2 * T, -1), row(2 * T + 1e-12, 1), row(2.5 * T, 1)]
    d, f, sc = _opened(None, int(2.5 * n), dt=dt, table=table)
    D = sc.state.iface["bond_hist"][:, HIST_D]
    Dexp = (0.7 * DRES - DLIM) / (DRES - DLIM)
    assert D == pytest.approx(Dexp, rel=1e-3)
    kD = (1 - Dexp) * PLIM / (DLIM + Dexp * (DRES - DLIM))
    back = slice(n + 5, 2 * n - 5)
    np.testing.assert_allclose(f[back, c], kD * L * d[back, c], rtol=1e-3, atol=1e-6 * PLIM * L)
    assert abs(f[2 * n - 1, c]) < 1e-3 * PLIM * L  # back at zero opening, zero force
    re = slice(2 * n + 5, None)
    np.testing.assert_allclose(f[re, c], kD * L * d[re, c], rtol=1e-3, atol=1e-6 * PLIM * L)
    print(f"\n{mode}: D {D[0]:.4f} (Eq. 1: {Dexp:.4f}), secant {kD:.4g} MPa/um")


# ----------------------------------------------------------------------------------------
def _force_cycles(amp, period, n_cycles, pts=40, sign=1.0):
    """force_table: n smooth cycles F = amp L (1 - cos(2 pi t / period)) / 2 (N/m), along y."""
    t = np.linspace(0.0, n_cycles * period, n_cycles * pts + 1)
    F = sign * amp * L * 0.5 * (1 - np.cos(2 * np.pi * t / period))
    return [[float(a), 0.0, float(b)] for a, b in zip(t, F)]


def _force_run(amp, n_cycles, dD_f, p_f=0.0, mode="magnitude", sign=1.0, period=0.05, dt=2e-5,
               stop_on_break=True):
    law = "czm-fatigue"
    case = rigid_line_case(law_name=law, dD_f=dD_f, p_f=p_f, fatigue_mode=mode, damping=1200.0,
                           loads=[{"body": "up", "force_table": _force_cycles(amp, period, n_cycles, sign=sign)}])
    sc = build(case)
    n = int(round(n_cycles * period / dt))
    t_fail = None
    for _ in range(n):
        sc.step(dt=dt)
        if stop_on_break and sc.state.iface["bond_hist"][:, 5].any():
            t_fail = sc.state.t
            break
    return sc, t_fail


def _ref_fail_time(amp, dD_f, p_f, period):
    """Failure time of the quasi-static force-controlled cycles, from the closed form."""
    D, N = ref.traction_cycles(amp, 1000, PLIM, 0.0, dD_f, p_f)
    D0 = 0.0 if N == 1 else D[N - 2]
    u0 = ref.strength(D0, PLIM, 0.0) - p_f
    q = u0 / np.sqrt(1 + PLIM * dD_f) + p_f
    return (N - 1) * period + period / np.pi * np.arccos(1 - 2 * q / amp), N


@pytest.mark.slow
def test_czm_rigid_fatigue_force_control_failure_time_and_scaling():
    amp, period = 400.0, 0.05
    out = []
    for dD_f in (6e-5, 3e-5):
        t_ref, N = _ref_fail_time(amp, dD_f, 0.0, period)
        sc, t = _force_run(amp, N + 3, dD_f, period=period)
        out.append((t, t_ref))
        print(f"\ndD_f {dD_f:g}: failure at {t:.4f} us, reference {t_ref:.4f} us (cycle {N}), "
              f"err {t / t_ref - 1:.2e}")
        assert N >= 50
        assert t is not None and t == pytest.approx(t_ref, rel=0.02)
    ratio = out[1][0] / out[0][0]
    print(f"failure-time ratio for dD_f halved: {ratio:.4f} (reference {out[1][1] / out[0][1]:.4f})")
    assert ratio == pytest.approx(out[1][1] / out[0][1], rel=0.02)


def test_czm_rigid_fatigue_no_damage_below_threshold():
    sc, t = _force_run(400.0, 5, 6e-5, p_f=450.0)
    assert t is None and np.all(sc.state.iface["bond_hist"][:, HIST_D] == 0.0)


@pytest.mark.parametrize("mode", ["magnitude", "tension"])
def test_czm_rigid_fatigue_compressive_cycles(mode):
    """Blocks pressed and released 10 times: magnitude mode damages at the closed-form rate of
    compressive cycles, tension mode not at all."""
    amp, n, dD_f = 400.0, 10, 2e-4
    sc, t = _force_run(amp, n, dD_f, mode=mode, sign=-1.0, stop_on_break=False)
    D = sc.state.iface["bond_hist"][:, HIST_D]
    Dref, fail = ref.traction_cycles(amp, n, PLIM, 0.0, dD_f, 0.0, compressive=True)
    if mode == "tension":
        # compression never counts; what is left comes from the tiny tensile overshoot of each
        # dynamic release (the block rebounds by ~1e-9 um), < 1e-5 of the magnitude-mode damage
        print(f"\ntension mode: D {D.max():.3e} (largest opening {sc.state.iface['bond_hist'][:, 1].max():.2e} um)")
        assert D.max() < 1e-5 * Dref[-1]
        return
    print(f"\ncompressive cycles: D {D.mean():.5f}, reference {Dref[-1]:.5f}, err {D.mean() / Dref[-1] - 1:.2e}")
    assert fail == 0 and D.max() - D.min() < 1e-9
    assert D.mean() == pytest.approx(Dref[-1], rel=0.02)


def _opening_run(n_cycles, amp, dD_f, steps_per_ramp=400, dt=1e-4):
    v = amp / (steps_per_ramp * dt)
    T = steps_per_ramp * dt
    rows = [[0.0, 0.0, v]]
    for k in range(1, 2 * n_cycles):
        s = v if k % 2 == 0 else -v
        rows += [[k * T, 0.0, -s], [k * T + 1e-12, 0.0, s]]
    rows.append([2 * n_cycles * T, 0.0, -v])
    sc = build(rigid_line_case(law_name="czm-fatigue", dD_f=dD_f,
                               loads=[{"body": "up", "velocity_table": rows}]))
    D, peak = [], []
    fmax = 0.0
    for k in range(2 * n_cycles * steps_per_ramp):
        sc.step(dt=dt)
        # the bond's own traction: the load's reaction also carries the inertia of the block
        # at each reversal of the imposed velocity
        fmax = max(fmax, float(sc.state.iface["bond_pn"].max()))
        if (k + 1) % (2 * steps_per_ramp) == 0:
            D.append(sc.state.iface["bond_hist"][:, HIST_D].mean())
            peak.append(fmax)
            fmax = 0.0
    return np.array(D), np.array(peak)


@pytest.mark.slow
def test_czm_rigid_fatigue_opening_control():
    amp, dD_f = 0.75 * DLIM, 1e-3
    D, peak = _opening_run(100, amp, dD_f)
    Dref = ref.opening_cycles(amp, 0.0, 100, K0, PLIM, DRES, 0.0, dD_f, 0.0)
    for n in (10, 100):
        print(f"\nD after {n} cycles: {D[n - 1]:.5f}, reference {Dref[n - 1]:.5f}, err {D[n - 1] / Dref[n - 1] - 1:.2e}")
        assert D[n - 1] == pytest.approx(Dref[n - 1], rel=0.02)
    assert D[-1] < 1.0 and np.all(np.diff(D) > 0) and np.all(np.diff(peak) < 0)
