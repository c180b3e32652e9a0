"""Free vibration of a square meshfree block against a fine scikit-fem P2 reference."""

import numpy as np
import pytest
import scipy.linalg as sl

from hybrid.meshfree.stability import linear_stiffness
from tests.meshfree.meshfree_cases import grains, verlet

E, NU, RHO, SIDE = 2110.0, 0.3, 8900.0, 10.0


def _p2_reference(n=21):
    """First non-rigid angular frequency (rad/µs) of the free square, P2, consistent mass."""
    from scipy.sparse.linalg import eigsh
    from skfem import Basis, BilinearForm, ElementTriP2, ElementVector, MeshTri, asm
    from skfem.helpers import dot
    from skfem.models.elasticity import linear_elasticity

    m = MeshTri.init_tensor(np.linspace(0, SIDE, n), np.linspace(0, SIDE, n))
    basis = Basis(m, ElementVector(ElementTriP2()))
    lam, mu = E * NU / ((1 + NU) * (1 - 2 * NU)), E / (2 * (1 + NU))
    K = asm(linear_elasticity(lam, mu), basis)

    @BilinearForm
    def mass(u, v, w):
        return RHO * 1e-6 * dot(u, v)

    w, _ = eigsh(K, k=5, M=asm(mass, basis), sigma=-1.0)
    return float(np.sqrt(np.sort(w)[3]))


def _block(h):
    return grains({"kind": "rectangle", "bounds": [0.0, 0.0, SIDE, SIDE]}, h, E=E, nu=NU, density=RHO)


def _modes(comp):
    K = linear_stiffness(comp).toarray()
    M = np.repeat(comp.node_mass, 2)
    w, V = sl.eigh(K, np.diag(M))
    return w, V


@pytest.fixture(scope="module")
def reference():
    return _p2_reference()


def test_mls_vibration_first_frequency_matches_p2(reference):
    comp = _block(1.0)
    w, _ = _modes(comp)
    assert np.sum(w < 1e-6 * w[-1]) == 3  # rigid modes only, no spurious zero-energy mode
    omega = np.sqrt(w[3])
    print(f"omega_1 meshfree {omega:.4f}, P2 {reference:.4f} rad/us, error {omega / reference - 1:+.3%}")
    assert abs(omega / reference - 1) < 0.02
    # the critical step from the same eigenproblem
    assert np.isclose(comp.omega2_bulk(), w[-1], rtol=1e-8)


def test_mls_vibration_energy_conserved_over_50_periods(reference):
    comp = _block(1.0)
    w, V = _modes(comp)
    mode = V[:, 3].reshape(-1, 2)
    st = comp.init_state()
    st["node_u"][:] = 0.01 * SIDE * mode / np.abs(mode).max()  # ~1 % strain, neo-Hookean
    period = 2 * np.pi / np.sqrt(w[3])
    dt = 0.5 * 2.0 / np.sqrt(comp.omega2_bulk())
    n = int(np.ceil(50 * period / dt))
    e0 = sum(comp.energies(st))
    proj = []
    energy = []

    def record(k, t, s):
        proj.append((t, float(np.sum(comp.node_mass[:, None] * s["node_u"] * mode))))
        energy.append(sum(comp.energies(s)))

    verlet(comp, st, dt, n, every=1, callback=record)
    energy = np.array(energy)
    drift = np.abs(energy - e0).max() / e0
    t, q = np.array(proj).T
    up = np.nonzero((q[:-1] < 0) & (q[1:] >= 0))[0]
    tc = t[up] - q[up] * (t[up + 1] - t[up]) / (q[up + 1] - q[up])
    measured = (tc[-1] - tc[0]) / (len(tc) - 1)
    omega = 2 * np.pi / measured
    print(f"{n} steps, energy error {drift:.2e}, omega from the run {omega:.4f} vs P2 {reference:.4f}")
    assert drift < 0.005
    assert len(tc) >= 45
    assert abs(omega / reference - 1) < 0.02


@pytest.mark.slow
def test_mls_vibration_converges_with_spacing(reference):
    errs = []
    for h in (1.0, 0.5, 1 / 3):
        w, _ = _modes(_block(h))
        errs.append(abs(np.sqrt(w[3]) / reference - 1))
    rate = np.polyfit(np.log([1.0, 0.5, 1 / 3]), np.log(errs), 1)[0]
    print("errors", errs, "rate", rate)
    assert rate > 1.5
