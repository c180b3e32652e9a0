"""Internal forces of FEM bodies: fused block-CSR kernels (linear) and element loop (neo-Hookean).

All arrays are flat over every FEM body of a scene.  Lengths µm, stresses MPa, masses in the
internal unit (1e-6 kg/m per unit thickness), forces N/m.
"""

import numpy as np
from numba import njit, prange

from hybrid.kernels.tangent import neo_hookean_tangent_change

__all__ = [
    "fem_sym_forces", "fem_bsr_forces_parallel", "fem_sym_energy",
    "fem_bsr_energy",
    "fem_neo_hookean_forces", "fem_neo_hookean_energy", "fem_neo_hookean_tangent_change", "fem_gauss_stress",
]

# No fastmath flags (docs/physics.md, 2.1 "Determinism: threads and floating point"):
# reassociation makes the sums depend on the vector width of the CPU, contraction on whether
# it has FMA; without them every x86-64 processor computes the same bits.  Measured:
# fastmath=True made fem_sym_forces 5-15 % faster (mostly the FMA contraction) and the
# threaded row kernel 20-50 % slower.


@njit(cache=True)
def _bsr_row(i, indptr, indices, blocks, x, X):
    fx = 0.0
    fy = 0.0
    for k in range(indptr[i], indptr[i + 1]):
        j = indices[k]
        ux = x[2 * j] - X[2 * j]
        uy = x[2 * j + 1] - X[2 * j + 1]
        fx += blocks[4 * k] * ux + blocks[4 * k + 1] * uy
        fy += blocks[4 * k + 2] * ux + blocks[4 * k + 3] * uy
    return fx, fy


@njit(cache=True)
def _gravity_damping_forces(n, v, mass, damping, gravity, f_ext, v_force, keep_v, f):
    """Start the force accumulator: ``f = m (g - c v) + f_ext`` (overwritten), keeping the
    velocity the damping used in ``v_force`` (flat (2n,) arrays)."""
    gx = gravity[0]
    gy = gravity[1]
    if keep_v:
        for i in range(n):
            m = mass[i]
            c = damping[i]
            f[2 * i] = m * (gx - c * v[2 * i]) + f_ext[2 * i]
            f[2 * i + 1] = m * (gy - c * v[2 * i + 1]) + f_ext[2 * i + 1]
            v_force[2 * i] = v[2 * i]
            v_force[2 * i + 1] = v[2 * i + 1]
    else:  # no damping anywhere: v is not read
        for i in range(n):
            m = mass[i]
            f[2 * i] = m * gx + f_ext[2 * i]
            f[2 * i + 1] = m * gy + f_ext[2 * i + 1]


@njit(cache=True)
def fem_sym_forces(indptr, indices, blocks, x, X, v, mass, damping, gravity, f_ext,
                   v_force, keep_v, f):
    """Zero and fill nodal forces ``f = -K (x - X) + m (g - c v) + f_ext`` from the upper
    block triangle of a symmetric K.

    Every stored off-diagonal block ``K_ij`` (j > i) acts twice, ``f_i -= K_ij u_j`` and
    ``f_j -= K_ij^T u_i``, so the matrix streams through memory once at half the size of the
    full block-CSR.  All vectors are flat views ``(2 n,)`` of ``(n, 2)`` arrays (DOF
    ``2 i + c``).  Serial: the scatter to ``f_j`` is not thread-safe.

    Parameters
    ----------
    indptr : (n + 1,) uint32 or uint64
        Block-row pointers of the upper triangle (the diagonal block first in every row).
    indices : (nnzb,) uint32 or uint64
        Block column (node) indices, ascending in a row, ``indices[indptr[i]] == i``
        (unsigned: no wrap-around test; 32-bit: half the index traffic).
    blocks : (4 nnzb,) float64, N/m/µm
        Stiffness blocks, row-major ``k00, k01, k10, k11``.
    x, X : (2 n,) float, µm
        Current and reference node positions.
    v : (2 n,) float, m/s
    mass : (n,) float
        Lumped node masses.
    damping : (n,) float, 1/µs
        Mass-proportional damping rate of each node.
    gravity : (2,) float, µm/µs^2
    f_ext : (2 n,) float, N/m
        Constant external nodal forces.
    v_force : (2 n,) float, m/s
        Output when ``keep_v``: the velocity the damping force used.
    keep_v : bool
        True when some node is damped; False: every ``damping`` is 0 and ``v`` is not read.
    f : (2 n,) float, N/m
        Output, overwritten.
    """
    n = len(mass)
    _gravity_damping_forces(n, v, mass, damping, gravity, f_ext, v_force, keep_v, f)
    for i in range(n):
        uix = x[2 * i] - X[2 * i]
        uiy = x[2 * i + 1] - X[2 * i + 1]
        k0 = indptr[i]
        k1 = indptr[i + 1]
        if k1 == k0:
            continue
        fx = blocks[4 * k0] * uix + blocks[4 * k0 + 1] * uiy
        fy = blocks[4 * k0 + 2] * uix + blocks[4 * k0 + 3] * uiy
        for k in range(k0 + 1, k1):
            j = indices[k]
            ux = x[2 * j] - X[2 * j]
            uy = x[2 * j + 1] - X[2 * j + 1]
            a = blocks[4 * k]
            b = blocks[4 * k + 1]
            c = blocks[4 * k + 2]
            d = blocks[4 * k + 3]
            fx += a * ux + b * uy
            fy += c * ux + d * uy
            f[2 * j] -= a * uix + c * uiy
            f[2 * j + 1] -= b * uix + d * uiy
        f[2 * i] -= fx
        f[2 * i + 1] -= fy


