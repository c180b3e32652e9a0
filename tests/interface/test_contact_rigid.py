"""Node-to-segment Mohr-Coulomb between rigid bodies: exact face force, history, reactions."""

import subprocess
import sys

import numpy as np
import pytest

import hybrid
from tests.helpers import mc, rigid_case


def _pressed(pen, block_spacing, floor_spacing, x0=0.3, a=10.0, k_n=1e6, mu=0.3, loads=(), v=(0.0, 0.0)):
    case = rigid_case(
        bodies=[
            {"name": "floor", "group": "wall", "rectangle": [-20.0, -5.0, 40.0, 0.0],
             "node_spacing": floor_spacing, "fixed": True},
            {"name": "block", "group": "debris", "rectangle": [x0, -pen, x0 + a, a - pen],
             "node_spacing": block_spacing, "velocity": list(v)},
        ],
        contacts=[mc("debris", "wall", k_n=k_n, mu=mu)], loads=loads)
    return hybrid.build_scene(case)


@pytest.mark.parametrize("bs,fs", [(1.0, 1.0), (0.7, 1.3), (1.3, 0.7), (0.25, 2.0)])
def test_contact_flat_face_carries_kn_d_L(bs, fs):
    """A flat face of length L pressed by d carries k_n d L in total, whatever the spacings."""
    pen = 1e-4
    sc = _pressed(pen, bs, fs)
    f = sc.state.comp[0]["f_if"]
    assert f[1, 1] == pytest.approx(1e6 * pen * 10.0, rel=1e-9)
    assert f[0, 1] == pytest.approx(-f[1, 1], rel=1e-12)  # action = reaction
    assert abs(f[1, 2]) < 1e-9 * f[1, 1] * 10.0  # centred face: no torque


def test_contact_static_friction_kept_across_rebuilds():
    """Slip history is carried by (point, body) key through neighbour-list rebuilds: forcing a
    rebuild every step changes nothing, and the block sticks (no creep)."""
    N, Ft, a = 100.0, 20.0, 10.0  # Ft < mu N: stick

    def trajectory(force_rebuild):
        sc = _pressed(N / (1e6 * a), 1.0, 1.0, loads=[{"body": "block", "force": [Ft, -N]}])
        m, s = sc.model, sc.state
        xs = []
        for k in range(3000):
            sc.step(dt=2e-5)
            if force_rebuild:
                m.interface.rebuild(s.iface)
            xs.append(s.comp[0]["q"][1, 0])
        return np.array(xs), s

    plain, s1 = trajectory(False)
    forced, s2 = trajectory(True)
    assert s2.iface["n_rebuilds"][0] > 3000 > s1.iface["n_rebuilds"][0]
    np.testing.assert_allclose(forced, plain, rtol=0, atol=1e-12)
    drift = plain - plain[0]
    # sticking: bounded elastic motion (tangential springs and rocking), ~1e-5 um; a lost
    # history would let the block run away (Ft / m t^2 / 2 ~ 0.1 um here)
    assert np.max(np.abs(drift)) < 3e-5
    assert np.max(np.abs(drift[2000:])) < 1.05 * np.max(np.abs(drift[:1000]))


def test_contact_reactions_of_loads():
    """A fixed body's ``fix`` reaction balances the contact; ``force`` records the applied force."""
    N, a = 100.0, 10.0
    case = rigid_case(
        bodies=[
            {"name": "floor", "group": "wall", "rectangle": [-20.0, -5.0, 40.0, 0.0], "node_spacing": 1.0},
            {"name": "block", "group": "debris", "rectangle": [0.0, -N / (1e6 * a), a, a - N / (1e6 * a)],
             "node_spacing": 1.0},
        ],
        contacts=[mc("debris", "wall")],
        loads=[{"body": "floor", "fix": ["x", "y"]}, {"body": "block", "force": [0.0, -N]}],
        duration=0.002, output_interval=0.001)
    res = hybrid.run(case)
    from hybrid.runner import load_reactions

    r = load_reactions(res.scene.model, res.scene.state)
    assert r[1] == pytest.approx([0.0, -N])
    assert r[0][1] == pytest.approx(N, rel=1e-3)  # the support pushes the floor up against the block


def test_contact_velocity_load_with_free_component():
    """velocity = [v, "free"] imposes x, leaves y to the dynamics (gravity here)."""
    case = rigid_case(
        bodies=[{"name": "lid", "group": "lid", "rectangle": [0.0, 0.0, 5.0, 1.0], "node_spacing": 1.0}],
        contacts=[], loads=[{"body": "lid", "velocity": [2.0, "free"]}], gravity=(0.0, -1e6),
        duration=0.01, output_interval=0.005)
    res = hybrid.run(case)
    s = res.scene.state
    assert s.comp[0]["u"][0, 0] == pytest.approx(2.0)
    assert s.comp[0]["u"][0, 1] == pytest.approx(-1.0 * 0.01, rel=1e-9)  # g = 1e6 m/s^2 = 1 um/us^2
    assert s.comp[0]["q"][0, 0] == pytest.approx(2.5 + 0.02)


def test_scene_rigid_only_imports_no_fem_or_meshfree():
    code = (
        "import sys, hybrid; hybrid.run('cases/flat_impact.toml');"
        "bad = [m for m in ('skfem', 'hybrid.fem', 'hybrid.meshfree', 'meshio') if m in sys.modules];"
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_scene_runs_are_deterministic():
    a = hybrid.run("cases/flat_impact.toml").scene.state
    b = hybrid.run("cases/flat_impact.toml").scene.state
    for k in a.comp[0]:
        np.testing.assert_array_equal(a.comp[0][k], b.comp[0][k])


def test_scene_overlap_at_t0_refused():
    with pytest.raises(hybrid.CaseError, match="overlap"):
        _pressed(0.5, 1.0, 1.0)


def test_contact_sharp_corner_of_larger_body_between_nodes():
    """The tip of a large wedge poking into a face of a smaller body between two of its
    nodes is caught (corner points are tested both ways), with action = reaction."""
    pen = 1e-3
    case = rigid_case(
        bodies=[
            {"name": "block", "group": "debris", "rectangle": [0.0, 0.0, 2.0, 1.0], "node_spacing": 1.0},
            {"name": "wedge", "group": "wall", "polygon": [[-10.0, -20.0], [11.0, -20.0], [0.5, pen]],
             "node_spacing": 1.0, "fixed": True},
        ],
        contacts=[mc("debris", "wall")])
    sc = hybrid.build_scene(case)
    f = sc.state.comp[0]["f_if"]
    assert f[0, 1] > 0.3 * 1e6 * pen  # pushed up by ~ k_n pen times the tip's tributary
    np.testing.assert_allclose(f[0, :2], -f[1, :2], rtol=1e-12)
    assert sc.model.interface.pt_corner.sum() == 4 + 3  # the block's and the wedge's vertices
