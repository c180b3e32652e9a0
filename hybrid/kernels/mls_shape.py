"""MLS shape functions (linear basis, cubic-spline weight) and their gradient correction.

Set-up kernels: they run once per scene, on the reference configuration.
"""

import numpy as np
from numba import njit

__all__ = [
    "mls_cubic_spline",
    "mls_shape_functions",
    "mls_vc_matvec",
    "mls_vc_diagonal",
    "mls_vc_apply",
]


@njit(cache=True)
def mls_cubic_spline(s):
    """Cubic-spline weight w(s) and dw/ds for s = distance / support radius (0 beyond 1)."""
    if s <= 0.5:
        return 2.0 / 3.0 - 4.0 * s * s + 4.0 * s * s * s, -8.0 * s + 12.0 * s * s
    if s < 1.0:
        t = 1.0 - s
        return 4.0 / 3.0 * t * t * t, -4.0 * t * t
    return 0.0, 0.0


@njit(cache=True)
def mls_shape_functions(ptr, dx, radius, phi_out, dphi_out, cond_out):
    """Shape functions and gradients at evaluation points from their neighbour lists.

    Parameters
    ----------
    ptr : (n_p + 1,) int64
        Neighbour list of point ``p`` is entries ``ptr[p]:ptr[p+1]``.
    dx : (nnz, 2) float, µm
        ``X_I - x_p``: reference position of the neighbour (periodic image) minus the point.
    radius : (nnz,) float, µm
        Support radius of the neighbour node.
    phi_out : (nnz,) float
        phi_I(x_p).
    dphi_out : (nnz, 2) float, 1/µm
        grad phi_I(x_p).
    cond_out : (n_p,) float
        Reciprocal condition estimate of the scaled moment matrix (0: singular).
    """
    n_p = ptr.shape[0] - 1
    for p in range(n_p):
        a, b = ptr[p], ptr[p + 1]
        c = 0.0
        for k in range(a, b):
            c = max(c, radius[k])
        c = 1.0 / c
        A = np.zeros((3, 3))
        Ax = np.zeros((3, 3))
        Ay = np.zeros((3, 3))
        for k in range(a, b):
            ddx, ddy = dx[k, 0], dx[k, 1]
            r = np.sqrt(ddx * ddx + ddy * ddy)
            w, dws = mls_cubic_spline(r / radius[k])
            if r > 0.0:
                gx = -dws * ddx / (r * radius[k])
                gy = -dws * ddy / (r * radius[k])
            else:
                gx = 0.0
                gy = 0.0
            pk = (1.0, c * ddx, c * ddy)
            for i in range(3):
                for j in range(3):
                    pp = pk[i] * pk[j]
                    A[i, j] += w * pp
                    Ax[i, j] += gx * pp
                    Ay[i, j] += gy * pp
        # explicit inverse of the symmetric 3x3 moment matrix
        c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
        c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
        c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
        det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
        norm = 0.0
        for i in range(3):
            for j in range(3):
                norm = max(norm, abs(A[i, j]))
        if norm == 0.0 or abs(det) < 1e-14 * norm * norm * norm:
            cond_out[p] = 0.0
            for k in range(a, b):
                phi_out[k] = 0.0
                dphi_out[k, 0] = 0.0
                dphi_out[k, 1] = 0.0
            continue
        inv = np.empty((3, 3))
        inv[0, 0] = c00
        inv[1, 0] = c01
        inv[2, 0] = c02
        inv[0, 1] = A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]
        inv[1, 1] = A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]
        inv[2, 1] = A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]
        inv[0, 2] = A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]
        inv[1, 2] = A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]
        inv[2, 2] = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        inorm = 0.0
        for i in range(3):
            for j in range(3):
                inv[i, j] /= det
                inorm = max(inorm, abs(inv[i, j]))
        cond_out[p] = 1.0 / (norm * inorm * 9.0)
        # gamma = A^-1 p(x), p(x) = (1, 0, 0); d gamma = A^-1 (dp - dA gamma)
        g = np.empty(3)
        for i in range(3):
            g[i] = inv[i, 0]
        rx = np.empty(3)
        ry = np.empty(3)
        for i in range(3):
            sx = 0.0
            sy = 0.0
            for j in range(3):
                sx += Ax[i, j] * g[j]
                sy += Ay[i, j] * g[j]
            rx[i] = (c if i == 1 else 0.0) - sx
            ry[i] = (c if i == 2 else 0.0) - sy
        gxv = np.zeros(3)
        gyv = np.zeros(3)
        for i in range(3):
            for j in range(3):
                gxv[i] += inv[i, j] * rx[j]
                gyv[i] += inv[i, j] * ry[j]
        for k in range(a, b):
            ddx, ddy = dx[k, 0], dx[k, 1]
            r = np.sqrt(ddx * ddx + ddy * ddy)
            w, dws = mls_cubic_spline(r / radius[k])
            if r > 0.0:
                gx = -dws * ddx / (r * radius[k])
                gy = -dws * ddy / (r * radius[k])
            else:
                gx = 0.0
                gy = 0.0
            p0, p1, p2 = 1.0, c * ddx, c * ddy
            gp = g[0] * p0 + g[1] * p1 + g[2] * p2
            phi_out[k] = w * gp
            dphi_out[k, 0] = gx * gp + w * (gxv[0] * p0 + gxv[1] * p1 + gxv[2] * p2)
            dphi_out[k, 1] = gy * gp + w * (gyv[0] * p0 + gyv[1] * p1 + gyv[2] * p2)


