"""MLS shape-function tables of one grain: supports, neighbour lists, the consistent correction.

The tables are computed once in the reference configuration (total Lagrangian) and stored
CSR-like: per evaluation point ``p`` the entries ``ptr[p]:ptr[p+1]`` hold the neighbour node,
``phi`` and ``grad phi``.
"""

import numpy as np
from scipy.spatial import cKDTree

from hybrid.kernels.mls_shape import (
    mls_shape_functions,
    mls_vc_assemble,
    mls_vc_apply,
    mls_vc_diagonal,
    mls_vc_matvec,
)

__all__ = ["support_radii", "neighbour_lists", "mls_tables", "consistent_correction", "MAX_NEIGHBOURS"]

#: largest neighbour list a point may have (kernels use fixed scratch of this size)
MAX_NEIGHBOURS = 256


def _images(nodes, period):
    """Nodes and their periodic images left and right: (pts, index, shift)."""
    n = len(nodes)
    if period is None:
        return nodes, np.arange(n, dtype=np.int64), np.zeros(n)
    pts = np.concatenate([nodes, nodes - [period, 0.0], nodes + [period, 0.0]])
    return pts, np.tile(np.arange(n, dtype=np.int64), 3), np.repeat([0.0, -period, period], n)


def support_radii(nodes, n_support, period=None, dilation=1.0):
    """Support radius of every node: ``dilation`` times the distance to its N_s-th nearest node.

    Parameters
    ----------
    nodes : (n, 2) float, µm
    n_support : int
        N_s (the node itself not counted).

    Returns
    -------
    (n,) float, µm
    """
    pts, _, _ = _images(nodes, period)
    k = min(n_support + 1, len(pts))
    d, _ = cKDTree(pts).query(nodes, k=k)
    return dilation * np.atleast_2d(d)[:, -1]


def neighbour_lists(points, nodes, radii, period=None):
    """Nodes (or periodic images) whose support covers each point.

    Returns
    -------
    ptr : (n_p + 1,) int64
    nbr : (nnz,) int64
    dx : (nnz, 2) float, µm
        ``X_I + shift - x_p``.
    rad : (nnz,) float, µm
    """
    pts, idx, shift = _images(nodes, period)
    rimg = radii[idx]
    tree = cKDTree(pts)
    cand = tree.query_ball_point(points, rimg.max())
    counts = np.fromiter((len(c) for c in cand), dtype=np.int64, count=len(points))
    flat = np.fromiter((j for c in cand for j in c), dtype=np.int64, count=int(counts.sum()))
    owner = np.repeat(np.arange(len(points)), counts)
    dxy = pts[flat] - points[owner]
    keep = np.hypot(dxy[:, 0], dxy[:, 1]) < rimg[flat]
    flat, owner, dxy = flat[keep], owner[keep], dxy[keep]
    # sort each list by node index (locality of the gathers)
    order = np.lexsort((idx[flat], owner))
    flat, owner, dxy = flat[order], owner[order], dxy[order]
    ptr = np.zeros(len(points) + 1, dtype=np.int64)
    np.cumsum(np.bincount(owner, minlength=len(points)), out=ptr[1:])
    return ptr, idx[flat], np.ascontiguousarray(dxy), np.ascontiguousarray(rimg[flat])


def mls_tables(points, nodes, radii, period=None):
    """phi and grad phi of every node at every point.

    Returns
    -------
    ptr, nbr, dx : as `neighbour_lists`
    phi : (nnz,) float
    dphi : (nnz, 2) float, 1/µm

    Raises
    ------
    ValueError
        If a point has fewer than 3 neighbours in general position, or more than
        `MAX_NEIGHBOURS` (the support size N_s is then too small or too large).
    """
    ptr, nbr, dx, rad = neighbour_lists(points, nodes, radii, period)
    counts = np.diff(ptr)
    if counts.max(initial=0) > MAX_NEIGHBOURS:
        raise ValueError(f"a point has {counts.max()} neighbours (> {MAX_NEIGHBOURS}): lower support_nodes")
    phi = np.empty(len(nbr))
    dphi = np.empty((len(nbr), 2))
    cond = np.empty(len(points))
    mls_shape_functions(ptr, dx, rad, phi, dphi, cond)
    if (counts < 3).any() or (cond < 1e-10).any():
        raise ValueError("MLS moment matrix singular at some point: raise support_nodes")
    return ptr, nbr, dx, phi, dphi


