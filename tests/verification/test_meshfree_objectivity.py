"""Objectivity: a rigid rotation of a neo-Hookean grain leaves it stress free."""

import numpy as np
import pytest

from tests.meshfree.meshfree_cases import grains

SHAPE = {"kind": "polygon", "vertices": [[0.0, 0.0], [3.0, -0.5], [4.2, 1.9], [2.0, 3.7], [-0.8, 2.1]]}


def _rotate(comp, st, angle, shift=(1.5, -0.7)):
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    st["node_u"][:] = comp.node_X @ R.T + np.asarray(shift) - comp.node_X


@pytest.mark.parametrize("angle", [np.pi / 2, 1.0, np.pi])
def test_mls_objectivity_rigid_rotation_is_stress_free(angle):
    E = 2110.0
    comp = grains(SHAPE, 0.3, model="neo-hookean", E=E)
    st = comp.init_state()
    _rotate(comp, st, angle)
    sigma, _ = comp.gauss_stress(st)
    assert np.abs(sigma).max() < 1e-8 * E
    comp.compute_forces(st, 0.0)
    # forces relative to those of a 1 % strain
    st2 = comp.init_state()
    st2["node_u"][:] = 0.01 * comp.node_X
    comp.compute_forces(st2, 0.0)
    assert np.abs(st["node_f"]).max() < 1e-8 * np.abs(st2["node_f"]).max()
    assert comp.energies(st)[1] < 1e-12 * comp.energies(st2)[1]


def test_mls_objectivity_linear_elastic_is_not_objective():
    """The same rotation stresses a small-strain material: the test above can fail."""
    E = 2110.0
    comp = grains(SHAPE, 0.3, model="linear-elastic", E=E)
    st = comp.init_state()
    _rotate(comp, st, np.pi / 2)
    sigma, _ = comp.gauss_stress(st)
    assert np.abs(sigma).max() > 0.1 * E


def test_mls_objectivity_stress_of_uniaxial_stretch():
    """Plane-strain neo-Hookean stress under a uniform stretch matches the closed form."""
    E, nu = 2110.0, 0.3
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    comp = grains(SHAPE, 0.3, E=E, nu=nu)
    st = comp.init_state()
    st["node_u"][:, 0] = 0.2 * comp.node_X[:, 0]
    sigma, _ = comp.gauss_stress(st)
    J = 1.2
    sxx = (mu * (J**2 - 1) + lam * np.log(J)) / J
    syy = lam * np.log(J) / J
    assert np.allclose(sigma[:, 0], sxx, rtol=1e-10)
    assert np.allclose(sigma[:, 1], syy, rtol=1e-10, atol=1e-9 * E)
    assert np.abs(sigma[:, 2]).max() < 1e-9 * E
