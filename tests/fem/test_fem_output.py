"""FEM node output: fields at the nodes, groups in body order, HDF5 through hybrid.run."""

import h5py
import numpy as np
import pytest

from fem_cases import body, build, lame

FIELDS = ["displacement", "velocity", "von_mises", "shear_stress", "damage", "stress", "max_shear"]


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_fem_output_affine_field_gives_uniform_stress_at_nodes(element):
    c = build([body([0, 0, 2, 1], 0.25, element, name="a"),
               body([3, 0, 4, 2], 0.5, element, name="b")])
    st = c.init_state()
    G = np.array([[2e-3, -1e-3], [4e-3, 1e-3]])
    st["node_x"][:] = c.node_X + c.node_X @ G.T + [0.1, -0.2]
    st["node_v"][:] = c.node_X @ G.T
    ref = c.node_reference()
    assert list(ref) == ["base"]
    ref = ref["base"]
    # both bodies of the group, in body order
    assert ref.shape == (c.n_nodes, 2)
    na = c.bodies[0]["n_nodes"]
    assert ref[:na, 0].max() <= 2.0 and ref[na:, 0].min() >= 3.0
    d = c.node_output(st, FIELDS)["base"]
    assert np.allclose(d["displacement"], ref @ G.T + [0.1, -0.2], atol=1e-12)
    assert np.allclose(d["velocity"], ref @ G.T, atol=1e-12)
    lam, mu = lame()
    eps = 0.5 * (G + G.T)
    sig = lam * np.trace(eps) * np.eye(2) + 2 * mu * eps
    szz = lam * np.trace(eps)
    vm = np.sqrt(0.5 * ((sig[0, 0] - sig[1, 1]) ** 2 + (sig[1, 1] - szz) ** 2
                        + (szz - sig[0, 0]) ** 2) + 3 * sig[0, 1] ** 2)
    assert np.allclose(d["shear_stress"], sig[0, 1], rtol=1e-10)
    assert np.allclose(d["von_mises"], vm, rtol=1e-10)
    assert d["damage"].shape == (c.n_nodes,) and not d["damage"].any()
    assert d["active"].dtype == bool and d["active"].shape == (c.n_nodes,) and d["active"].all()
    assert set(d) == set(FIELDS) | {"active"}
    # only what is asked for
    assert set(c.node_output(st, ["velocity"])["base"]) == {"velocity", "active"}


def test_fem_output_groups_and_boundary_damage():
    a = body([0, 0, 2, 1], 0.5, name="a")
    b = body([3, 0, 4, 1], 0.5, name="b")
    b["group"] = "top"
    c = build([a, b])
    ref = c.node_reference()
    assert list(ref) == ["base", "top"]
    assert len(ref["base"]) + len(ref["top"]) == c.n_nodes
    pd = np.linspace(0.0, 1.0, c.n_boundary)
    dmg = c.node_damage(pd)
    full = np.concatenate([dmg["base"], dmg["top"]])
    assert np.array_equal(full[c.boundary_node], pd)
    inner = np.setdiff1d(np.arange(c.n_nodes), c.boundary_node)
    assert len(inner) and not full[inner].any()


def test_fem_output_hdf5_nodes_written_through_run(tmp_path):
    import hybrid

    mat = {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0}
    case = {
        "run": {"duration": 0.004, "dt_safety": 0.5, "output_interval": 0.002},
        "materials": {"co": mat},
        "bodies": [
            {"name": "a", "group": "base", "model": "fem", "material": "co",
             "rectangle": [0, 0, 2, 1], "node_spacing": 0.25, "element": "P1"},
            {"name": "b", "group": "base", "model": "fem", "material": "co",
             "rectangle": [3, 0, 4, 1], "node_spacing": 0.25, "element": "P2"},
        ],
        "loads": [{"body": "a", "edge": "left", "fix": ["x", "y"]},
                  {"body": "a", "edge": "right", "velocity": [1.0, 0.0]}],
        "output": {"fields": FIELDS},
    }
    path = tmp_path / "r.h5"
    r = hybrid.run(case, out=str(path))
    comp = r.scene.model.component("fem")
    n = comp.n_nodes
    with h5py.File(path, "r") as f:
        F = f["time"].shape[0]
        assert F >= 2
        g = f["nodes/base"]
        assert g["reference_position"].shape == (n, 2)
        assert np.array_equal(g["reference_position"][:], comp.node_X)
        assert g["displacement"].shape == (F, n, 2) and g["velocity"].shape == (F, n, 2)
        for key in ("von_mises", "shear_stress", "damage", "max_shear"):
            assert g[key].shape == (F, n)
        assert g["stress"].shape == (F, n, 4)
        assert np.array_equal(g["stress"][:, :, 2], g["shear_stress"][:])
        assert g["active"].shape == (F, n) and g["active"].dtype == bool and g["active"][:].all()
        ux = g["displacement"][-1, :, 0]
        vm = g["von_mises"][-1]
        X = g["reference_position"][:, 0]
    # the pulled body moved its right end by v t = 4e-3 µm and is stressed; b stayed at rest
    right = np.isclose(X, 2.0)
    assert ux[right] == pytest.approx(0.004, rel=1e-6)
    assert vm[X < 2.5].max() > 1.0
    assert np.abs(ux[X > 2.5]).max() == 0.0 and vm[X > 2.5].max() == 0.0
