"""P-wave: a pulse along a strip on rollers travels at sqrt((lambda + 2 mu) / rho)."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "fem"))
from fem_cases import body, build, load, step  # noqa: E402

LENGTH, HEIGHT, TAU = 60.0, 1.0, 0.02  # µm, µm, µs (pulse: 11 µm long)


def _arrival_speed(element, h, rollers=True, E=2110.0, nu=0.3, rho=8900.0):
    mat = dict(model="linear-elastic", E=E, nu=nu, density=rho)
    rows = [[0.0, 0.0, "free"], [TAU / 2, 1.0, "free"], [TAU, 0.0, "free"]]
    loads = [load(0, "left", "velocity_table", rows)]
    if rollers:
        loads += [load(1, "top", "fix", ["y"]), load(2, "bottom", "fix", ["y"])]
    c = build([body([0, 0, LENGTH, HEIGHT], h, element)], loads, material=mat)
    st = c.init_state()
    dt = 0.9 * 2 / np.sqrt(c.omega2_bulk())
    X = c.node_X
    probes = [np.flatnonzero(np.isclose(X[:, 0], xp) & np.isclose(X[:, 1], 0.0))[0]
              for xp in (15.0, 45.0)]
    t, hist = 0.0, []
    c.compute_forces(st, 0.0)
    while t < 0.95 * LENGTH / np.sqrt(E / rho * 1e6) + TAU:
        t = step(c, st, dt, t)
        hist.append([t] + [st["node_v"][p, 0] for p in probes])
    hist = np.array(hist)
    times = []
    for k in (1, 2):
        i = int(np.argmax(hist[:, k]))
        y0, y1, y2 = hist[i - 1:i + 2, k]  # parabola through the peak
        times.append(hist[i, 0] + 0.5 * dt * (y0 - y2) / (y0 - 2 * y1 + y2))
    return 30.0 / (times[1] - times[0])


@pytest.mark.parametrize("element,h", [("P1", 0.25), ("P2", 0.5), ("Q1", 0.25)])
def test_fem_pwave_travels_at_the_dilatational_speed(element, h):
    E, nu, rho = 5000.0, 0.25, 7800.0
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    c_p = np.sqrt((lam + 2 * mu) / (rho * 1e-6))
    assert _arrival_speed(element, h, E=E, nu=nu, rho=rho) == pytest.approx(c_p, rel=0.01)


def test_fem_pwave_cobalt_numbers_564_9_m_per_s():
    assert _arrival_speed("P1", 0.25) == pytest.approx(564.9, rel=0.01)


def test_fem_pwave_without_rollers_is_slower_like_a_plate():
    c_plate = np.sqrt(2110.0 / (1 - 0.3 ** 2) / 8.9e-3)  # 510.4 m/s
    v = _arrival_speed("P1", 0.25, rollers=False)
    assert v < 0.97 * 564.9
    assert v == pytest.approx(c_plate, rel=0.03)
