"""``min_node_mass``: light nodes raised to a floor, the grain's mass kept, the step longer."""

import numpy as np
import pytest

import hybrid
from hybrid.meshfree.mass import FloorError, raise_light_nodes
from tests.meshfree.meshfree_cases import grains

HEX = {"kind": "polygon", "vertices": [[0, 0], [2.0, -0.3], [3.1, 0.9], [2.2, 2.4], [0.4, 2.0], [-0.6, 1.1]]}


def test_light_node_mass_keeps_the_grain_mass_and_lifts_the_floor():
    c0 = grains(HEX, 0.25)
    c1 = grains(HEX, 0.25, options={"min_node_mass": 0.5})
    assert c1.node_mass.sum() == pytest.approx(c0.node_mass.sum(), rel=1e-12)
    med = np.median(c0.node_mass)
    assert c0.node_mass.min() < 0.5 * med  # the corners are light
    assert c1.node_mass.min() >= 0.5 * med * (1 - 1e-12)
    di, moved = c1.mass_redistribution[0]
    assert 0 < moved < 0.05 and abs(di) < 0.05
    assert np.all(c0.mass_redistribution == 0.0)


def test_light_node_mass_refuses_a_floor_the_grain_cannot_pay():
    m = np.array([1.0, 1.0, 1.0, 0.01, 0.01, 0.01, 0.01, 1.02])
    X = np.random.default_rng(0).standard_normal((8, 2))
    with pytest.raises(FloorError, match="more than half") as exc:
        raise_light_nodes(m, X, np.array([0, 8]), np.array([0.9]))
    assert exc.value.grain == 0


def test_light_node_mass_lengthens_the_assembled_step():
    from tests.test_spectrum import bonded_grains

    def dt(floor):
        case = bonded_grains("lanczos")
        for b in case["bodies"]:
            if b["model"] == "meshfree":
                b["options"] = {"min_node_mass": floor}
        return hybrid.build_scene(case).state.dt_critical

    assert dt(0.5) > 1.05 * dt(0.0)
