"""Hertz 2D: a rigid 1000-sided cylinder pressed on an FEM block (through the scene)."""

import pytest

pytest.importorskip("hybrid.scene")
from hybrid.fem.verify import hertz  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("element", ["P1", "Q1", "P2"])
def test_fem_hertz_contact_half_width_and_peak_pressure(element):
    r = hertz(element, 0.08 if element == "P2" else 0.04)
    assert r["force_ratio"] == pytest.approx(1.0, abs=0.01)  # at rest
    assert r["a_ratio"] == pytest.approx(1.0, abs=0.05)
    assert r["p_ratio"] == pytest.approx(1.0, abs=0.10)