@njit(cache=True, parallel=True)
def fem_bsr_forces_parallel(indptr, indices, blocks, x, X, v, mass, damping, gravity, f_ext,
                            v_force, keep_v, f):
    """Threaded variant of :func:`fem_sym_forces` from the whole block-CSR K (same arguments,
    ``indptr, indices, blocks`` of every block of K): rows are independent, so the result
    does not depend on the number of threads."""
    n = len(mass)
    gx = gravity[0]
    gy = gravity[1]
    for i in prange(n):
        fx, fy = _bsr_row(i, indptr, indices, blocks, x, X)
        m = mass[i]
        c = damping[i]
        f[2 * i] = -fx + m * (gx - c * v[2 * i]) + f_ext[2 * i]
        f[2 * i + 1] = -fy + m * (gy - c * v[2 * i + 1]) + f_ext[2 * i + 1]
        if keep_v:
            v_force[2 * i] = v[2 * i]
            v_force[2 * i + 1] = v[2 * i + 1]


@njit(cache=True)
def fem_bsr_energy(indptr, indices, blocks, x, X, out):
    """Elastic energy ``u . K u / 2`` (µJ/m) of the linear bodies, written to ``out[0]``,
    from the whole block-CSR K (arguments as in :func:`fem_bsr_forces_parallel`)."""
    e = 0.0
    for i in range(len(indptr) - 1):
        fx, fy = _bsr_row(i, indptr, indices, blocks, x, X)
        e += fx * (x[2 * i] - X[2 * i]) + fy * (x[2 * i + 1] - X[2 * i + 1])
    out[0] = 0.5 * e


@njit(cache=True)
def fem_sym_energy(indptr, indices, blocks, x, X, out):
    """Elastic energy ``u . K u / 2`` (µJ/m) of the linear bodies, written to ``out[0]``,
    from the upper block triangle (arguments as in :func:`fem_sym_forces`)."""
    e = 0.0
    n = len(indptr) - 1
    for i in range(n):
        uix = x[2 * i] - X[2 * i]
        uiy = x[2 * i + 1] - X[2 * i + 1]
        k0 = indptr[i]
        k1 = indptr[i + 1]
        if k1 == k0:
            continue
        # diagonal block once, off-diagonal blocks twice (K_ij and K_ji = K_ij^T)
        ex = blocks[4 * k0] * uix + blocks[4 * k0 + 1] * uiy
        ey = blocks[4 * k0 + 2] * uix + blocks[4 * k0 + 3] * uiy
        fx = 0.0
        fy = 0.0
        for k in range(k0 + 1, k1):
            j = indices[k]
            ux = x[2 * j] - X[2 * j]
            uy = x[2 * j + 1] - X[2 * j + 1]
            fx += blocks[4 * k] * ux + blocks[4 * k + 1] * uy
            fy += blocks[4 * k + 2] * ux + blocks[4 * k + 3] * uy
        e += (ex + 2.0 * fx) * uix + (ey + 2.0 * fy) * uiy
    out[0] = 0.5 * e


@njit(cache=True)
def _deformation(e, q, elem_nodes, dNdX, x, X):
    f00 = 1.0
    f01 = 0.0
    f10 = 0.0
    f11 = 1.0
    for a in range(elem_nodes.shape[1]):
        j = elem_nodes[e, a]
        ux = x[j, 0] - X[j, 0]
        uy = x[j, 1] - X[j, 1]
        gx = dNdX[e, q, a, 0]
        gy = dNdX[e, q, a, 1]
        f00 += ux * gx
        f01 += ux * gy
        f10 += uy * gx
        f11 += uy * gy
    return f00, f01, f10, f11


