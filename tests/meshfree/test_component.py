"""The meshfree component: boundary view, masses, loads, periodic join, imports (its options
and materials are checked by load_case: tests/test_case.py)."""

import subprocess
import sys

import numpy as np
import pytest

from hybrid.errors import CaseError
from tests.meshfree.meshfree_cases import grains, verlet

SQUARE = {"kind": "rectangle", "bounds": [0.0, 0.0, 4.0, 4.0]}
PENTAGON = {"kind": "polygon", "vertices": [[0.0, 0.0], [3.0, -0.5], [4.2, 1.9], [2.0, 3.7], [-0.8, 2.1]]}


def test_component_mass_is_density_times_area():
    comp = grains([SQUARE, PENTAGON], 0.4, density=8900.0)
    area_pent = 0.5 * abs(np.sum(np.array(PENTAGON["vertices"])[:, 0] * np.roll(np.array(PENTAGON["vertices"])[:, 1], -1)
                                 - np.roll(np.array(PENTAGON["vertices"])[:, 0], -1) * np.array(PENTAGON["vertices"])[:, 1]))
    m = np.add.reduceat(comp.node_mass, comp.body_node[:-1])
    assert m == pytest.approx(8900e-6 * np.array([16.0, area_pent]), rel=1e-12)
    assert (comp.node_mass > 0).all()


def test_component_boundary_forces_action_reaction_and_virtual_work():
    comp = grains([SQUARE, PENTAGON], 0.4)
    rng = np.random.default_rng(1)
    st = comp.init_state()
    fb = rng.standard_normal((comp.n_boundary, 2))
    comp.add_boundary_forces(st, fb)
    f = st["node_f"]
    # action = reaction per body
    for b in range(2):
        sb = slice(comp.body_bnd[b], comp.body_bnd[b + 1])
        sn = slice(comp.body_node[b], comp.body_node[b + 1])
        assert np.allclose(f[sn].sum(axis=0), fb[sb].sum(axis=0), rtol=1e-12, atol=1e-12)
    # virtual work: du on nodes moves the boundary points by sum phi du
    st["node_u"][:] = rng.standard_normal((comp.n_nodes, 2))
    xb, vb = np.zeros((comp.n_boundary, 2)), np.zeros((comp.n_boundary, 2))
    comp.boundary_kinematics(st, xb, vb)
    dxb = xb - comp.b_x
    assert np.sum(fb * dxb) == pytest.approx(np.sum(f * st["node_u"]), rel=1e-12)


def test_component_boundary_inverse_mass_and_segments():
    comp = grains(PENTAGON, 0.4)
    inv = np.zeros(comp.n_boundary)
    for b in range(comp.n_boundary):
        k = slice(comp.b_ptr[b], comp.b_ptr[b + 1])
        inv[b] = np.sum(comp.b_phi[k] ** 2 / comp.node_mass[comp.b_nbr[k]])
    assert np.allclose(comp.boundary_inv_mass, inv)
    # segments close the contour counter-clockwise (material on the left: positive area)
    a, b = comp.b_x[comp.boundary_segments[:, 0]], comp.b_x[comp.boundary_segments[:, 1]]
    area = 0.5 * np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])
    assert area > 0 and len(comp.boundary_segments) == comp.n_boundary
    seg_len = np.hypot(*(b - a).T)
    assert seg_len.max() <= 0.4 + 1e-12


def test_component_boundary_velocity_of_rigid_motion():
    comp = grains(PENTAGON, 0.4)
    st = comp.init_state()
    st["node_v"][:] = [1.5, -0.5]
    xb, vb = np.zeros((comp.n_boundary, 2)), np.zeros((comp.n_boundary, 2))
    comp.boundary_kinematics(st, xb, vb)
    assert np.allclose(vb, [1.5, -0.5], atol=1e-12)


