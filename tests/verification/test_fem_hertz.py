"""Hertz 2D: a rigid 1000-sided cylinder pressed on an FEM block (through the scene).

Quick versions (default suite, about 10 s for the three elements): the coarsest resolution
of benchmarks/fem_work_precision.py, 4-5 nodes across the contact half-width (0.74 µm);
the fine ones are slow.
"""

import pytest

pytest.importorskip("hybrid.scene")
from hybrid.verify.fem import hertz  # noqa: E402


def _check(r):
    assert r["force_ratio"] == pytest.approx(1.0, abs=0.01)  # at rest
    assert r["a_ratio"] == pytest.approx(1.0, abs=0.05)
    assert r["p_ratio"] == pytest.approx(1.0, abs=0.10)


@pytest.mark.parametrize("element,h", [("P1", 0.16), ("Q1", 0.16), ("P2", 0.32)])
def test_fem_hertz_coarse_contact_half_width_and_peak_pressure(element, h):
    _check(hertz(element, h))


@pytest.mark.slow
@pytest.mark.parametrize("element", ["P1", "Q1", "P2"])
def test_fem_hertz_contact_half_width_and_peak_pressure(element):
    _check(hertz(element, 0.08 if element == "P2" else 0.04))
