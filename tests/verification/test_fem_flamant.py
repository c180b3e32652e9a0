"""Flamant: a block under the exact boundary tractions of a line load; stress convergence."""

import numpy as np
import pytest

from hybrid.verify.fem import flamant, flamant_stress


def test_fem_flamant_field_is_the_textbook_one():
    # below the load: sigma_yy = -2 P / (pi d), at 45 degrees sigma_rr = -2 P cos / (pi r)
    sxx, syy, sxy = flamant_stress(np.array(0.0), np.array(-2.0), 10.0)
    assert syy == pytest.approx(-10.0 / np.pi) and sxx == 0.0 and sxy == 0.0
    x = y = np.sqrt(0.5)
    s = np.array(flamant_stress(np.array(x), np.array(-y), 10.0))
    srr = s[0] * 0.5 + s[1] * 0.5 - s[2]  # e_r = (x, -y)
    assert srr == pytest.approx(-2 * 10.0 * np.cos(np.pi / 4) / np.pi)


@pytest.mark.parametrize("element,hs,order", [
    ("P1", (0.25, 0.125, 0.0625, 0.03125), 1.0),
    ("Q1", (0.25, 0.125, 0.0625, 0.03125), 1.0),
    ("P2", (0.25, 0.125, 0.0625), 2.0),
])
def test_fem_flamant_stress_error_converges_at_the_element_order(element, hs, order):
    err = np.array([flamant(element, h)["error"] for h in hs])
    rates = np.log2(err[:-1] / err[1:])
    assert np.all(rates > 0.75 * order)
    assert rates[-1] == pytest.approx(order, abs=0.12 * order)
    assert err[-1] < (0.05 if order == 1 else 0.005)