def consistent_correction(ptr, nbr, dx, w, dphi, b, n_nodes, tol=1e-13, max_iter=20000):
    """Correct grad phi at the Gauss points so that the quadrature is variationally consistent.

    Finds the smallest change ``delta`` (least squares over all entries) of the gradients
    such that, for every node ``I``, ``sum_g w_g grad~phi_I(x_g) = b_I = int_boundary phi_I n``
    (the divergence identity of the exact integral) while every Gauss point keeps exact
    reproduction of linear fields (``sum_I grad~phi_I = 0``, ``sum_I X_I grad~phi_I = 1``).
    The optimum is ``delta_g = w_g P_g lam`` with ``P_g`` the projector orthogonal to linear
    fields over the neighbours of ``g`` and ``(sum_g w_g^2 P_g) lam = r``; the system is
    solved by Jacobi-preconditioned conjugate gradients (singular but consistent: its null
    space, the linear fields, does not change ``delta``).

    Parameters
    ----------
    ptr, nbr, dx : Gauss-point neighbour lists (see `neighbour_lists`)
    w : (n_g,) float, µm^2
    dphi : (nnz, 2) float, 1/µm
        Corrected in place.
    b : (n_nodes, 2) float, µm
        Boundary integrals of phi_I n.

    Returns
    -------
    before : float
        Largest ``|sum_g w_g grad phi_I - b_I|`` over nodes before the correction, µm.
    after : float
        The same after.
    """
    r = b.copy()
    np.subtract.at(r, nbr, w[np.repeat(np.arange(len(w)), np.diff(ptr))][:, None] * dphi)
    before = float(np.abs(r).max(initial=0.0))
    lam = _solve_direct(ptr, nbr, dx, w, r, n_nodes, tol)
    if lam is None:
        lam = _solve_cg(ptr, nbr, dx, w, r, n_nodes, tol, max_iter)
    mls_vc_apply(ptr, nbr, dx, w, lam, dphi)
    r2 = b.copy()
    np.subtract.at(r2, nbr, w[np.repeat(np.arange(len(w)), np.diff(ptr))][:, None] * dphi)
    return before, float(np.abs(r2).max(initial=0.0))


def _solve_direct(ptr, nbr, dx, w, r, n_nodes, tol, refinements=30):
    """M lam = r by a sparse LU of M + eps I and iterative refinement (None if it stalls).

    M is singular (its null space, the linear fields, does not change the correction) and
    r is orthogonal to that null space, so the refinement lam += (M + eps I)^-1 (r - M lam)
    never excites it and converges on the rest at the rate eps / (mu_i + eps) per
    eigenvalue mu_i; eps = 1e-12 of the largest diagonal entry.
    """
    import scipy.sparse as sp
    from scipy.sparse.linalg import splu

    cnt = np.diff(ptr)
    m = int(np.sum(cnt * cnt))
    rows = np.empty(m, dtype=np.int64)
    cols = np.empty(m, dtype=np.int64)
    vals = np.empty(m)
    mls_vc_assemble(ptr, nbr, dx, w, rows, cols, vals)
    M = sp.csc_matrix((vals, (rows, cols)), shape=(n_nodes, n_nodes))
    del rows, cols, vals
    eps = 1e-12 * float(M.diagonal().max(initial=0.0))
    if not eps > 0:
        return np.zeros((n_nodes, 2))
    try:
        lu = splu((M + eps * sp.identity(n_nodes, format="csc")).tocsc())
    except RuntimeError:
        return None
    norm0 = np.sqrt(np.sum(r * r, axis=0)) + 1e-300
    lam = np.zeros((n_nodes, 2))
    res = r.copy()
    for _ in range(refinements):
        lam += lu.solve(res)
        res = r - M @ lam
        if np.all(np.sqrt(np.sum(res * res, axis=0)) <= tol * norm0):
            return lam
    return None


def _solve_cg(ptr, nbr, dx, w, r, n_nodes, tol, max_iter):
    """M lam = r by Jacobi-preconditioned conjugate gradients (matrix-free)."""
    diag = np.empty(n_nodes)
    mls_vc_diagonal(ptr, nbr, dx, w, diag)
    dinv = np.where(diag > 1e-300, 1.0 / np.where(diag > 1e-300, diag, 1.0), 0.0)[:, None]
    lam = np.zeros((n_nodes, 2))
    res = r.copy()
    z = dinv * res
    p = z.copy()
    rz = np.sum(res * z, axis=0)
    norm0 = np.sqrt(np.sum(r * r, axis=0)) + 1e-300
    q = np.empty_like(lam)
    for _ in range(max_iter):
        if np.all(np.sqrt(np.sum(res * res, axis=0)) <= tol * norm0):
            break
        mls_vc_matvec(ptr, nbr, dx, w, p, q)
        pq = np.sum(p * q, axis=0)
        alpha = np.where(pq > 0, rz / np.where(pq > 0, pq, 1.0), 0.0)
        lam += alpha * p
        res -= alpha * q
        z = dinv * res
        rz_new = np.sum(res * z, axis=0)
        beta = np.where(rz > 0, rz_new / np.where(rz > 0, rz, 1.0), 0.0)
        p = z + beta * p
        rz = rz_new
    return lam
