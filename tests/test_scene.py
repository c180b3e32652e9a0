"""A scene builds and steps only what its case declares."""

import subprocess
import sys

import hybrid


def _fem_only():
    return {"run": {"duration": 0.01},
            "materials": {"co": {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0}},
            "bodies": [{"name": "base", "group": "base", "model": "fem", "material": "co",
                        "rectangle": [0.0, 0.0, 4.0, 2.0], "node_spacing": 0.5}],
            "loads": [{"body": "base", "edge": "top", "fix": ["x", "y"]}]}


def test_scene_fem_only_allocates_no_contact_or_rigid_arrays():
    sc = hybrid.build_scene(_fem_only())
    assert sc.model.component("rigid") is None and sc.model.component("meshfree") is None
    assert [c.kind for c in sc.model.components] == ["fem"]
    assert set(sc.state.iface) <= {"grp_pt", "n_rebuilds"} and len(sc.state.iface["grp_pt"]) == 0
    sc.step(5)


def test_scene_fem_only_imports_no_rigid_or_meshfree_code():
    code = ("import sys, hybrid; from tests.test_scene import _fem_only; hybrid.build_scene(_fem_only()).step(3);"
            "bad = [m for m in ('hybrid.rigid', 'hybrid.meshfree', 'pymunk', 'hybrid.kernels.rigid') if m in sys.modules];"
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_scene_without_cohesive_laws_has_no_bonds():
    sc = hybrid.build_scene("cases/flat_impact.toml")
    assert "bond_pt" not in sc.state.iface and not sc.model.interface.has_bonds
