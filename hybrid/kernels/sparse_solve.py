"""Triangular solves with the factors of a sparse LU (SuperLU's ``Pr A Pc = L U``).

SuperLU's own ``solve`` runs its supernodal triangular solves at about 0.2 GFlop/s on the
factors of `hybrid.mass_scaling` (18 ms a solve on the paper's 42 811 bonds, 1.9e6 entries
in L + U); these column-oriented substitutions over the CSC factors, with the diagonal
first in every column of L and last in every column of U (`lu_factors`), take a few.

`dense_cholesky` and `drop_rows` solve with the same factors a system from which rows and
columns have been removed (`hybrid.mass_scaling.BondMassScaling.drop_broken`).
"""

import numpy as np
from numba import njit

__all__ = ["lu_factors", "lu_solve", "dense_cholesky", "drop_rows"]


def lu_factors(lu):
    """The arrays of `lu_solve` from a ``scipy.sparse.linalg.SuperLU``: ``(Lp, Li, Lx, Up,
    Ui, Ux, perm_r, perm_c)``, the factors' columns sorted by row."""
    n = lu.shape[0]
    L, U = lu.L.tocsc(), lu.U.tocsc()
    L.sort_indices()
    U.sort_indices()
    Lp, Li = L.indptr.astype(np.int64), L.indices.astype(np.int64)
    Up, Ui = U.indptr.astype(np.int64), U.indices.astype(np.int64)
    cols = np.arange(n)
    if n and not (np.all(np.diff(Lp) > 0) and np.all(Li[Lp[:-1]] == cols)
                  and np.all(np.diff(Up) > 0) and np.all(Ui[Up[1:] - 1] == cols)):
        raise ValueError("an LU factor without its full diagonal")
    return (Lp, Li, np.ascontiguousarray(L.data, np.float64), Up, Ui,
            np.ascontiguousarray(U.data, np.float64), lu.perm_r.astype(np.int64),
            lu.perm_c.astype(np.int64))


@njit(cache=True)
def lu_solve(Lp, Li, Lx, Up, Ui, Ux, perm_r, perm_c, b):
    """``x`` with ``A x = b`` for ``Pr A Pc = L U`` (`lu_factors`): ``x[i] = z[perm_c[i]]``,
    ``L U z = Pr b``, ``(Pr b)[perm_r[i]] = b[i]``."""
    n = b.shape[0]
    z = np.empty(n)
    for i in range(n):
        z[perm_r[i]] = b[i]
    for j in range(n):  # L: diagonal first in its column
        zj = z[j] / Lx[Lp[j]]
        z[j] = zj
        if zj != 0.0:
            for k in range(Lp[j] + 1, Lp[j + 1]):
                z[Li[k]] -= Lx[k] * zj
    for j in range(n - 1, -1, -1):  # U: diagonal last in its column
        last = Up[j + 1] - 1
        zj = z[j] / Ux[last]
        z[j] = zj
        if zj != 0.0:
            for k in range(Up[j], last):
                z[Ui[k]] -= Ux[k] * zj
    x = np.empty(n)
    for i in range(n):
        x[i] = z[perm_c[i]]
    return x


@njit(cache=True)
def dense_cholesky(C):
    """Lower L with ``L L^T = C`` (symmetric positive definite, the lower triangle read)."""
    m = C.shape[0]
    L = np.zeros((m, m))
    for j in range(m):
        d = C[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if not d > 0.0:
            raise ValueError("the dropped rows' block of S^-1 is not positive definite")
        L[j, j] = np.sqrt(d)
        for i in range(j + 1, m):
            e = C[i, j]
            for k in range(j):
                e -= L[i, k] * L[j, k]
            L[i, j] = e / L[j, j]
    return L


@njit(cache=True)
def drop_rows(y, rows, Z, L):
    """``y - Z C^-1 y_R`` (in place; ``C = L L^T``, `dense_cholesky`), then ``y_R = 0``
    exactly: with ``y = S^-1 r`` and ``Z = S^-1 E_R``, ``C = Z_R``, the solution of S with
    the rows and columns R removed (`hybrid.mass_scaling.BondMassScaling.drop_broken`)."""
    m = rows.shape[0]
    lam = np.empty(m)
    for i in range(m):  # L lam = y_R
        e = y[rows[i]]
        for k in range(i):
            e -= L[i, k] * lam[k]
        lam[i] = e / L[i, i]
    for i in range(m - 1, -1, -1):  # L^T lam = ...
        e = lam[i]
        for k in range(i + 1, m):
            e -= L[k, i] * lam[k]
        lam[i] = e / L[i, i]
    for i in range(y.shape[0]):
        acc = 0.0
        for j in range(m):
            acc += Z[i, j] * lam[j]
        y[i] -= acc
    for i in range(m):
        y[rows[i]] = 0.0