def test_component_fixed_bottom_carries_the_weight():
    g = -1e6  # m/s^2 = 1 um/us^2
    loads = [{"body": "g0", "edge": "bottom", "fix": ["x", "y"]}]
    comp = grains(SQUARE, 0.5, gravity=(0.0, g), damping=50.0, loads=loads)
    st = comp.init_state()
    dt = 0.5 * 2 / np.sqrt(comp.omega2_bulk())
    verlet(comp, st, dt, 3000)
    weight = comp.node_mass.sum() * g * 1e-6
    assert st["load_reaction"][0, 1] == pytest.approx(-weight, rel=2e-3)
    assert abs(st["load_reaction"][0, 0]) < 1e-3 * abs(weight)
    bottom = np.abs(comp.node_X[:, 1]) < 1e-9
    assert np.all(st["node_u"][bottom] == 0.0)


def test_component_pressure_balanced_by_fixed_edge():
    loads = [{"body": "g0", "edge": "bottom", "fix": ["y"]},
             {"body": "g0", "edge": "top", "pressure": 10.0},
             {"body": "g0", "edge": "left", "fix": ["x"]}]
    comp = grains(SQUARE, 0.5, damping=50.0, loads=loads, model="linear-elastic")
    st = comp.init_state()
    dt = 0.5 * 2 / np.sqrt(comp.omega2_bulk())
    verlet(comp, st, dt, 3000)
    r = st["load_reaction"]
    # follower pressure: 10 MPa on the current top edge, pushing down
    xb, vb = np.zeros((comp.n_boundary, 2)), np.zeros((comp.n_boundary, 2))
    comp.boundary_kinematics(st, xb, vb)
    top = np.nonzero(np.abs(comp.b_x[:, 1] - 4.0) < 1e-9)[0]
    ends = xb[top[np.argsort(comp.b_x[top, 0])]][[0, -1]]
    d = ends[1] - ends[0]
    assert r[1] == pytest.approx([10.0 * d[1], -10.0 * d[0]], rel=1e-9, abs=1e-9)
    assert d[0] == pytest.approx(4.0, rel=3e-3)
    assert r[0, 1] == pytest.approx(-r[1, 1], rel=2e-3)
    # x is fixed only on the left, so sigma_xx = 0: plane-strain uniaxial stress sigma_yy = -p
    sig, _ = comp.gauss_stress(st)
    assert np.median(sig[:, 1]) == pytest.approx(-10.0, rel=2e-2)


def test_component_velocity_table_moves_edge_exactly():
    rows = [[0.0, 0.0, "free"], [0.01, 2.0, "free"], [0.02, 2.0, "free"]]
    loads = [{"body": "g0", "edge": "top", "velocity_table": rows}]
    comp = grains(SQUARE, 0.5, loads=loads)
    st = comp.init_state()
    dt = 0.3 * 2 / np.sqrt(comp.omega2_bulk())
    n = int(0.02 / dt)
    t = verlet(comp, st, dt, n)
    top = comp.load["imp_node"]
    expected = 0.5 * 0.01 * 2.0 + 2.0 * (t - 0.01)
    assert np.allclose(st["node_u"][top, 0], expected, rtol=1e-12)
    assert np.allclose(st["node_v"][top, 0], 2.0)
    assert not comp.imposed[top, 1].any()


def test_component_loads_sharing_a_corner_refused():
    # load_case refuses one edge imposed twice (tests/test_case.py); two edges share their
    # corner nodes, which only the grain's nodes tell
    loads = [{"body": "g0", "edge": "top", "fix": ["x"]},
             {"body": "g0", "edge": "left", "velocity": [1.0, "free"]}]
    with pytest.raises(CaseError, match="already imposed by loads") as e:
        grains(SQUARE, 0.5, loads=loads)
    assert e.value.table == "loads[1]" and e.value.key == "edge"


