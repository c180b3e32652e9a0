"""FEM component: boundary view, periodic join, loads, the errors only the mesh tells,
isolation from scikit-fem."""

import os
import subprocess
import sys

import numpy as np
import pytest

from fem_cases import body, build, lame, load, step
from hybrid.errors import CaseError
from hybrid.fem import relax


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_fem_boundary_is_closed_and_counter_clockwise(element):
    c = build([body([0, 0, 4, 2], 0.5, element)])
    segs = c.boundary_segments
    x = c.node_X[c.boundary_node]
    # every boundary point starts exactly one segment and ends one: a closed chain
    assert np.array_equal(np.sort(segs[:, 0]), np.arange(c.n_boundary))
    assert np.array_equal(np.sort(segs[:, 1]), np.arange(c.n_boundary))
    a, b = x[segs[:, 0]], x[segs[:, 1]]
    area = 0.5 * np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])
    assert area == pytest.approx(8.0, rel=1e-12)  # positive: counter-clockwise
    assert c.boundary_length.sum() == pytest.approx(12.0, rel=1e-12)
    assert np.all(c.boundary_inv_mass > 0)


def test_fem_p2_boundary_has_consistent_tributary_lengths():
    c = build([body([0, 0, 1, 1], 0.5, "P2")])
    x = c.node_X[c.boundary_node]
    mid_bottom = np.flatnonzero(np.isclose(x[:, 1], 0) & np.isclose(x[:, 0], 0.25))
    corner_bottom = np.flatnonzero(np.isclose(x[:, 1], 0) & np.isclose(x[:, 0], 0.5))
    assert c.boundary_length[mid_bottom] == pytest.approx(2 * 0.5 / 3)
    assert c.boundary_length[corner_bottom] == pytest.approx(0.5 / 6 * 2)


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_fem_periodic_body_has_two_open_chains_closed_across_the_seam(element):
    c = build([body([0, 0, 10, 2], 0.5, element)], periodic_x=10.0)
    x = c.node_X[c.boundary_node]
    assert x[:, 0].max() < 10.0 - 1e-9  # right edge joined to the left
    segs = c.boundary_segments
    d = x[segs[:, 1]] - x[segs[:, 0]]
    d[:, 0] -= 10.0 * np.round(d[:, 0] / 10.0)
    assert np.all(np.abs(d[:, 1]) < 1e-12)  # only top and bottom faces, no end faces
    assert np.all(np.linalg.norm(d, axis=1) < 0.51)
    top = x[segs[:, 0], 1] > 1.0
    assert np.all(d[top, 0] < 0) and np.all(d[~top, 0] > 0)  # material on the left
    assert c.boundary_length.sum() == pytest.approx(20.0, rel=1e-12)


@pytest.mark.parametrize("element", ["P1", "P2"])
def test_fem_periodic_strip_under_uniform_load_has_no_edge_effect(element):
    lam, mu = lame()
    loads = [load(0, "top", "fix", ["x", "y"]), load(1, "bottom", "pressure", 5.0)]
    c = build([body([0, 0, 6, 2], 0.4, element, options={"grade_edge": "bottom",
                                                           "grade_ratio": 1.2})],
              loads, periodic_x=6.0)
    st = c.init_state()
    relax(c, st, damping="auto", tol=1e-11)
    s = np.concatenate([g.reshape(-1, 4) for g in c.gauss_stress(st)])
    # uniaxial strain: syy = -p, sxx = szz = lam / (lam + 2 mu) syy, everywhere
    assert np.allclose(s[:, 1], -5.0, rtol=0, atol=1e-8)
    assert np.allclose(s[:, 0], -5.0 * lam / (lam + 2 * mu), rtol=0, atol=1e-8)
    assert np.allclose(s[:, 2], 0.0, atol=1e-8)
    u = st["node_x"] - c.node_X
    assert np.abs(u[:, 0]).max() < 1e-12
    assert st["load_reaction"][1] == pytest.approx([0.0, 30.0], abs=1e-9)
    assert st["load_reaction"][0] == pytest.approx([0.0, -30.0], abs=1e-7)


def test_fem_non_periodic_strip_shows_the_edge_effect_the_periodic_one_avoids():
    loads = [load(0, "top", "fix", ["x", "y"]), load(1, "bottom", "pressure", 5.0)]
    c = build([body([0, 0, 6, 2], 0.4, "P1")], loads)
    st = c.init_state()
    relax(c, st, damping="auto", tol=1e-10)
    s = c.gauss_stress(st)[0].reshape(-1, 4)
    assert np.abs(s[:, 1] + 5.0).max() > 0.1


