"""Triangular solves with the factors of a sparse LU (SuperLU's ``Pr A Pc = L U``).

SuperLU's own ``solve`` runs its supernodal triangular solves at about 0.2 GFlop/s on the
factors of `hybrid.mass_scaling` (18 ms a solve on the paper's 42 811 bonds, 1.9e6 entries
in L + U); these column-oriented substitutions over the CSC factors, with the diagonal
first in every column of L and last in every column of U (`lu_factors`), take a few.
"""

import numpy as np
from numba import njit

__all__ = ["lu_factors", "lu_solve"]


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
