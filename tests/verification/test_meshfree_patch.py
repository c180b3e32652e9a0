"""Patch tests of the MLS grains: affine fields reproduced, interior forces vanish."""

import numpy as np
import pytest

from hybrid.geometry import shape_polygon
from hybrid.meshfree.geometry import _segment_distance
from tests.meshfree.meshfree_cases import grains

SHAPES = [
    {"kind": "rectangle", "bounds": [0.0, 0.0, 4.0, 3.0]},
    {"kind": "disc", "center": [3.0, 4.0], "radius": 2.3, "sides": 17},
    {"kind": "polygon", "vertices": [[0.0, 0.0], [3.0, -0.5], [4.2, 1.9], [2.0, 3.7], [-0.8, 2.1]]},
]
A = np.array([[0.011, 0.004], [-0.002, 0.006]])
C = np.array([0.3, -0.2])


def _interior(comp, shape):
    """Nodes whose support does not reach the contour (their exact force integral is zero)."""
    v = shape_polygon(shape)
    d = _segment_distance(comp.node_X, v, np.roll(v, -1, axis=0))
    from hybrid.meshfree.shape import support_radii

    r = support_radii(comp.node_X, 8)
    return d > r + 1e-9


@pytest.mark.parametrize("shape", SHAPES, ids=["rectangle", "disc", "pentagon"])
@pytest.mark.parametrize("gp", [1, 3])
def test_mls_patch_affine_field_reproduced(shape, gp):
    comp = grains(shape, 0.4, options={"gauss_points": gp})
    st = comp.init_state()
    st["node_u"][:] = comp.node_X @ A.T + C
    # boundary points
    xb, vb = np.zeros((comp.n_boundary, 2)), np.zeros((comp.n_boundary, 2))
    comp.boundary_kinematics(st, xb, vb)
    exact = comp.b_x + comp.b_x @ A.T + C
    assert np.abs(xb - exact).max() < 1e-10
    # Gauss points: displacement through phi, gradient through grad phi
    from hybrid.meshfree.shape import mls_tables, support_radii
    from hybrid.meshfree.stress import deformation_gradient

    r = support_radii(comp.node_X, 8)
    ptr, nbr, _, phi, _ = mls_tables(comp.gp_x, comp.node_X, r)
    own = np.repeat(np.arange(len(comp.gp_w)), np.diff(ptr))
    ug = np.zeros((len(comp.gp_w), 2))
    np.add.at(ug, own, phi[:, None] * st["node_u"][nbr])
    assert np.abs(ug - (comp.gp_x @ A.T + C)).max() < 1e-10
    F = deformation_gradient(comp, st["node_u"])
    assert np.abs(F - (np.eye(2) + A)).max() < 1e-10


@pytest.mark.parametrize("shape", SHAPES, ids=["rectangle", "disc", "pentagon"])
@pytest.mark.parametrize("model", ["neo-hookean", "linear-elastic"])
def test_mls_patch_interior_forces_vanish_with_correction(shape, model):
    comp = grains(shape, 0.3, model=model)
    st = comp.init_state()
    st["node_u"][:] = comp.node_X @ A.T + C
    comp.compute_forces(st, 0.0)
    f = np.hypot(*st["node_f"].T)
    inner = _interior(comp, shape)
    assert inner.sum() > 10
    assert f[inner].max() < 1e-8 * f.max()
    # the boundary forces are the tractions of the uniform stress: they sum to zero
    assert np.abs(st["node_f"].sum(axis=0)).max() < 1e-9 * f.max()


@pytest.mark.parametrize("shape", SHAPES, ids=["rectangle", "disc", "pentagon"])
def test_mls_patch_plain_gauss_quadrature_fails(shape):
    """Without the correction the weak-form patch test fails: the reason for the correction."""
    comp = grains(shape, 0.3, options={"integration_correction": False})
    st = comp.init_state()
    st["node_u"][:] = comp.node_X @ A.T
    comp.compute_forces(st, 0.0)
    f = np.hypot(*st["node_f"].T)
    err = f[_interior(comp, shape)].max() / f.max()
    print(f"weak-form patch error without correction: {err:.2e}, consistency error {comp.vc_error[0, 0]:.2e} um")
    assert err > 1e-4
    assert comp.vc_error[0, 1] > 1e-4


def test_mls_patch_correction_error_reported():
    comp = grains(SHAPES[1], 0.3)
    before, after = comp.vc_error[0]
    assert before > 1e-4 and after < 1e-12