def test_fem_velocity_table_moves_the_edge_and_reports_reaction():
    rows = [[0.0, 0.0, "free"], [1.0, 2.0, "free"]]
    c = build([body([0, 0, 2, 1], 0.25, "P1")], [load(0, "left", "velocity_table", rows)])
    st = c.init_state()
    c.compute_forces(st, 0.0)
    dt, t = 1e-4, 0.0
    for _ in range(1000):
        c.kick(st, dt / 2, t)
        c.drift(st, dt, t)
        t += dt
        c.compute_forces(st, t)
        c.kick(st, dt / 2, t)
    left = np.isclose(c.node_X[:, 0], 0.0)
    # x(t) = t^2 on the left edge (v = 2 t), exact for the midpoint drift
    assert np.allclose(st["node_x"][left, 0], 0.0 + t ** 2, atol=1e-9)
    assert np.allclose(st["node_v"][left, 0], 2 * t)
    assert st["load_reaction"][0, 0] > 0  # pushing the block to accelerate it
    assert st["load_reaction"][0, 1] == 0.0


def test_fem_free_body_translates_under_gravity_with_its_mass():
    c = build([body([0, 0, 2, 1], 0.5, "P2")], gravity=(0.0, -9.81e6))
    st = c.init_state()
    assert c.node_mass.sum() == pytest.approx(2.0 * 8900e-6)
    c.compute_forces(st, 0.0)
    assert st["node_f"][:, 1].sum() == pytest.approx(-2.0 * 8900e-6 * 9.81)
    assert np.all(c.node_mass > 0)  # HRZ lumping keeps P2 masses positive


def test_fem_neo_hookean_matches_linear_at_small_strain_and_stiffens_in_compression():
    nh = dict(model="neo-hookean", E=2110.0, nu=0.3, density=8900.0, damping=0.0)
    res = {}
    for name, mat in (("lin", None), ("nh", nh)):
        c = build([body([0, 0, 2, 1], 0.5, "P1")], material=mat)
        st = c.init_state()
        for eps in (1e-6, -0.2):
            st["node_x"][:] = c.node_X * [1.0, 1.0 + eps]
            c.compute_forces(st, 0.0)
            res[name, eps] = st["node_f"].copy(), c.energies(st)[1]
    assert np.allclose(res["nh", 1e-6][0], res["lin", 1e-6][0], rtol=1e-4, atol=1e-12)
    lam, mu = lame()
    assert res["lin", 1e-6][1] == pytest.approx(0.5 * (lam + 2 * mu) * 1e-12 * 2.0, rel=1e-9)
    assert res["nh", -0.2][1] > res["lin", -0.2][1]


def test_fem_load_on_the_side_of_a_periodic_body_refused():
    # load_case accepts it: that the body spans the period is known once it is meshed (the
    # checks of load_case itself are tested in tests/test_case.py)
    with pytest.raises(CaseError, match="no left or right edge") as e:
        build([body([0, 0, 4, 1], 0.5)], [load(0, "left", "fix", ["x"])], periodic_x=4.0)
    assert e.value.table == "loads[0]" and e.value.key == "edge"


def test_fem_scene_without_fem_bodies_does_not_import_scikit_fem():
    code = ("import sys, hybrid, hybrid.units, hybrid.errors, hybrid.kernels.fem_step, "
            "hybrid.kernels.fem_force; print('skfem' in sys.modules)")
    env = dict(os.environ, PYTHONPATH=os.getcwd())
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.stdout.strip() == "False", out.stderr


def test_fem_energy_ledger_balances_for_a_pushed_damped_block():
    mat = dict(model="linear-elastic", E=2110.0, nu=0.3, density=8900.0, damping=2.0)
    rows = [[0.0, 0.0, "free"], [0.01, 1.0, "free"], [0.02, 0.0, "free"]]
    c = build([body([0, 0, 4, 1], 0.25, "P1")],
              [load(0, "left", "velocity_table", rows), load(1, "right", "pressure", 3.0)],
              material=mat)
    st = c.init_state()

    dt = 0.3 * 2 / np.sqrt(c.omega2_bulk())
    c.compute_forces(st, 0.0)
    t = 0.0
    while t < 0.05:
        t = step(c, st, dt, t)
    kin, el = c.energies(st)
    ext, diss = st["work"]
    assert ext > 0 and diss > 0 and el > 0
    assert kin + el + diss - ext == pytest.approx(0.0, abs=2e-3 * ext)


def test_fem_omega2_contact_from_interface_records():
    c = build([body([0, 0, 1, 1], 0.5, "P1")])
    b = c.boundary_node[0]
    rec = {"count": 1, "a_body": np.array([0]), "b_body": np.array([7]),
           "a_point": np.array([3]), "b_point0": np.array([9]), "b_point1": np.array([10]),
           "xi": np.array([0.5]), "k_n": np.array([100.0]), "k_t": np.array([0.0]),
           "a_w": np.array([1.0 / c.node_mass[b]]), "b_w": np.array([0.0]),
           "a_share": np.array([1.0]), "b_share": np.array([1.0])}  # against a fixed body
    assert c.omega2_contact(c.init_state(), rec) == pytest.approx(100.0 / c.node_mass[b])
