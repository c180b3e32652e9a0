"""Verification of the rigid DEM against analytic impacts (foundation issue, item 9)."""

import numpy as np
import pytest

from hybrid.verify.impacts import flat_impact, oblique_impact


def _flat_impact(**kw):
    return flat_impact(**kw)


def test_flat_impact_absolute_numbers():
    """a = 10 µm, rho = 2700 kg/m^3, k_n = 1e6 MPa/µm: t_c = pi sqrt(m / (k_n a)) = 5.16e-4 µs."""
    r = _flat_impact(a=10.0, rho=2700.0, k_n=1e6, v0=1.0, dt_safety=0.05)
    assert r["duration"] == pytest.approx(5.16e-4, rel=2e-3)  # paper-unit value, 3 digits
    assert r["duration"] == pytest.approx(np.pi * np.sqrt(0.27 / 1e7), rel=0.02)
    assert r["rebound"] == pytest.approx(1.0, rel=0.005)
    assert r["ke_drift"] < 0.005
    assert r["ledger_error"] < 0.005


@pytest.mark.parametrize("a,rho,k_n,v0", [(4.0, 8900.0, 3e5, 2.0), (1.0, 27.0, 1e7, 0.5)])
def test_flat_impact_duration_rebound_energy(a, rho, k_n, v0):
    r = _flat_impact(a=a, rho=rho, k_n=k_n, v0=v0, dt_safety=0.05)
    assert r["duration_exact"] == pytest.approx(np.pi * np.sqrt(rho * 1e-6 * a * a / (k_n * a)))
    assert r["duration"] == pytest.approx(r["duration_exact"], rel=0.02)
    assert r["rebound"] == pytest.approx(v0, rel=0.005)
    assert r["ke_drift"] < 0.005


def test_flat_impact_same_across_seam():
    """The same collision straddling the periodic seam and in the middle of the domain."""
    mid = _flat_impact(a=10.0, rho=2700.0, k_n=1e6, v0=1.0, dt_safety=0.05, x0=45.0, period=100.0)
    seam = _flat_impact(a=10.0, rho=2700.0, k_n=1e6, v0=1.0, dt_safety=0.05, x0=95.0, period=100.0)
    assert seam["duration"] == pytest.approx(mid["duration"], rel=1e-6)
    assert seam["rebound"] == pytest.approx(mid["rebound"], rel=1e-6)


def _oblique(theta_deg, mu, **kw):
    return oblique_impact(theta_deg, mu, **kw)


@pytest.mark.parametrize("theta", [45.0, 60.0, 75.0])
def test_oblique_impact_gross_sliding(theta):
    """Chung & Ooi (2011) test 4 in 2D: a 64-gon disc, elastic, mu = 0.1 (gross sliding)."""
    mu = 0.1
    r = _oblique(theta, mu)
    e = r["u"][1] / r["vn"]  # normal restitution measured (elastic: ~1)
    assert e == pytest.approx(1.0, abs=0.01)
    assert np.tan(np.radians(theta)) >= 3 * mu * (1 + e)
    et = r["u"][0] / r["vt"]
    assert et == pytest.approx(1 - mu * (1 + e) / np.tan(np.radians(theta)), rel=0.03)
    spin = -r["u"][2]  # moving +x, friction spins the disc clockwise (negative omega)
    assert spin == pytest.approx(2 * mu * (1 + e) * r["vn"] / r["radius"], rel=0.03)


def test_oblique_impact_same_across_seam():
    mid = _oblique(60.0, 0.1, x0=50.0, period=100.0)
    seam = _oblique(60.0, 0.1, x0=99.9, period=100.0)
    np.testing.assert_allclose(seam["u"], mid["u"], rtol=1e-6, atol=1e-9)
