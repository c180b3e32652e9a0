"""Sliding to rest under Coulomb friction, and the tightness of the critical step estimate."""

import numpy as np
import pytest

import hybrid
from hybrid.integrate import energies
from tests.helpers import mc, rigid_case


def _pressed_block(N, mu, v0=0.0, a=10.0, spacing=1.0, k_n=1e6, dt=None, dt_safety=0.1):
    pen = N / (k_n * a)  # start at the equilibrium penetration
    case = rigid_case(
        bodies=[
            {"name": "floor", "group": "wall", "rectangle": [-20.0, -5.0, 60.0, 0.0],
             "node_spacing": spacing, "fixed": True},
            {"name": "block", "group": "debris", "rectangle": [0.0, -pen, a, a - pen],
             "node_spacing": spacing, "velocity": [v0, 0.0]},
        ],
        contacts=[mc("debris", "wall", k_n=k_n, mu=mu)],
        loads=[{"body": "block", "force": [0.0, -N]}],
        duration=1.0, dt="auto" if dt is None else dt, dt_safety=dt_safety)
    return hybrid.build_scene(case)


@pytest.mark.parametrize("N,mu,v0", [(100.0, 0.3, 1.0), (500.0, 0.1, 2.0)])
def test_sliding_block_stop_distance(N, mu, v0):
    sc = _pressed_block(N, mu, v0)
    s = sc.state
    m = sc.model.component("rigid").mass[1, 0]
    x0 = s.comp[0]["q"][1, 0]
    while s.comp[0]["u"][1, 0] > 0.0:
        sc.step()
        assert s.step < 100000
    expected = m * v0 ** 2 / (2 * mu * N)
    assert s.comp[0]["q"][1, 0] - x0 == pytest.approx(expected, rel=0.02)


def _amplitude_growth(factor, mu):
    sc = _pressed_block(200.0, mu)
    dt_c = sc.critical_dt()
    sc2 = _pressed_block(200.0, mu, dt=factor * dt_c)
    s = sc2.state
    # a small perturbation of the vertical velocity seeds every mode
    s.comp[0]["u"][1, 1] = 1e-4
    s.comp[0]["u"][1, 2] = 1e-6
    e0 = energies(sc2.model, s)["kinetic"] + 1e-30
    emax = e0
    for _ in range(3000):
        sc2.step()
        emax = max(emax, energies(sc2.model, s)["kinetic"])
        if not np.isfinite(emax) or emax > 1e6 * e0:
            break
    return emax / e0, dt_c


def test_critical_step_tight_on_closed_contact():
    """Frictionless: bounded at 0.9 x the estimate, divergent at 1.2 x."""
    g09, dtc = _amplitude_growth(0.9, mu=0.0)
    g12, _ = _amplitude_growth(1.2, mu=0.0)
    m = 2700e-6 * 100.0
    assert dtc == pytest.approx(2.0 / np.sqrt(1e6 * 10.0 / m), rel=1e-6)  # k = k_n a, body mass
    assert g09 < 10.0
    assert g12 > 1e6


def test_critical_step_with_friction_is_stable_at_09():
    g09, _ = _amplitude_growth(0.9, mu=0.3)
    assert g09 < 10.0
