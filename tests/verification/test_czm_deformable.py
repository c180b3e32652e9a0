"""Cohesion of deformable bodies: damage convergence in dt, what a scene without (fatigue)
cohesion allocates and runs, and the double cantilever beam."""

import numpy as np
import pytest

import hybrid.interface.core as core
from hybrid.laws.czm import HIST_D, HIST_D_FATIGUE
from tests.verification.czm_cases import build, pair_case

SAFETIES = (0.4, 0.2, 0.1, 0.05)


def damage_after_loading(dt_safety, lo="fem", hi="fem", duration=3e-3):
    """Mean and max D of a FEM pair thrown apart (the bond opens, rings and fatigues)."""
    sc = build(pair_case(lo, hi, "czm-fatigue", v_hi=(4.0, 8.0), duration=duration,
                         dt_safety=dt_safety, dD_f=1e-4))
    n = 0
    while sc.state.t < duration - 1e-12:
        sc.step(dt=min(sc.state.dt, duration - sc.state.t))
        n += 1
    D = sc.state.iface["bond_hist"][:, HIST_D]
    return float(D.mean()), float(D.max()), n


def test_czm_deformable_damage_converges_with_dt():
    rows = [(s, *damage_after_loading(s)) for s in SAFETIES]
    print("\ndt_safety  steps   mean D     max D")
    for s, m, x, n in rows:
        print(f"{s:8.3f} {n:6d} {m:.6f} {x:.6f}")
    mean = np.array([r[1] for r in rows])
    diffs = np.abs(np.diff(mean))
    print("successive differences of mean D:", diffs)
    assert mean[-1] > 0.0
    assert np.all(diffs[1:] < diffs[:-1])  # Cauchy differences shrink with dt
    order = np.log2(diffs[:-1] / diffs[1:])
    err = diffs[-1] / (2.0 ** order[-1] - 1.0) / mean[-1]  # Richardson estimate at the finest dt
    print(f"observed orders {order}, estimated error of the finest run {err:.2e}")
    assert np.all(order > 0.8)  # (at least) first order, as the fatigue law's ripple counting
    assert err < 0.02


def test_czm_scene_without_cohesion_has_no_bonds(monkeypatch):
    def forbidden(*a):
        raise AssertionError("bond kernel called")

    monkeypatch.setattr(core, "bond_forces", forbidden)
    sc = build(pair_case("fem", "meshfree", "mohr-coulomb", v_hi=(3.0, -3.0), duration=1e-3))
    sc.step(50)
    assert not any(k.startswith("bond") for k in sc.state.iface)


def test_czm_without_fatigue_runs_no_fatigue_update():
    sc = build(pair_case("fem", "fem", "czm", v_hi=(8.0, 14.0), duration=3e-3))
    while sc.state.t < 3e-3:
        sc.step()
    h = sc.state.iface["bond_hist"]
    assert h[:, HIST_D].max() > 0.05  # damaged (monotonically)
    assert np.all(h[:, HIST_D_FATIGUE] == 0.0)


def dcb_case(E=2110.0, nu=0.3, h=1.0, length=16.0, spacing=0.25, v=0.05, duration=14.0):
    """Two bonded P2 FEM arms [0, length] x [-h, 0] and [0, h], opened at x = 0 by velocity
    loads on their left ends (x free).  E' G_c / p_lim^2 = 1.34 um = 5.4 element sizes;
    G_c / E' = 2.5e-5 keeps the arms' deflection small (linear beam theory applies)."""
    Ep = E / (1 - nu ** 2)
    p_lim = 10.0
    Gc = 2.5e-5 * Ep
    law = {"between": ["a", "a"], "law": "czm", "k0": 2e4, "p_lim": p_lim, "delta_res": 2 * Gc / p_lim,
           "bond_gap": 0.01, "after_break": {"mu": 0.0}}
    arm = lambda name, y0, y1: {"name": name, "group": "a", "model": "fem", "material": "m",  # noqa: E731
                                "rectangle": [0.0, y0, length, y1], "node_spacing": spacing, "element": "P2"}
    case = {"run": {"duration": duration, "dt": "auto", "dt_safety": 0.5, "output_interval": duration},
            "materials": {"m": {"model": "linear-elastic", "E": E, "nu": nu, "density": 8900.0}},
            "bodies": [arm("lo", -h, 0.0), arm("hi", 0.0, h)], "contacts": [law],
            "loads": [{"body": "lo", "edge": "left", "velocity": ["free", -v]},
                      {"body": "hi", "edge": "left", "velocity": ["free", v]}]}
    return case, Ep, Gc, h, v


@pytest.mark.slow
def test_czm_dcb_force_follows_beam_theory():
    """Once the crack has grown past a = 10 h: P = (1/a) sqrt(E' G_c h^3 / 12), i.e. with the
    opening of the load points Delta = 2 P a^3 / (3 E' I), P = sqrt(2 (E' G_c I)^1.5 /
    (3 E' I Delta)), I = h^3 / 12; P from the reaction of the opening load.

    The crack grows bond by bond, and each bond that lets go sends a wave through the arms:
    the reaction of one step scatters by +-14 % about beam theory (measured on this
    machine, and by how much depends on round-off: -19 % at one point with another build
    of the kernels), and the mean over 500 steps still swings by +-10 % with the arms'
    vibration (its sign changes every 2-3 blocks of 500 steps).  Beam theory is
    quasi-static, so P is the mean reaction over 2500 steps (a running mean of 5 blocks of
    500, about one period of that swing), compared with the theory's mean over the same
    steps."""
    from hybrid.runner import load_reactions

    case, Ep, Gc, h, v = dcb_case()
    sc = build(case)
    st = sc.state.iface
    xb = st["x"][st["bond_pt"], 0]
    I = h ** 3 / 12
    rows = []
    while sc.state.t < case["run"]["duration"]:
        t0 = sc.state.t
        P = 0.0
        for _ in range(500):
            sc.step(1)
            P += load_reactions(sc.model, sc.state)[1, 1] / 500
        broken = st["bond_hist"][:, 5] > 0
        a = float(xb[broken].max()) if broken.any() else 0.0
        Delta = v * (t0 + sc.state.t)  # 2 v t at the block's mean time
        rows.append((sc.state.t, Delta, a, P, np.sqrt(2 * (Ep * Gc * I) ** 1.5 / (3 * Ep * I * Delta)),
                     np.sqrt(Ep * Gc * I) / a if a > 0 else np.nan))
        if a >= 12.0 * h:
            break
    rows = np.array(rows)
    print("\n t us  Delta um  a um   P N/m  P(Delta)  P(a)")
    for r in rows[::8]:
        print(" ".join(f"{x:8.4f}" for x in r))
    win = 5
    kernel = np.ones(win) / win
    mean = np.column_stack([np.convolve(rows[:, c], kernel, mode="valid") for c in range(rows.shape[1])])
    mean[:, 2] = rows[win - 1:, 2]  # the crack length at the window's end
    grown = mean[mean[:, 2] >= 10.0 * h]
    assert len(grown) > 0
    err = grown[:, 3] / grown[:, 4] - 1
    print("relative error of the mean P over 2500 steps against beam theory (a >= 10 h):", err)
    assert np.all(np.abs(err) < 0.10)
