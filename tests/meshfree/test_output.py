"""Node output of meshfree grains: fields at the nodes' material points, HDF5 through hybrid.run."""

import h5py
import numpy as np
import pytest

from tests.meshfree.meshfree_cases import grains

PENTAGON = {"kind": "polygon", "vertices": [[0.0, 0.0], [3.0, -0.5], [4.2, 1.9], [2.0, 3.7], [-0.8, 2.1]]}


def test_output_affine_field_reproduced_at_nodes():
    comp = grains([PENTAGON, {"kind": "rectangle", "bounds": [6.0, 0.0, 9.0, 2.0]}], 0.4, model="linear-elastic")
    st = comp.init_state()
    G = np.array([[2e-3, -1e-3], [4e-3, 1e-3]])
    st["node_u"][:] = comp.node_X @ G.T + [0.1, -0.2]
    st["node_v"][:] = comp.node_X @ G.T
    out = comp.node_output(st, ["displacement", "velocity", "von_mises", "shear_stress", "damage"])
    ref = comp.node_reference()["grains"]
    d = out["grains"]
    assert np.allclose(d["displacement"], ref @ G.T + [0.1, -0.2], atol=1e-10)
    assert np.allclose(d["velocity"], ref @ G.T, atol=1e-10)
    lam, mu = comp.body_lam[0], comp.body_mu[0]
    eps = 0.5 * (G + G.T)
    sig = lam * np.trace(eps) * np.eye(2) + 2 * mu * eps
    szz = lam * np.trace(eps)
    vm = np.sqrt(0.5 * ((sig[0, 0] - sig[1, 1]) ** 2 + (sig[1, 1] - szz) ** 2 + (szz - sig[0, 0]) ** 2) + 3 * sig[0, 1] ** 2)
    # the lumped projection reproduces a uniform stress exactly
    assert np.allclose(d["shear_stress"], sig[0, 1], rtol=1e-10)
    assert np.allclose(d["von_mises"], vm, rtol=1e-10)
    assert (d["damage"] == 0).all() and d["active"].dtype == bool and d["active"].all()
    assert ref.shape == (comp.n_nodes, 2)


def test_output_neo_hookean_rigid_rotation_is_stress_free_at_nodes():
    comp = grains(PENTAGON, 0.4)
    st = comp.init_state()
    c, s = np.cos(0.7), np.sin(0.7)
    st["node_u"][:] = comp.node_X @ np.array([[c - 1, -s], [s, c - 1]]).T
    d = comp.node_output(st, ["von_mises", "shear_stress"])["grains"]
    assert np.abs(d["von_mises"]).max() < 1e-8 * 2110 and np.abs(d["shear_stress"]).max() < 1e-8 * 2110


def test_output_hdf5_nodes_written_through_run(tmp_path):
    import hybrid

    case = {
        "run": {"duration": 0.004, "dt_safety": 0.5, "output_interval": 0.002},
        "materials": {"co": {"model": "neo-hookean", "E": 2110.0, "nu": 0.3, "density": 8900.0}},
        "bodies": [
            {"name": "a", "group": "grains", "model": "meshfree", "material": "co", "rectangle": [0, 0, 2, 1], "node_spacing": 0.25},
            {"name": "b", "group": "grains", "model": "meshfree", "material": "co", "rectangle": [3, 0, 4, 1], "node_spacing": 0.25},
        ],
        "loads": [{"body": "a", "edge": "left", "fix": ["x", "y"]}, {"body": "a", "edge": "right", "velocity": [1.0, 0.0]}],
        "output": {"fields": ["displacement", "velocity", "von_mises", "shear_stress", "damage",
                              "stress", "max_shear"]},
    }
    path = tmp_path / "r.h5"
    r = hybrid.run(case, out=str(path))
    comp = r.scene.model.component("meshfree")
    n = comp.n_nodes
    with h5py.File(path, "r") as f:
        F = f["time"].shape[0]
        g = f["nodes/grains"]
        assert g["reference_position"].shape == (n, 2)
        assert g["displacement"].shape == (F, n, 2) and g["velocity"].shape == (F, n, 2)
        for key in ("von_mises", "shear_stress", "damage", "max_shear"):
            assert g[key].shape == (F, n)
        assert g["stress"].shape == (F, n, 4)
        assert np.array_equal(g["stress"][:, :, 2], g["shear_stress"][:])
        assert g["active"].shape == (F, n) and g["active"].dtype == bool and g["active"][:].all()
        ux = g["displacement"][-1, :, 0]
        X = g["reference_position"][:, 0]
    # the stretched body moved its right end by about v t = 4e-3 µm, the other stayed
    right = np.isclose(X, 2.0)
    assert ux[right].mean() == pytest.approx(0.004, rel=0.05)
    assert np.abs(ux[X > 2.5]).max() < 1e-12