@njit(cache=True)
def _basis(dx, a, b, q):
    """Orthonormal basis (columns of q[:n]) of (1, dx, dy) over entries a:b (Gram-Schmidt x2)."""
    n = b - a
    for i in range(n):
        q[i, 0] = 1.0
        q[i, 1] = dx[a + i, 0]
        q[i, 2] = dx[a + i, 1]
    for j in range(3):
        for _ in range(2):
            for m in range(j):
                s = 0.0
                for i in range(n):
                    s += q[i, m] * q[i, j]
                for i in range(n):
                    q[i, j] -= s * q[i, m]
        s = 0.0
        for i in range(n):
            s += q[i, j] * q[i, j]
        s = 1.0 / np.sqrt(s)
        for i in range(n):
            q[i, j] *= s


@njit(cache=True)
def mls_vc_matvec(ptr, nbr, dx, w, v, out):
    """out = M v with M = sum_g w_g^2 P_g, P_g the projector orthogonal to linear fields.

    Parameters
    ----------
    ptr : (n_g + 1,) int64
    nbr : (nnz,) int64
        Node of each entry.
    dx : (nnz, 2) float, µm
        Relative reference position of the entry's node.
    w : (n_g,) float, µm^2
        Gauss weights.
    v : (n_nodes, 2) float
    out : (n_nodes, 2) float
    """
    out[:] = 0.0
    n_g = ptr.shape[0] - 1
    q = np.empty((256, 3))
    for g in range(n_g):
        a, b = ptr[g], ptr[g + 1]
        n = b - a
        _basis(dx, a, b, q)
        ww = w[g] * w[g]
        for d in range(2):
            c0 = 0.0
            c1 = 0.0
            c2 = 0.0
            for i in range(n):
                vi = v[nbr[a + i], d]
                c0 += q[i, 0] * vi
                c1 += q[i, 1] * vi
                c2 += q[i, 2] * vi
            for i in range(n):
                pv = v[nbr[a + i], d] - (q[i, 0] * c0 + q[i, 1] * c1 + q[i, 2] * c2)
                out[nbr[a + i], d] += ww * pv


@njit(cache=True)
def mls_vc_diagonal(ptr, nbr, dx, w, out):
    """Diagonal of M (Jacobi preconditioner): out (n_nodes,)."""
    out[:] = 0.0
    n_g = ptr.shape[0] - 1
    q = np.empty((256, 3))
    for g in range(n_g):
        a, b = ptr[g], ptr[g + 1]
        _basis(dx, a, b, q)
        for i in range(b - a):
            out[nbr[a + i]] += w[g] * w[g] * (1.0 - q[i, 0] ** 2 - q[i, 1] ** 2 - q[i, 2] ** 2)


@njit(cache=True)
def mls_vc_apply(ptr, nbr, dx, w, lam, dphi):
    """dphi += w_g P_g lam at every Gauss point (the least-norm consistent correction).

    Parameters
    ----------
    lam : (n_nodes, 2) float
        Solution of M lam = r.
    dphi : (nnz, 2) float, 1/µm
        Corrected in place.
    """
    n_g = ptr.shape[0] - 1
    q = np.empty((256, 3))
    for g in range(n_g):
        a, b = ptr[g], ptr[g + 1]
        n = b - a
        _basis(dx, a, b, q)
        for d in range(2):
            c0 = 0.0
            c1 = 0.0
            c2 = 0.0
            for i in range(n):
                vi = lam[nbr[a + i], d]
                c0 += q[i, 0] * vi
                c1 += q[i, 1] * vi
                c2 += q[i, 2] * vi
            for i in range(n):
                pv = lam[nbr[a + i], d] - (q[i, 0] * c0 + q[i, 1] * c1 + q[i, 2] * c2)
                dphi[a + i, d] += w[g] * pv


@njit(cache=True)
def mls_vc_assemble(ptr, nbr, dx, w, rows, cols, vals):
    """COO entries of M = sum_g w_g^2 P_g (duplicates to be summed), n_g^2 per Gauss point.

    Parameters
    ----------
    ptr, nbr, dx, w : as `mls_vc_matvec`
    rows, cols : (sum_g n_g^2,) int64, out
    vals : (sum_g n_g^2,) float, out
    """
    n_g = ptr.shape[0] - 1
    q = np.empty((256, 3))
    k = 0
    for g in range(n_g):
        a, b = ptr[g], ptr[g + 1]
        n = b - a
        _basis(dx, a, b, q)
        ww = w[g] * w[g]
        for i in range(n):
            for j in range(n):
                p = -(q[i, 0] * q[j, 0] + q[i, 1] * q[j, 1] + q[i, 2] * q[j, 2])
                if i == j:
                    p += 1.0
                rows[k] = nbr[a + i]
                cols[k] = nbr[a + j]
                vals[k] = ww * p
                k += 1
