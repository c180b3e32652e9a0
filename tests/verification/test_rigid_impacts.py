"""Verification of the rigid DEM against analytic impacts (foundation issue, item 9)."""

import numpy as np
import pytest

import hybrid
from hybrid.integrate import energies
from tests.helpers import crossing_time, mc, rigid_case


def _flat_impact(a, rho, k_n, v0, dt_safety, spacing=None, x0=0.0, period=None):
    spacing = spacing or a / 10
    t_c = np.pi * np.sqrt(rho * 1e-6 * a * a / (k_n * a))
    gap0 = min(0.05 * spacing, 0.5 * v0 * t_c)
    wall_x = (x0 - a, x0 + 2 * a) if period is None else (0.0, period)
    case = rigid_case(
        bodies=[
            {"name": "wall", "group": "wall", "rectangle": [wall_x[0], -a / 2, wall_x[1], 0.0],
             "node_spacing": spacing, "fixed": True},
            {"name": "block", "group": "debris", "rectangle": [x0, gap0, x0 + a, gap0 + a],
             "node_spacing": spacing, "velocity": [0.0, -v0]},
        ],
        contacts=[mc("debris", "wall", k_n=k_n, mu=0.3)],
        duration=1.0, dt_safety=dt_safety, density=rho, periodic_x=period)
    sc = hybrid.build_scene(case)
    m, s = sc.model, sc.state
    rig = m.component("rigid")
    ts, ys, vy = [0.0], [s.comp[0]["q"][1, 1] - a / 2], []
    e0 = energies(m, s)["kinetic"]
    t_end = None
    while True:
        sc.step()
        ts.append(s.t)
        ys.append(s.comp[0]["q"][1, 1] - a / 2)
        if ys[-1] > gap0 and s.comp[0]["u"][1, 1] > 0:
            t_end = s.t
            break
        assert s.step < 200000
    t, y = np.array(ts), np.array(ys)
    cross = crossing_time(t, y, 0.0)
    return {
        "duration": cross[1] - cross[0],
        "rebound": s.comp[0]["u"][1, 1],
        "ke_drift": abs(energies(m, s)["kinetic"] - e0) / e0,
        "ledger": abs(energies(m, s)["error"]),
        "mass": rig.mass[1, 0],
        "state": s, "model": m,
    }


def test_flat_impact_absolute_numbers():
    """a = 10 µm, rho = 2700 kg/m^3, k_n = 1e6 MPa/µm: t_c = pi sqrt(m / (k_n a)) = 5.16e-4 µs."""
    r = _flat_impact(a=10.0, rho=2700.0, k_n=1e6, v0=1.0, dt_safety=0.05)
    assert r["duration"] == pytest.approx(5.16e-4, rel=2e-3)  # paper-unit value, 3 digits
    assert r["duration"] == pytest.approx(np.pi * np.sqrt(0.27 / 1e7), rel=0.02)
    assert r["rebound"] == pytest.approx(1.0, rel=0.005)
    assert r["ke_drift"] < 0.005
    assert r["ledger"] < 0.005


@pytest.mark.parametrize("a,rho,k_n,v0", [(4.0, 8900.0, 3e5, 2.0), (1.0, 27.0, 1e7, 0.5)])
def test_flat_impact_duration_rebound_energy(a, rho, k_n, v0):
    r = _flat_impact(a=a, rho=rho, k_n=k_n, v0=v0, dt_safety=0.05)
    t_c = np.pi * np.sqrt(r["mass"] / (k_n * a))
    assert r["duration"] == pytest.approx(t_c, rel=0.02)
    assert r["rebound"] == pytest.approx(v0, rel=0.005)
    assert r["ke_drift"] < 0.005


def test_flat_impact_same_across_seam():
    """The same collision straddling the periodic seam and in the middle of the domain."""
    mid = _flat_impact(a=10.0, rho=2700.0, k_n=1e6, v0=1.0, dt_safety=0.05, x0=45.0, period=100.0)
    seam = _flat_impact(a=10.0, rho=2700.0, k_n=1e6, v0=1.0, dt_safety=0.05, x0=95.0, period=100.0)
    assert seam["duration"] == pytest.approx(mid["duration"], rel=1e-6)
    assert seam["rebound"] == pytest.approx(mid["rebound"], rel=1e-6)


def _oblique(theta_deg, mu, x0=50.0, period=None, v=1.0, radius=5.0, spacing=0.1, dt_safety=0.05):
    th = np.radians(theta_deg)
    vn, vt = v * np.cos(th), v * np.sin(th)
    gap0 = 0.02
    wall = [0.0, -2.0, period, 0.0] if period else [x0 - 30.0, -2.0, x0 + 30.0, 0.0]
    case = rigid_case(
        bodies=[
            {"name": "wall", "group": "wall", "rectangle": wall, "node_spacing": spacing, "fixed": True},
            {"name": "disc", "group": "debris", "disc": {"center": [x0, radius + gap0], "radius": radius, "sides": 64},
             "node_spacing": spacing, "velocity": [vt, -vn]},
        ],
        contacts=[mc("debris", "wall", k_n=1e6, mu=mu)], duration=1.0, dt_safety=dt_safety,
        periodic_x=period)
    sc = hybrid.build_scene(case)
    s = sc.state
    R_face = radius * np.cos(np.pi / 64)
    while True:
        sc.step()
        u = s.comp[0]["u"][1]
        if s.comp[0]["q"][1, 1] > R_face + gap0 and u[1] > 0:
            break
        assert s.step < 100000
    u = s.comp[0]["u"][1]
    return {"vn": vn, "vt": vt, "u": u.copy(), "radius": radius, "q": s.comp[0]["q"][1].copy()}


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
