"""Critical time step of meshfree grains: bulk eigenvalue and contact-spring bound."""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, eigsh

__all__ = ["largest_eigenvalue", "gram_eigenvalue", "contact_bound", "point_stiffness", "linear_stiffness"]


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
    s = np.repeat(np.sqrt(comp.node_inv_mass), 2)

    def mv(x):
        u = np.ascontiguousarray((s * np.ravel(x)).reshape(-1, 2))
        f = np.zeros_like(u)
        comp.internal_forces(u, f, linear=True)
        return -s * f.ravel()

    return _largest_symmetric(mv, n, tol, dense_below=600)


def _largest_symmetric(mv, n, tol, dense_below):
    """Largest eigenvalue of the symmetric operator ``mv`` (n x n): dense below
    ``dense_below``, else Lanczos (ARPACK) from a seeded start vector."""
    if n <= dense_below:
        K = np.column_stack([mv(e) for e in np.eye(n)])
        return float(np.linalg.eigvalsh(0.5 * (K + K.T))[-1])
    op = LinearOperator((n, n), matvec=mv, dtype=np.float64)
    v0 = np.random.default_rng(0).standard_normal(n)
    return float(eigsh(op, k=1, which="LA", tol=tol, v0=v0, return_eigenvectors=False)[0])


def gram_eigenvalue(comp, tol=1e-10):
    """Largest eigenvalue of M^-1 G (1/(µs^2 MPa)) over the neo-Hookean grains, G = sum_g w_g
    grad phi grad phi^T the gradient Gram matrix of their Gauss points: the bulk eigenvalue of
    a material whose tangent is the identity, which scales the change of the neo-Hookean
    tangent at large strain into the step estimate (`hybrid.kernels.tangent`).  The vector
    form ``G (x) 1`` has the same eigenvalues as the scalar one; Lanczos as above.
    """
    from hybrid.kernels.mls_force import mls_gradient_gram

    nh = np.repeat(comp.body_model == 0, np.diff(comp.body_node))
    n = int(comp.n_nodes)
    if n == 0 or not nh.any():
        return 0.0
    s = np.where(nh, np.sqrt(comp.node_inv_mass), 0.0)

    def mv(x):
        y = np.zeros(n)
        mls_gradient_gram(comp.gp_ptr, comp.gp_nbr, comp.gp_dphi, comp.gp_w, s * np.ravel(x), y)
        return s * y

    return _largest_symmetric(mv, n, tol, dense_below=300)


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
    s = np.sqrt(comp.node_inv_mass)
    a = np.abs(comp.b_phi) * s[comp.b_nbr]
    t = np.bincount(comp.b_owner, a, comp.n_boundary)
    row = np.bincount(comp.b_nbr, a * (k * t)[comp.b_owner], comp.n_nodes)
    return float(row.max())


def point_stiffness(comp, rec):
    """Contact stiffness per boundary point (n_boundary,) N/m/µm from the interface's records.

    A record's spring (the larger of its normal and tangential stiffness, the two act in
    orthogonal directions) goes to its point on side a, and to the two end points of its
    segment on side b in proportion (1 - xi, xi); as in the rigid component, each side takes
    ``1 + sqrt(w_other / w_self)`` times it, so that the sum over sides bounds the coupled
    stiffness.  Row-sum lumping of a segment's rank-one coupling keeps an upper bound.
    """
    k = np.zeros(comp.n_boundary)
    if not rec.get("count", 0) or comp.n_boundary == 0:
        return k
    off = comp.point_offset
    kk = np.maximum(rec["k_n"], rec["k_t"])
    fa, fb = rec["a_share"], rec["b_share"]
    for pts, wt, f in ((rec["a_point"], np.ones_like(kk), fa), (rec["b_point0"], 1.0 - rec["xi"], fb),
                       (rec["b_point1"], rec["xi"], fb)):
        loc = pts - off
        m = (loc >= 0) & (loc < comp.n_boundary)
        np.add.at(k, loc[m], (f * wt * kk)[m])
    return k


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
