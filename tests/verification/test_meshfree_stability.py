"""The critical step of a free meshfree grain, from the largest eigenvalue at set-up, is tight."""

import numpy as np
import pytest

from hybrid.meshfree.stability import contact_bound, linear_stiffness
from tests.meshfree.meshfree_cases import grains, verlet

PENTAGON = {"kind": "polygon", "vertices": [[0.0, 0.0], [3.0, -0.5], [4.2, 1.9], [2.0, 3.7], [-0.8, 2.1]]}


def _grow(factor, model):
    comp = grains(PENTAGON, 0.35, model=model)
    dt = factor * 2.0 / np.sqrt(comp.omega2_bulk())
    st = comp.init_state()
    st["node_v"][:] = 1e-3 * np.random.default_rng(0).standard_normal(st["node_v"].shape)
    e0 = comp.energies(st)[0]
    try:
        verlet(comp, st, dt, 400)
        e = sum(comp.energies(st))
    except FloatingPointError:
        e = np.inf
    return (e if np.isfinite(e) else np.inf) / e0


@pytest.mark.parametrize("model", ["neo-hookean", "linear-elastic"])
def test_mls_stability_bounded_below_critical_step(model):
    assert _grow(0.95, model) < 1.5


@pytest.mark.parametrize("model", ["neo-hookean", "linear-elastic"])
def test_mls_stability_divergent_above_critical_step(model):
    assert _grow(1.05, model) > 1e6


def test_mls_stability_eigenvalue_matches_assembled_stiffness():
    comp = grains([PENTAGON, {"kind": "rectangle", "bounds": [6.0, 0.0, 9.0, 2.0]}], 0.2)
    assert 2 * comp.n_nodes > 600  # the Lanczos path
    K = linear_stiffness(comp)
    import scipy.sparse as sp
    from scipy.sparse.linalg import eigsh

    s = sp.diags(np.repeat(1 / np.sqrt(comp.node_mass), 2))
    lam = eigsh(s @ K @ s, k=1, which="LA", return_eigenvectors=False)[0]
    assert comp.omega2_bulk() == pytest.approx(lam, rel=1e-8)


def test_mls_stability_contact_bound_single_point():
    """One spring on one boundary point: the bound equals k sum phi^2 / m for that point alone."""
    comp = grains(PENTAGON, 0.35)
    k = np.zeros(comp.n_boundary)
    b = 5
    k[b] = 1e4
    j = comp.b_nbr[comp.b_ptr[b]:comp.b_ptr[b + 1]]
    phi = comp.b_phi[comp.b_ptr[b]:comp.b_ptr[b + 1]]
    s = 1 / np.sqrt(comp.node_mass[j])
    exact = np.linalg.eigvalsh(1e4 * np.outer(phi * s, phi * s))[-1]
    bound = contact_bound(comp, k)
    assert exact == pytest.approx(1e4 * comp.boundary_inv_mass[b], rel=1e-12)
    assert exact <= bound * (1 + 1e-12)
    assert bound < 3 * exact
