"""Critical time step of meshfree grains: bulk eigenvalue and contact-spring bound."""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, eigsh

__all__ = ["largest_eigenvalue", "contact_bound", "linear_stiffness"]


def largest_eigenvalue(comp, tol=1e-10):
    """Largest eigenvalue of M^-1 K (1/µs^2), K the tangent stiffness at the reference state.

    The neo-Hookean tangent at F = 1 equals the linear-elastic stiffness, so K v is the
    small-strain internal force of the displacement v, computed by the stepping kernel
    itself (matrix-free); Lanczos (ARPACK) on the symmetric M^-1/2 K M^-1/2. The grains are
    independent (block-diagonal K), so this is the largest over grains.
    """
    n = 2 * comp.n_nodes
    if n == 0:
        return 0.0
    s = np.repeat(np.sqrt(comp.node_inv_m), 2)

    def mv(x):
        u = np.ascontiguousarray((s * np.ravel(x)).reshape(-1, 2))
        f = np.zeros_like(u)
        comp.internal_forces(u, f, linear=True)
        return -s * f.ravel()

    if n <= 600:
        K = np.column_stack([mv(e) for e in np.eye(n)])
        return float(np.linalg.eigvalsh(0.5 * (K + K.T))[-1])
    op = LinearOperator((n, n), matvec=mv, dtype=np.float64)
    v0 = np.random.default_rng(0).standard_normal(n)
    return float(eigsh(op, k=1, which="LA", tol=tol, v0=v0, return_eigenvectors=False)[0])


def contact_bound(comp, k_point):
    """Gershgorin bound of M^-1/2 K_c M^-1/2 for contact springs on boundary points (1/µs^2).

    ``K_c = sum_b k_b phi_b phi_b^T``; for one isolated point this is ``k_b sum_j phi_j^2 /
    m_j = k_b * boundary_inv_mass[b]``; overlapping points add up row by row.

    Parameters
    ----------
    k_point : (n_boundary,) or (n_boundary, k) float, N/m/µm
    """
    k = np.asarray(k_point, dtype=np.float64)
    if k.ndim == 2:
        k = k[:, 0]
    if comp.n_boundary == 0 or not k.any():
        return 0.0
    s = np.sqrt(comp.node_inv_m)
    a = np.abs(comp.b_phi) * s[comp.b_nbr]
    t = np.bincount(comp.b_owner, a, comp.n_boundary)
    row = np.bincount(comp.b_nbr, a * (k * t)[comp.b_owner], comp.n_nodes) * s
    return float(row.max())


def linear_stiffness(comp):
    """Assembled small-strain stiffness K (2n x 2n sparse, N/m/µm), DOF order (x0, y0, x1, ...).

    For tests and eigen analyses of small bodies (Python loop over Gauss points).
    """
    rows, cols, vals = [], [], []
    nb = len(comp.body_index)
    for b in range(nb):
        lam, mu = comp.body_lam[b], comp.body_mu[b]
        D = np.array([[lam + 2 * mu, lam, 0], [lam, lam + 2 * mu, 0], [0, 0, mu]])
        for g in range(comp.body_gp[b], comp.body_gp[b + 1]):
            a0, a1 = comp.gp_ptr[g], comp.gp_ptr[g + 1]
            j = comp.gp_nbr[a0:a1].astype(np.int64)
            d = comp.gp_dphi[a0:a1].astype(np.float64)
            B = np.zeros((3, 2 * len(j)))
            B[0, 0::2] = d[:, 0]
            B[1, 1::2] = d[:, 1]
            B[2, 0::2] = d[:, 1]
            B[2, 1::2] = d[:, 0]
            Kg = comp.gp_w[g] * B.T @ D @ B
            dof = np.empty(2 * len(j), dtype=np.int64)
            dof[0::2] = 2 * j
            dof[1::2] = 2 * j + 1
            rows.append(np.repeat(dof, len(dof)))
            cols.append(np.tile(dof, len(dof)))
            vals.append(Kg.ravel())
    n = 2 * comp.n_nodes
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
