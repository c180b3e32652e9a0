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


def test_rebuild_of_a_blown_up_state_says_so():
    """A scene stepped by hand past a blow-up (no guard) stops at the next rebuild with an
    InstabilityError naming the first non-finite point, not inside the cell lists."""
    import numpy as np
    import pytest

    import hybrid
    from hybrid.guard import InstabilityError
    from tests.helpers import mc, rigid_case

    sq = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
    case = rigid_case(bodies=[{"name": "a", "group": "debris", "polygon": sq, "node_spacing": 0.5},
                              {"name": "b", "group": "debris", "polygon": [[x + 2.05, y] for x, y in sq],
                               "node_spacing": 0.5}], contacts=[mc("debris", "debris")])
    scene = hybrid.build_scene(hybrid.load_case(case))
    si = scene.state.iface
    si["x"][3, 1] = np.nan
    with pytest.raises(InstabilityError, match="non-finite boundary positions .* point 3 of body 0"):
        scene.model.interface.rebuild(si)