def test_component_periodic_strip_joined_end_to_end():
    L = 6.0
    comp = grains({"kind": "rectangle", "bounds": [0.0, 0.0, L, 2.0]}, 0.5, periodic_x=L)
    assert comp.body_periodic[0]
    assert comp.node_X[:, 0].max() < L - 0.25  # right end nodes are the images of the left ones
    # two chains closing across the seam: no end faces
    d = comp.b_x[comp.boundary_segments[:, 1]] - comp.b_x[comp.boundary_segments[:, 0]]
    d[:, 0] -= L * np.round(d[:, 0] / L)
    assert np.allclose(np.hypot(*d.T), 0.5)
    assert np.allclose(np.abs(d[:, 1]), 0.0)
    assert comp.node_mass.sum() == pytest.approx(8900e-6 * 2 * L, rel=1e-12)
    st = comp.init_state()
    # rigid translation and a periodic simple shear + stretch in y: no interior force
    st["node_u"][:] = [0.3, -0.1] + comp.node_X[:, 1:2] * np.array([[0.02, 0.01]])
    comp.compute_forces(st, 0.0)
    f = np.hypot(*st["node_f"].T)
    inner = (comp.node_X[:, 1] > 0.9) & (comp.node_X[:, 1] < 1.1)
    assert f[inner].max() < 1e-8 * f.max()
    assert np.abs(st["node_f"].sum(axis=0)).max() < 1e-9 * f.max()
    sig, _ = comp.gauss_stress(st)
    assert np.ptp(sig, axis=0).max() < 1e-8 * 2110.0


def test_scene_without_meshfree_imports_nothing_of_it():
    code = (
        "import sys, hybrid; hybrid.run('cases/flat_impact.toml');"
        "bad = [m for m in sys.modules if m.startswith(('hybrid.meshfree', 'hybrid.kernels.mls'))];"
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=str(__import__('pathlib').Path(__file__).parents[2]))


@pytest.mark.parametrize("kind", ["gravity", "pressure", "velocity"])
def test_component_energy_ledger_balances(kind):
    loads = [{"body": "g0", "edge": "bottom", "fix": ["x", "y"]}]
    gravity = (0.0, 0.0)
    if kind == "gravity":
        gravity = (0.0, -1e6)
    elif kind == "pressure":
        loads.append({"body": "g0", "edge": "top", "pressure": 5.0})
    else:
        loads.append({"body": "g0", "edge": "top",
                      "velocity_table": [[0.0, 0.0, 0.0], [0.02, 0.0, -0.5], [0.04, 0.0, 0.0]]})
    comp = grains(SQUARE, 0.5, gravity=gravity, damping=5.0, loads=loads)
    st = comp.init_state()
    dt = 0.3 * 2 / np.sqrt(comp.omega2_bulk())
    verlet(comp, st, dt, int(0.06 / dt))
    kin, ela = comp.energies(st)
    ext, diss = st["work"]
    assert ext != 0.0 and diss > 0.0
    assert abs(kin + ela + diss - ext) < 1e-2 * abs(ext)


def test_a_generated_grain_that_cannot_be_built_is_named_by_its_generator():
    """The wear demo's matrix coarsened at the default support: a node gets no mass; the
    message names the generator and its body (not an index of bodies[] the user never
    wrote) and the support that builds it; with that support the scene builds."""
    import hybrid
    from hybrid.study._error_metric import demo_case

    t = demo_case(0.25, 0.5, 0.9, seed=3)
    gen = next(g for g in t["generators"] if g["kind"] == "voronoi-matrix")
    k = t["generators"].index(gen)
    gen["options"] = {"coarsening": 2.0}
    with pytest.raises(CaseError) as e:
        hybrid.build_scene(t)
    msg = str(e.value)
    assert f"generators[{k}] (body 'grains_" in msg and "bodies[" not in msg
    assert "support_nodes = 12" in msg
    gen["options"]["support_nodes"] = 12
    hybrid.build_scene(t)
