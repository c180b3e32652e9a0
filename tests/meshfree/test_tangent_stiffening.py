"""The bulk term of the step estimate follows the neo-Hookean tangent under large strain
(`hybrid.kernels.tangent`, docs/physics.md section 2, "The tangent at large strains")."""

import numpy as np
import pytest

from hybrid.kernels.mls_force import _stress
from hybrid.kernels.tangent import neo_hookean_tangent_change
from tests.meshfree.meshfree_cases import grains

E, NU = 2110.0, 0.3
LAM = E * NU / ((1 + NU) * (1 - 2 * NU))
MU = E / (2 * (1 + NU))


def _tangent(F, h=1e-6):
    """dP/dF at F by central differences, as a symmetric 4x4 matrix over (F00, F01, F10, F11)."""
    A = np.empty((4, 4))
    f = F.reshape(-1)
    for j in range(4):
        d = np.zeros(4)
        d[j] = h
        p = np.array(_stress(0, LAM, MU, *(f + d))[:4])
        m = np.array(_stress(0, LAM, MU, *(f - d))[:4])
        A[:, j] = (p - m) / (2 * h)
    return 0.5 * (A + A.T)


def test_change_is_zero_at_the_reference():
    assert neo_hookean_tangent_change(LAM, MU, 1.0, 0.0, 0.0, 1.0) == 0.0
    assert np.linalg.eigvalsh(_tangent(np.eye(2)))[-1] == pytest.approx(2 * (LAM + MU), rel=1e-6)


def test_change_bounds_the_distance_of_the_tangent_from_the_reference():
    rng = np.random.default_rng(3)
    A0 = _tangent(np.eye(2))
    worst = 0.0
    for _ in range(400):
        F = np.eye(2) + rng.uniform(-0.7, 0.7, (2, 2))
        if np.linalg.det(F) < 0.05:
            continue
        exact = np.abs(np.linalg.eigvalsh(_tangent(F) - A0)).max()
        bound = neo_hookean_tangent_change(LAM, MU, *F.reshape(-1))
        assert exact <= bound * (1 + 1e-6) + 1e-6, (F, exact, bound)
        worst = max(worst, exact / bound)
    assert worst > 0.3  # a bound of the right size, not only an upper one


def test_change_grows_without_bound_under_compression_and_is_inf_when_inverted():
    d = [neo_hookean_tangent_change(LAM, MU, s, 0.0, 0.0, 1.0) for s in (0.9, 0.5, 0.2, 0.05)]
    assert np.all(np.diff(d) > 0) and d[0] > 0.0 and d[-1] > 100 * 2 * (LAM + MU)
    assert neo_hookean_tangent_change(LAM, MU, -0.1, 0.0, 0.0, 1.0) == np.inf


def _largest_tangent_eigenvalue(comp, u, iters=300):
    """Largest eigenvalue of M^-1 K_t(u) by power iteration, K_t from central differences of
    the internal forces (in the mass-weighted coordinates, where the operator is symmetric)."""
    s = 1.0 / np.sqrt(comp.node_mass)[:, None]
    v = np.random.default_rng(0).standard_normal(u.shape)
    lam = 0.0
    for _ in range(iters):
        v /= np.linalg.norm(v)
        h = 1e-7 / np.abs(v * s).max()
        fp = np.zeros_like(u)
        fm = np.zeros_like(u)
        comp.internal_forces(u + h * v * s, fp)
        comp.internal_forces(u - h * v * s, fm)
        w = -(fp - fm) / (2 * h) * s
        lam = float(np.sum(v * w))
        v = w
    return lam


@pytest.mark.parametrize("F", [[[0.55, 0.0], [0.0, 0.7]], [[0.6, 0.25], [-0.1, 0.8]]])
def test_compressed_grain_estimate_bounds_the_tangent_frequency(F):
    """A grain held at a uniform compression: the reference estimate is too small for its
    tangent, the raised one bounds it."""
    comp = grains({"kind": "rectangle", "bounds": [0.0, 0.0, 3.0, 2.0]}, 0.35)
    st = comp.init_state()
    F = np.array(F)
    st["node_u"][:] = comp.node_X @ (F - np.eye(2)).T
    w_ref = comp.omega2_bulk()
    w_est = w_ref + comp.bulk_omega2_change(st)
    w_t = _largest_tangent_eigenvalue(comp, st["node_u"])
    assert w_t > 1.5 * w_ref  # the step of the reference state is not safe here
    assert w_t <= w_est
    assert w_est < 4 * w_t  # and the raised one is not far above what it bounds
    assert comp.bulk_omega2_change(comp.init_state()) == 0.0


def test_ejected_and_linear_grains_do_not_stiffen():
    comp = grains({"kind": "rectangle", "bounds": [0.0, 0.0, 3.0, 2.0]}, 0.35, model="linear-elastic")
    st = comp.init_state()
    st["node_u"][:] = -0.4 * comp.node_X
    assert comp.bulk_omega2_change(st) == 0.0
    comp = grains({"kind": "rectangle", "bounds": [0.0, 0.0, 3.0, 2.0]}, 0.35)
    st = comp.init_state()
    st["node_u"][:] = -0.4 * comp.node_X
    assert comp.bulk_omega2_change(st) > comp.omega2_bulk()
    st["body_ejected"][:] = True
    assert comp.bulk_omega2_change(st) == 0.0


def test_compressed_fem_body_estimate_bounds_the_tangent_frequency():
    """The same bound on a neo-Hookean FEM body (P1), its tangent from central differences."""
    from tests.fem.fem_cases import COBALT, body, build

    comp = build([body([0.0, 0.0, 3.0, 2.0], 0.4)], material=dict(COBALT, model="neo-hookean"))
    st = comp.init_state()
    assert comp.bulk_omega2_change(st) == 0.0
    F = np.array([[0.55, 0.1], [0.0, 0.7]])
    st["node_x"][:] = comp.node_X @ F.T
    x0 = st["node_x"].copy()
    n = 2 * comp.n_nodes
    s = np.repeat(1.0 / np.sqrt(comp.node_mass), 2)

    def force(x):
        st["node_x"][:] = x
        st["node_v"][:] = 0.0
        comp.compute_forces(st, 0.0)
        return st["node_f"].reshape(-1).copy()

    K = np.empty((n, n))
    h = 1e-7
    for j in range(n):
        d = np.zeros(n)
        d[j] = h
        K[:, j] = -(force((x0.reshape(-1) + d).reshape(-1, 2)) - force((x0.reshape(-1) - d).reshape(-1, 2))) / (2 * h)
    w_t = np.linalg.eigvalsh(0.5 * (K + K.T) * np.outer(s, s))[-1]
    st["node_x"][:] = x0
    w_ref = comp.omega2_bulk()
    w_est = w_ref + comp.bulk_omega2_change(st)
    assert w_t > 1.5 * w_ref
    assert w_t <= w_est < 4 * w_t