@njit(cache=True)
def fem_neo_hookean_forces(elem_nodes, dNdX, w, mu, lam, x, X, f, flags):
    """Add the total-Lagrangian compressible neo-Hookean internal forces (plane strain).

    ``W = mu/2 (I1 - 3 - 2 ln J) + lam/2 (ln J)^2`` with ``I1 = tr(F^T F) + 1`` (F33 = 1),
    first Piola stress ``P = mu (F - F^-T) + lam ln J F^-T``, nodal force
    ``f_a -= sum_q w_q P G_a``.

    Parameters
    ----------
    elem_nodes : (ne, nb) int64
    dNdX : (ne, nq, nb, 2) float, 1/µm
        Reference gradients of the shape functions at the quadrature points.
    w : (ne, nq) float, µm^2
        Quadrature weights times the reference Jacobian.
    mu, lam : (ne,) float, MPa
    x, X : (n, 2) float, µm
    f : (n, 2) float, N/m
        Accumulated (added to).
    flags : (1,) int64
        Set to 1 when an element is inverted (J <= 0); its force is skipped.
    """
    ne, nq, nb = dNdX.shape[0], dNdX.shape[1], dNdX.shape[2]
    for e in range(ne):
        for q in range(nq):
            f00, f01, f10, f11 = _deformation(e, q, elem_nodes, dNdX, x, X)
            J = f00 * f11 - f01 * f10
            if J <= 0.0:
                flags[0] = 1
                continue
            lnJ = np.log(J)
            # F^-T
            i00 = f11 / J
            i01 = -f10 / J
            i10 = -f01 / J
            i11 = f00 / J
            c = lam[e] * lnJ
            m = mu[e]
            p00 = m * (f00 - i00) + c * i00
            p01 = m * (f01 - i01) + c * i01
            p10 = m * (f10 - i10) + c * i10
            p11 = m * (f11 - i11) + c * i11
            wq = w[e, q]
            for a in range(nb):
                gx = dNdX[e, q, a, 0]
                gy = dNdX[e, q, a, 1]
                j = elem_nodes[e, a]
                f[j, 0] -= wq * (p00 * gx + p01 * gy)
                f[j, 1] -= wq * (p10 * gx + p11 * gy)


@njit(cache=True)
def fem_neo_hookean_tangent_change(elem_nodes, dNdX, mu, lam, x, X):
    """The largest `hybrid.kernels.tangent.neo_hookean_tangent_change` (MPa) over the
    quadrature points of the neo-Hookean elements (points with J <= 0 left out)."""
    ne, nq = dNdX.shape[0], dNdX.shape[1]
    d = 0.0
    for e in range(ne):
        for q in range(nq):
            f00, f01, f10, f11 = _deformation(e, q, elem_nodes, dNdX, x, X)
            r = neo_hookean_tangent_change(lam[e], mu[e], f00, f01, f10, f11)
            if r < np.inf:  # J <= 0 is the guard's (the force kernel flags it)
                d = max(d, r)
    return d


@njit(cache=True)
def fem_neo_hookean_energy(elem_nodes, dNdX, w, mu, lam, x, X, out):
    """Stored energy (µJ/m) of the neo-Hookean elements, written to ``out[0]``."""
    ne, nq = dNdX.shape[0], dNdX.shape[1]
    e_tot = 0.0
    for e in range(ne):
        for q in range(nq):
            f00, f01, f10, f11 = _deformation(e, q, elem_nodes, dNdX, x, X)
            J = f00 * f11 - f01 * f10
            if J <= 0.0:
                continue
            lnJ = np.log(J)
            i1 = f00 * f00 + f01 * f01 + f10 * f10 + f11 * f11 + 1.0
            e_tot += w[e, q] * (0.5 * mu[e] * (i1 - 3.0 - 2.0 * lnJ) + 0.5 * lam[e] * lnJ * lnJ)
    out[0] = e_tot


@njit(cache=True)
def fem_gauss_stress(elem_nodes, dNdX, mu, lam, nonlinear, x, X, out):
    """Cauchy stress at the quadrature points.

    Parameters
    ----------
    nonlinear : (ne,) bool
        True: neo-Hookean Cauchy stress ``(mu (B - I) + lam ln J I) / J``; False: small-strain
        ``lam tr(eps) I + 2 mu eps``.
    out : (ne, nq, 4) float, MPa
        ``sxx, syy, sxy, szz``.
    """
    ne, nq = dNdX.shape[0], dNdX.shape[1]
    for e in range(ne):
        for q in range(nq):
            f00, f01, f10, f11 = _deformation(e, q, elem_nodes, dNdX, x, X)
            if nonlinear[e]:
                J = f00 * f11 - f01 * f10
                lnJ = np.log(J) if J > 0.0 else 0.0
                b00 = f00 * f00 + f01 * f01
                b11 = f10 * f10 + f11 * f11
                b01 = f00 * f10 + f01 * f11
                out[e, q, 0] = (mu[e] * (b00 - 1.0) + lam[e] * lnJ) / J
                out[e, q, 1] = (mu[e] * (b11 - 1.0) + lam[e] * lnJ) / J
                out[e, q, 2] = mu[e] * b01 / J
                out[e, q, 3] = lam[e] * lnJ / J
            else:
                exx = f00 - 1.0
                eyy = f11 - 1.0
                exy = 0.5 * (f01 + f10)
                tr = lam[e] * (exx + eyy)
                out[e, q, 0] = tr + 2.0 * mu[e] * exx
                out[e, q, 1] = tr + 2.0 * mu[e] * eyy
                out[e, q, 2] = 2.0 * mu[e] * exy
                out[e, q, 3] = tr
