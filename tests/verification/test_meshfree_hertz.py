"""Hertz 2D: a rigid 2000-sided cylinder pressed on a meshfree block (through the scene).

The pressure is read from the interface's per-group normal forces over their tributary
lengths (the block's boundary points are the node side); the half-width from the second
moment of the contact forces (see `hybrid.verify.meshfree.contact_measure`).
"""

import numpy as np
import pytest

from hybrid.verify.meshfree import hertz


def _check(r):
    assert r["force_ratio"] == pytest.approx(1.0, abs=0.01)  # at rest: contact carries P
    assert r["a_ratio"] == pytest.approx(1.0, abs=0.05)
    assert r["p_ratio"] == pytest.approx(1.0, abs=0.10)
    # the pressure profile follows p0 sqrt(1 - x^2 / a^2) inside the contact
    a_h, p0 = r["a"] / r["a_ratio"], r["p_max"] / r["p_ratio"]
    inner = np.abs(r["x"]) < 0.8 * a_h
    exact = p0 * np.sqrt(1 - (r["x"][inner] / a_h) ** 2)
    assert np.abs(r["p"][inner] - exact).max() < 0.1 * p0


def test_meshfree_hertz_half_width_and_peak_pressure():
    _check(hertz(0.25, duration=0.2))  # a / h = 4, 2 145 nodes


@pytest.mark.slow
def test_meshfree_hertz_fine():
    _check(hertz(0.1))  # a / h = 10, 13 041 nodes