def test_output_boundary_node_sits_under_each_boundary_point():
    comp = grains([PENTAGON, {"kind": "rectangle", "bounds": [6.0, 0.0, 9.0, 2.0]}], 0.4)
    assert np.array_equal(comp.node_X[comp.boundary_node], comp.b_x)


def test_output_node_damage_from_boundary_points():
    comp = grains([PENTAGON, {"kind": "rectangle", "bounds": [6.0, 0.0, 9.0, 2.0]}], 0.4)
    pd = np.linspace(0.0, 1.0, comp.n_boundary)
    d = comp.node_damage(pd)["grains"]
    assert d.shape == (comp.n_nodes,)
    assert np.array_equal(d[comp.boundary_node], pd)
    inside = np.setdiff1d(np.arange(comp.n_nodes), comp.boundary_node)
    assert (d[inside] == 0).all()


def test_output_active_false_on_the_nodes_of_ejected_grains():
    comp = grains([PENTAGON, {"kind": "rectangle", "bounds": [6.0, 0.0, 9.0, 2.0]}], 0.4)
    st = comp.init_state()
    a, b = comp.body_node[1], comp.body_node[2]
    assert comp.node_output(st, [])["grains"]["active"].all()
    comp.deactivate(st, [comp.body_index[1]])
    active = comp.node_output(st, ["velocity"])["grains"]["active"]
    assert active.dtype == bool and active.shape == (comp.n_nodes,)
    assert active[:a].all() and not active[a:b].any()
    # a flag per body in the state, set by deactivate (the frozen-node mask also holds the
    # nodes that loads fix)
    assert st["body_ejected"].tolist() == [False, True]
    assert st["imposed"][a:b].all()


def test_output_active_in_the_file_from_the_frame_a_grain_is_ejected(tmp_path):
    """A row of four bonded meshfree grains under a rigid base, one pulled off (the wear
    probe's ejection): its nodes are inactive from the frame /wear/ejected counts it."""
    import hybrid

    czm = {"law": "czm", "k0": 1e6, "p_lim": 800.0, "delta_res": 0.002}
    bodies = [{"name": "base", "group": "base", "model": "rigid", "material": "rock",
               "rectangle": [0, 0, 8, 2], "node_spacing": 0.25, "fixed": True}]
    bodies += [{"name": f"g{k}", "group": "grains", "model": "meshfree", "material": "co",
                "rectangle": [2 * k, -2, 2 * k + 2, 0], "node_spacing": 0.5} for k in range(4)]
    case = {"run": {"duration": 0.03, "dt_safety": 0.3, "periodic_x": 8.0, "output_interval": 0.001},
            "materials": {"rock": {"model": "rigid", "density": 8900.0},
                          "co": {"model": "neo-hookean", "E": 211000.0, "nu": 0.3, "density": 8900.0}},
            "bodies": bodies,
            "loads": [{"body": "g1", "edge": "bottom", "pressure": -4000.0}],  # 8000 N/m down
            "contacts": [dict(czm, between=["grains", "grains"]), dict(czm, between=["grains", "base"])],
            "wear": {"group": "grains", "eject_distance": 1.15},
            "output": {"fields": ["velocity"]}}
    path = tmp_path / "w.h5"
    r = hybrid.run(case, out=str(path))
    comp = r.scene.model.component("meshfree")
    k = int(np.flatnonzero(comp.body_index == 2)[0])  # g1 is global body 2
    mine = np.zeros(comp.n_nodes, bool)
    mine[comp.body_node[k]:comp.body_node[k + 1]] = True
    with h5py.File(path, "r") as f:
        active = f["nodes/grains/active"][:]
        ejected = f["wear/ejected"][:]
    gone = ejected >= 1
    assert gone[-1] and not gone[0]
    assert active[:, ~mine].all()
    assert active[~gone][:, mine].all() and not active[gone][:, mine].any()
