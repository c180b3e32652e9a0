"""Critical step of FEM bodies: from the largest eigenvalue of M^-1 K."""

import numpy as np
import pytest

from fem_cases import body, build, step


def _amplification(c, factor, steps=400):
    st = c.init_state()
    rng = np.random.default_rng(1)
    st["node_x"] += 1e-4 * rng.standard_normal(st["node_x"].shape)
    dt = factor * 2.0 / np.sqrt(c.omega2_bulk())
    c.compute_forces(st, 0.0)
    u0 = np.abs(st["node_x"] - c.node_X).max()
    t, umax = 0.0, 0.0
    for _ in range(steps):
        t = step(c, st, dt, t)
        umax = max(umax, np.abs(st["node_x"] - c.node_X).max())
    return umax / u0


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_fem_free_body_bounded_below_and_divergent_above_critical_step(element):
    c = build([body([0, 0, 3, 2], 0.5, element, options={"grade_edge": "left",
                                                          "grade_ratio": 1.3})])
    assert _amplification(c, 0.95) < 5.0
    assert _amplification(c, 1.05) > 1e6


def test_fem_critical_step_scales_with_mesh_size_and_wave_speed():
    w1 = np.sqrt(build([body([0, 0, 4, 2], 0.5)]).omega2_bulk())
    w2 = np.sqrt(build([body([0, 0, 4, 2], 0.25)]).omega2_bulk())
    assert w2 / w1 == pytest.approx(2.0, rel=0.02)
    stiff = dict(model="linear-elastic", E=4 * 2110.0, nu=0.3, density=8900.0)
    w3 = np.sqrt(build([body([0, 0, 4, 2], 0.5)], material=stiff).omega2_bulk())
    assert w3 / w1 == pytest.approx(2.0, rel=1e-9)  # omega ~ c_p / h, c_p ~ sqrt(E)
