"""Law-level tests of the Mohr-Coulomb contact (hybrid.interface.laws.mohr_coulomb)."""

import numpy as np
import pytest

from hybrid.interface.laws.mohr_coulomb import (
    MC_HIST_SIZE,
    MC_HIST_SLIP,
    mc_contact,
    mc_damping_power,
    mc_stored_energy,
)

K_N = 1e6  # MPa/µm
K_T = 5e5  # MPa/µm
MU = 0.3


def slide(pen, increments, hist=None, c_n=0.0, v_n=0.0, fn=mc_contact):
    if hist is None:
        hist = np.zeros(MC_HIST_SIZE)
    out = np.array([fn(pen, ds, K_N, K_T, MU, c_n, v_n, hist) for ds in increments])
    return out, hist


def test_mc_contact_no_contact_returns_zeros_and_resets():
    hist = np.array([1e-4])
    p_n, p_t, d = mc_contact(-1e-3, 1e-4, K_N, K_T, MU, 0.0, 0.0, hist)
    assert (p_n, p_t) == (0.0, 0.0)
    assert hist[MC_HIST_SLIP] == 0.0
    # the elastic tangential energy released by the reset is reported as dissipated
    assert d == pytest.approx(0.5 * K_T * 1e-8, rel=1e-14)
    assert mc_contact(0.0, 0.0, K_N, K_T, MU, 0.0, 0.0, hist) == (0.0, 0.0, 0.0)
    assert mc_stored_energy(-1e-3, K_N, K_T, hist) == 0.0


def test_mc_contact_normal_penalty_damping_and_no_tension():
    hist = np.zeros(MC_HIST_SIZE)
    pen = 2e-4
    assert mc_contact(pen, 0.0, K_N, K_T, MU, 0.0, 0.0, hist)[0] == pytest.approx(K_N * pen)
    c_n = 3.0
    assert mc_contact(pen, 0.0, K_N, K_T, MU, c_n, 5.0, hist)[0] == pytest.approx(K_N * pen + c_n * 5.0)
    # fast separation: the damping would pull, the pressure is clipped at 0
    p_n = mc_contact(pen, 0.0, K_N, K_T, MU, c_n, -1e3, hist)[0]
    assert p_n == 0.0
    assert mc_damping_power(pen, K_N, p_n, -1e3) == pytest.approx(K_N * pen * 1e3)
    p_n = mc_contact(pen, 0.0, K_N, K_T, MU, c_n, 5.0, hist)[0]
    assert mc_damping_power(pen, K_N, p_n, 5.0) == pytest.approx(c_n * 25.0)


def test_mc_contact_stick_is_elastic():
    pen = 1e-4
    cap_slip = MU * K_N * pen / K_T
    inc = np.full(100, 0.5 * cap_slip / 100)
    out, hist = slide(pen, np.concatenate([inc, -inc]))
    s = np.cumsum(np.concatenate([inc, -inc]))
    np.testing.assert_allclose(out[:, 1], -K_T * s, rtol=1e-12, atol=1e-12)
    assert np.all(out[:, 2] == 0.0)
    assert abs(hist[MC_HIST_SLIP]) < 1e-15


def test_mc_contact_coulomb_cap_and_slip_dissipation_exact():
    pen = 1e-4
    p_n = K_N * pen
    cap = MU * p_n
    cap_slip = cap / K_T
    inc = np.full(1000, 0.01 * cap_slip)
    out, hist = slide(pen, inc)
    assert np.all(np.abs(out[:, 1]) <= cap * (1 + 1e-14))
    sliding = np.abs(out[:, 1]) >= cap * (1 - 1e-14)
    assert sliding[-1] and out[-1, 1] == pytest.approx(-cap, rel=1e-14)
    assert hist[MC_HIST_SLIP] == pytest.approx(cap_slip, rel=1e-14)
    # once sliding, each increment dissipates mu p_n |increment|, exactly
    first = np.argmax(sliding) + 1
    np.testing.assert_allclose(out[first:, 2], cap * inc[first:], rtol=1e-12)
    total_slide = inc.sum() - cap_slip
    assert out[:, 2].sum() == pytest.approx(cap * total_slide, rel=1e-12)
    # one big increment: the cap holds, the sliding part is dissipated
    hist = np.zeros(MC_HIST_SIZE)
    p_n1, p_t, d = mc_contact(pen, 10 * cap_slip, K_N, K_T, MU, 0.0, 0.0, hist)
    assert p_t == pytest.approx(-cap) and d == pytest.approx(cap * 9 * cap_slip, rel=1e-12)
    # reversing direction: the traction changes sign through the elastic range
    out, _ = slide(pen, np.full(300, -0.01 * cap_slip), hist)
    assert out[-1, 1] == pytest.approx(cap, rel=1e-14)


def test_mc_contact_energy_balance_stick_slip_cycle():
    pen = 1e-4
    cap_slip = MU * K_N * pen / K_T
    u = 3 * cap_slip * np.sin(np.linspace(0.0, 4 * np.pi, 4001))
    out, hist = slide(pen, np.diff(u))
    p_t = np.concatenate([[0.0], out[:, 1]])
    # work done on the contact by the slipping side: -p_t du (trapezoid)
    work = -np.sum(0.5 * (p_t[1:] + p_t[:-1]) * np.diff(u))
    stored = 0.5 * K_T * hist[MC_HIST_SLIP] ** 2
    diss = out[:, 2].sum()
    assert diss > 0.0
    assert (work - stored - diss) / diss == pytest.approx(0.0, abs=1e-5)
    assert mc_stored_energy(pen, K_N, K_T, hist) == pytest.approx(stored + 0.5 * K_N * pen ** 2)


def test_mc_contact_same_without_jit():
    pen = 1e-4
    cap_slip = MU * K_N * pen / K_T
    inc = np.diff(2 * cap_slip * np.sin(np.linspace(0.0, 3 * np.pi, 200)))
    jit, _ = slide(pen, inc, c_n=2.0, v_n=1.0)
    nojit, _ = slide(pen, inc, c_n=2.0, v_n=1.0, fn=mc_contact.py_func)
    np.testing.assert_allclose(nojit, jit, rtol=1e-14, atol=0.0)
    hist = np.array([1e-5])
    assert mc_stored_energy.py_func(pen, K_N, K_T, hist) == mc_stored_energy(pen, K_N, K_T, hist)
