"""Law-level tests of the Mohr-Coulomb contact (hybrid.laws.mohr_coulomb), the function the
contact kernel (hybrid/kernels/contact_forces.py) calls."""

import numpy as np
import pytest

import hybrid
from hybrid.laws.mohr_coulomb import (
    MC_HIST_GAP,
    MC_HIST_SEG,
    MC_HIST_SIZE,
    mc_law_params,
    mc_new_history,
    mc_tractions,
)
from tests.helpers import mc, rigid_case

K_N = 1e6  # MPa/µm
K_T = 5e5  # MPa/µm
MU = 0.3


def slide(pen, increments, slip=0.0, c_n=0.0, v_close=0.0, fn=mc_tractions):
    """Tractions along a path of slip increments at a fixed penetration; per step
    (p_n, p_t, slip, friction dissipation), the dissipation booked as the contact kernel
    books it: the trapezoidal work of p_t minus the change of the spring's energy."""
    out = []
    p_t_old = -K_T * slip
    for ds in increments:
        p_n, p_t, s = fn(pen, slip, ds, K_N, K_T, MU, c_n, v_close)
        d = -0.5 * (p_t_old + p_t) * ds - 0.5 * K_T * (s * s - slip * slip)
        out.append((p_n, p_t, s, d))
        slip, p_t_old = s, p_t
    return np.array(out)


def test_mc_tractions_normal_penalty_damping_and_no_tension():
    pen = 2e-4
    assert mc_tractions(pen, 0.0, 0.0, K_N, K_T, MU, 0.0, 0.0)[0] == K_N * pen
    c_n = 3.0
    assert mc_tractions(pen, 0.0, 0.0, K_N, K_T, MU, c_n, 5.0)[0] == K_N * pen + c_n * 5.0
    # the damper resists separation too, as long as the pressure stays compressive
    assert mc_tractions(pen, 0.0, 0.0, K_N, K_T, MU, c_n, -5.0)[0] == K_N * pen - c_n * 5.0
    # fast separation: the damping would pull, the pressure is clipped at 0, and so is the
    # Coulomb cap: no tangential traction either
    p_n, p_t, s = mc_tractions(pen, 1e-5, 0.0, K_N, K_T, MU, c_n, -1e3)
    assert (p_n, p_t) == (0.0, 0.0) and s == 0.0


def test_mc_tractions_stick_is_elastic():
    pen = 1e-4
    cap_slip = MU * K_N * pen / K_T
    inc = np.full(100, 0.5 * cap_slip / 100)
    out = slide(pen, np.concatenate([inc, -inc]))
    s = np.cumsum(np.concatenate([inc, -inc]))
    np.testing.assert_allclose(out[:, 2], s, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(out[:, 1], -K_T * s, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(out[:, 3], 0.0, atol=1e-12 * K_T * cap_slip ** 2)
    assert abs(out[-1, 2]) < 1e-15


def test_mc_tractions_coulomb_cap_and_slip_dissipation_exact():
    pen = 1e-4
    cap = MU * K_N * pen
    cap_slip = cap / K_T
    inc = np.full(1000, 0.01 * cap_slip)
    out = slide(pen, inc)
    assert np.all(np.abs(out[:, 1]) <= cap * (1 + 1e-14))
    sliding = np.abs(out[:, 1]) >= cap * (1 - 1e-14)
    assert sliding[-1] and out[-1, 1] == pytest.approx(-cap, rel=1e-14)
    assert out[-1, 2] == pytest.approx(cap_slip, rel=1e-14)
    # once sliding, each increment dissipates mu p_n |increment|, exactly
    first = np.argmax(sliding) + 1
    np.testing.assert_allclose(out[first:, 3], cap * inc[first:], rtol=1e-12)
    assert np.all(out[:, 3] >= -1e-12 * cap * cap_slip)
    assert out[:, 3].sum() == pytest.approx(cap * (inc.sum() - cap_slip), rel=1e-3)
    # one big increment: the cap holds, the elastic slip is the cap's
    p_n, p_t, s = mc_tractions(pen, 0.0, 10 * cap_slip, K_N, K_T, MU, 0.0, 0.0)
    assert p_t == -cap and s == pytest.approx(cap_slip, rel=1e-15)
    # reversing direction: the traction changes sign through the elastic range
    out = slide(pen, np.full(300, -0.01 * cap_slip), slip=s)
    assert out[-1, 1] == pytest.approx(cap, rel=1e-14)


def test_mc_tractions_energy_balance_stick_slip_cycle():
    pen = 1e-4
    cap_slip = MU * K_N * pen / K_T
    u = 3 * cap_slip * np.sin(np.linspace(0.0, 4 * np.pi, 4001))
    out = slide(pen, np.diff(u))
    # friction dissipation = |sliding part| times the cap, summed over the sliding steps
    s = np.concatenate([[0.0], out[:, 2]])
    sliding = np.abs(np.diff(u) - np.diff(s))
    diss = out[:, 3].sum()
    assert diss > 0.0
    assert diss == pytest.approx(MU * K_N * pen * sliding.sum(), rel=1e-3)


def test_mc_tractions_same_without_jit():
    pen = 1e-4
    cap_slip = MU * K_N * pen / K_T
    inc = np.diff(2 * cap_slip * np.sin(np.linspace(0.0, 3 * np.pi, 200)))
    jit = slide(pen, inc, c_n=2.0, v_close=1.0)
    nojit = slide(pen, inc, c_n=2.0, v_close=1.0, fn=mc_tractions.py_func)
    assert np.array_equal(nojit, jit)


def test_mc_new_history_is_open():
    h = mc_new_history(3)
    assert h.shape == (3, MC_HIST_SIZE)
    assert np.all(h[:, MC_HIST_SEG] == -1.0) and np.all(h[:, MC_HIST_GAP] == -1.0)
    assert np.count_nonzero(h) == 6


def test_mc_law_params_from_normalised_tables():
    czm = {"between": ["wall", "wall"], "law": "czm", "k0": 2e6, "p_lim": 500.0,
           "delta_res": 0.01, "after_break": {"mu": 0.5}}
    case = hybrid.load_case(rigid_case(
        bodies=[{"name": "a", "group": "debris", "rectangle": [0.0, 0.0, 1.0, 1.0], "node_spacing": 0.5},
                {"name": "b", "group": "wall", "rectangle": [2.0, 0.0, 3.0, 1.0], "node_spacing": 0.5}],
        contacts=[mc("debris", "wall", k_n=3e5, mu=0.2, damping=0.1), czm]))
    p = mc_law_params(case.contacts)
    np.testing.assert_array_equal(p["k_n"], [3e5, 2e6])
    np.testing.assert_array_equal(p["k_t"], [3e5, 2e6])  # k_t defaults to k_n, after-break to k0
    np.testing.assert_array_equal(p["mu"], [0.2, 0.5])
    np.testing.assert_array_equal(p["damping"], [0.1, 0.0])
    assert mc_law_params([])["k_n"].shape == (0,)
