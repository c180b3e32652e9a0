"""Per-step kernels of the meshfree component: internal forces, boundary gather/scatter, Verlet.

Gather means field nodes -> boundary points (`mls_gather`: interpolation through phi),
scatter boundary points -> field nodes (`mls_scatter`: forces through the same phi), as for
every component.

Stress measures (plane strain, total Lagrangian, F = 1 + sum_I u_I (x) grad phi_I):

* model 0, compressible neo-Hookean: W = mu/2 (I1 - 3) - mu ln J + lam/2 (ln J)^2,
  P = mu (F - F^-T) + lam ln J F^-T (I1 = tr F^T F + 1, the out-of-plane stretch is 1);
* model 1, linear elastic (small strain): eps = sym(F - 1), P = lam tr(eps) 1 + 2 mu eps.
"""

import numpy as np
from numba import njit, prange

from hybrid.kernels.tables import table_integral, table_value
from hybrid.kernels.tangent import neo_hookean_tangent_change

__all__ = [
    "mls_internal_forces",
    "mls_internal_forces_parallel",
    "mls_internal_forces_tangent",
    "mls_internal_forces_tangent_parallel",
    "mls_elastic_energy",
    "mls_tangent_change",
    "mls_gradient_gram",
    "mls_gravity_damping_forces",
    "mls_gather",
    "mls_gather_parallel",
    "mls_scatter",
    "mls_kick",
    "mls_kick_parallel",
    "mls_drift_free_parallel",
    "mls_drift_imposed",
    "mls_drift",
    "mls_imposed_reactions",
    "mls_pressure",
]


@njit(cache=True, inline="always")
def _stress(model, lam, mu, f00, f01, f10, f11):
    """First Piola-Kirchhoff stress (MPa), energy density (MPa) and J of a 2x2 F."""
    if model == 0:
        J = f00 * f11 - f01 * f10
        if J <= 0.0:
            return np.nan, np.nan, np.nan, np.nan, np.nan, J
        iJ = 1.0 / J
        # F^-T
        g00 = f11 * iJ
        g01 = -f10 * iJ
        g10 = -f01 * iJ
        g11 = f00 * iJ
        lj = np.log(J)
        c = lam * lj - mu
        W = 0.5 * mu * (f00 * f00 + f01 * f01 + f10 * f10 + f11 * f11 - 2.0) - mu * lj + 0.5 * lam * lj * lj
        return mu * f00 + c * g00, mu * f01 + c * g01, mu * f10 + c * g10, mu * f11 + c * g11, W, J
    e00 = f00 - 1.0
    e11 = f11 - 1.0
    e01 = 0.5 * (f01 + f10)
    tr = e00 + e11
    s00 = lam * tr + 2.0 * mu * e00
    s11 = lam * tr + 2.0 * mu * e11
    s01 = 2.0 * mu * e01
    W = 0.5 * (s00 * e00 + s11 * e11 + 2.0 * s01 * e01)
    return s00, s01, s01, s11, W, f00 * f11 - f01 * f10


# No fastmath flags, not even FMA contraction (docs/physics.md, 2.1 "Determinism: threads and
# floating point"): with "contract" the bits depend on whether the CPU has FMA.  It bought
# 8-14 % of the serial force kernel, about 3 % of the wear demo's step.


@njit(cache=True, inline="always")
def _internal_forces_of_body(b, body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, f,
                             tangent):
    """Body b's forces into f; returns (Gauss points with J <= 0, the largest
    `neo_hookean_tangent_change` over its Gauss points if ``tangent`` and the body is
    neo-Hookean, else 0: the F of `mls_tangent_change`, with the same bits)."""
    model = body_model[b]
    lam = body_lam[b]
    mu = body_mu[b]
    bad = 0
    d = 0.0
    tangent = tangent and model == 0
    for g in range(body_gp[b], body_gp[b + 1]):
        a0 = gp_ptr[g]
        a1 = gp_ptr[g + 1]
        f00 = 1.0
        f01 = 0.0
        f10 = 0.0
        f11 = 1.0
        for k in range(a0, a1):
            j = gp_nbr[k]
            dx = np.float64(gp_dphi[k, 0])
            dy = np.float64(gp_dphi[k, 1])
            ux = u[j, 0]
            uy = u[j, 1]
            f00 += ux * dx
            f01 += ux * dy
            f10 += uy * dx
            f11 += uy * dy
        p00, p01, p10, p11, W, J = _stress(model, lam, mu, f00, f01, f10, f11)
        if not J > 0.0:
            bad += 1
        if tangent:
            r = neo_hookean_tangent_change(lam, mu, f00, f01, f10, f11)
            if r < np.inf:
                d = max(d, r)
        w = gp_w[g]
        p00 *= w
        p01 *= w
        p10 *= w
        p11 *= w
        for k in range(a0, a1):
            j = gp_nbr[k]
            dx = np.float64(gp_dphi[k, 0])
            dy = np.float64(gp_dphi[k, 1])
            f[j, 0] -= p00 * dx + p01 * dy
            f[j, 1] -= p10 * dx + p11 * dy
    return bad, d


@njit(cache=True)
def mls_internal_forces(body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, f, bad):
    """Add the internal forces -sum_g w_g P(F_g) grad phi_I to f (serial).

    Parameters
    ----------
    body_gp : (n_bodies + 1,) int64
        Gauss points of body b are ``body_gp[b]:body_gp[b+1]``.
    gp_ptr : (n_g + 1,) int64
    gp_nbr : (nnz,) uint32 or int64
        Global node of each entry.
    gp_dphi : (nnz, 2) float64 or float32, 1/µm
    gp_w : (n_g,) float, µm^2
    body_model : (n_bodies,) int64
        0 neo-Hookean, 1 linear elastic.
    body_lam, body_mu : (n_bodies,) float, MPa
        Plane-strain Lamé constants.
    u : (n_nodes, 2) float, µm
        Nodal displacement parameters.
    f : (n_nodes, 2) float, N/m
        Accumulated in place.
    bad : (1,) int64
        Set to the number of Gauss points with J <= 0 (inverted material).
    """
    n = 0
    for b in range(body_gp.shape[0] - 1):
        n += _internal_forces_of_body(b, body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, f,
                                      False)[0]
    bad[0] = n


@njit(cache=True, parallel=True)
def mls_internal_forces_parallel(body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, f, bad):
    """`mls_internal_forces`, bodies in parallel (each body's sums stay in one thread: deterministic)."""
    nb = body_gp.shape[0] - 1
    cnt = np.zeros(nb, dtype=np.int64)
    for b in prange(nb):
        cnt[b] = _internal_forces_of_body(b, body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, f,
                                          False)[0]
    bad[0] = cnt.sum()


@njit(cache=True)
def mls_internal_forces_tangent(body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, f, bad,
                                skip, out):
    """`mls_internal_forces` and, in the same pass over the Gauss points, `mls_tangent_change`
    into out (n_bodies,) (0 for linear-elastic bodies and those with ``skip``)."""
    n = 0
    for b in range(body_gp.shape[0] - 1):
        nb_, d = _internal_forces_of_body(b, body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu,
                                          u, f, not skip[b])
        n += nb_
        out[b] = d
    bad[0] = n


@njit(cache=True, parallel=True)
def mls_internal_forces_tangent_parallel(body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, f,
                                         bad, skip, out):
    """`mls_internal_forces_tangent`, bodies in parallel (deterministic, as the others)."""
    nb = body_gp.shape[0] - 1
    cnt = np.zeros(nb, dtype=np.int64)
    for b in prange(nb):
        c, d = _internal_forces_of_body(b, body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, f,
                                        not skip[b])
        cnt[b] = c
        out[b] = d
    bad[0] = cnt.sum()


@njit(cache=True, inline="always")
def _gauss_F(g, gp_ptr, gp_nbr, gp_dphi, u):
    """F = 1 + sum_j u_j (x) grad phi_j at Gauss point g (the force kernel has its own copy,
    fused with its scatter)."""
    f00 = 1.0
    f01 = 0.0
    f10 = 0.0
    f11 = 1.0
    for k in range(gp_ptr[g], gp_ptr[g + 1]):
        j = gp_nbr[k]
        dx = np.float64(gp_dphi[k, 0])
        dy = np.float64(gp_dphi[k, 1])
        f00 += u[j, 0] * dx
        f01 += u[j, 0] * dy
        f10 += u[j, 1] * dx
        f11 += u[j, 1] * dy
    return f00, f01, f10, f11


@njit(cache=True, parallel=True)
def mls_tangent_change(body_gp, gp_ptr, gp_nbr, gp_dphi, body_model, body_lam, body_mu, skip, u, out):
    """Per body, the largest `hybrid.kernels.tangent.neo_hookean_tangent_change` (MPa) over
    its Gauss points at displacement u: out (n_bodies,), 0 for linear-elastic bodies and
    for those with ``skip`` (ejected grains); a Gauss point with J <= 0 is left out (the
    force kernel flags it for the guard).  Bodies in parallel, each body's maximum in one
    thread (the result does not depend on the threads)."""
    for b in prange(body_gp.shape[0] - 1):
        d = 0.0
        if body_model[b] == 0 and not skip[b]:
            lam = body_lam[b]
            mu = body_mu[b]
            for g in range(body_gp[b], body_gp[b + 1]):
                f00, f01, f10, f11 = _gauss_F(g, gp_ptr, gp_nbr, gp_dphi, u)
                r = neo_hookean_tangent_change(lam, mu, f00, f01, f10, f11)
                if r < np.inf:
                    d = max(d, r)
        out[b] = d


@njit(cache=True)
def mls_gradient_gram(gp_ptr, gp_nbr, gp_dphi, gp_w, x, y):
    """``y += L x``, ``L = sum_g w_g grad phi grad phi^T`` the gradient Gram matrix of the
    Gauss points (scalar field x per node; the vector form is ``L (x) 1``)."""
    for g in range(gp_ptr.shape[0] - 1):
        gx = 0.0
        gy = 0.0
        for k in range(gp_ptr[g], gp_ptr[g + 1]):
            xj = x[gp_nbr[k]]
            gx += xj * np.float64(gp_dphi[k, 0])
            gy += xj * np.float64(gp_dphi[k, 1])
        w = gp_w[g]
        for k in range(gp_ptr[g], gp_ptr[g + 1]):
            y[gp_nbr[k]] += w * (gx * np.float64(gp_dphi[k, 0]) + gy * np.float64(gp_dphi[k, 1]))


@njit(cache=True)
def mls_elastic_energy(body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, body_model, body_lam, body_mu, u, out):
    """Elastic energy per body, out (n_bodies,) µJ/m; also the Gauss-point Cauchy stress is not kept."""
    for b in range(body_gp.shape[0] - 1):
        e = 0.0
        for g in range(body_gp[b], body_gp[b + 1]):
            f00, f01, f10, f11 = _gauss_F(g, gp_ptr, gp_nbr, gp_dphi, u)
            W = _stress(body_model[b], body_lam[b], body_mu[b], f00, f01, f10, f11)[4]
            e += gp_w[g] * W
        out[b] = e


@njit(cache=True)
def mls_gravity_damping_forces(m, v, gx, gy, node_damping, f):
    """f += m g - c m v (gravity and mass-proportional damping).

    Parameters
    ----------
    m : (n,) float
        Node masses (1e-6 kg/m).
    v : (n, 2) float, m/s
    gx, gy : float, µm/µs^2
    node_damping : (n,) float, 1/µs
    f : (n, 2) float, N/m
    """
    for i in range(m.shape[0]):
        c = node_damping[i]
        f[i, 0] += m[i] * (gx - c * v[i, 0])
        f[i, 1] += m[i] * (gy - c * v[i, 1])


@njit(cache=True)
def mls_gather(ptr, nbr, phi, base, a, out):
    """out_b = base_b + sum_j phi_j(X_b) a_j (positions: base = X_b, a = u; velocities: base = 0).

    Parameters
    ----------
    ptr : (n_b + 1,) int64
    nbr : (nnz,) int64
    phi : (nnz,) float
    base : (n_b, 2) float
    a : (n_nodes, 2) float
    out : (n_b, 2) float
    """
    for b in range(ptr.shape[0] - 1):
        _gather_row(b, ptr, nbr, phi, base, a, out)


@njit(cache=True, inline="always")
def _gather_row(b, ptr, nbr, phi, base, a, out):
    sx = base[b, 0]
    sy = base[b, 1]
    for k in range(ptr[b], ptr[b + 1]):
        sx += phi[k] * a[nbr[k], 0]
        sy += phi[k] * a[nbr[k], 1]
    out[b, 0] = sx
    out[b, 1] = sy


@njit(cache=True, parallel=True)
def mls_gather_parallel(ptr, nbr, phi, base, a, out):
    """Threaded :func:`mls_gather`: every boundary point's sum in one iteration, in the same
    order (the serial kernel's bits whatever the number of threads)."""
    for b in prange(ptr.shape[0] - 1):
        _gather_row(b, ptr, nbr, phi, base, a, out)


@njit(cache=True)
def mls_scatter(ptr, nbr, phi, fb, f):
    """f_j += sum_b phi_j(X_b) fb_b: forces on boundary points to field nodes (N/m)."""
    for b in range(ptr.shape[0] - 1):
        fx = fb[b, 0]
        fy = fb[b, 1]
        for k in range(ptr[b], ptr[b + 1]):
            f[nbr[k], 0] += phi[k] * fx
            f[nbr[k], 1] += phi[k] * fy


@njit(cache=True)
def mls_kick(inv_mass, imposed, f, h, v):
    """v += h f / m on the DOFs not imposed; imposed : (n, 2) bool, inv_mass : (n,) float."""
    for i in range(v.shape[0]):
        _kick_row(i, inv_mass, imposed, f, h, v)


@njit(cache=True, inline="always")
def _kick_row(i, inv_mass, imposed, f, h, v):
    s = h * inv_mass[i]
    if not imposed[i, 0]:
        v[i, 0] += s * f[i, 0]
    if not imposed[i, 1]:
        v[i, 1] += s * f[i, 1]


@njit(cache=True, inline="always")
def _drift_row(i, imposed, h, v, u):
    if not imposed[i, 0]:
        u[i, 0] += h * v[i, 0]
    if not imposed[i, 1]:
        u[i, 1] += h * v[i, 1]


@njit(cache=True, parallel=True)
def mls_drift_free_parallel(imposed, h, v, u):
    """The free-DOF part of :func:`mls_drift`, threaded (element-wise)."""
    for i in prange(u.shape[0]):
        _drift_row(i, imposed, h, v, u)


@njit(cache=True)
def mls_drift_imposed(imp_node, imp_comp, imp_table, tab_ptr, tab_t, tab_v, t, h, v, u):
    """The imposed-DOF part of :func:`mls_drift`."""
    for k in range(imp_node.shape[0]):
        i = imp_node[k]
        c = imp_comp[k]
        a = tab_ptr[imp_table[k]]
        b = tab_ptr[imp_table[k] + 1]
        u[i, c] += table_integral(tab_t, tab_v, a, b, t, t + h)
        v[i, c] = table_value(tab_t, tab_v, a, b, t + h)[0]


@njit(cache=True, parallel=True)
def mls_kick_parallel(inv_mass, imposed, f, h, v):
    """Threaded :func:`mls_kick` (element-wise: the serial kernel's bits)."""
    for i in prange(v.shape[0]):
        _kick_row(i, inv_mass, imposed, f, h, v)


@njit(cache=True)
def mls_drift(imposed, imp_node, imp_comp, imp_table, tab_ptr, tab_t, tab_v, t, h, v, u):
    """u += h v on free DOFs; imposed DOFs follow their tables exactly over [t, t + h].

    Parameters
    ----------
    imposed : (n, 2) bool
        DOFs whose velocity is imposed (loads, frozen grains): not drifted by ``v``.
    imp_node, imp_comp, imp_table : (n_imp,) int64
        Imposed DOF (node, component) and its table.
    tab_ptr : (n_tab + 1,) int64
    tab_t : (n_rows,) float, µs
    tab_v : (n_rows,) float, m/s
    """
    for i in range(u.shape[0]):
        _drift_row(i, imposed, h, v, u)
    mls_drift_imposed(imp_node, imp_comp, imp_table, tab_ptr, tab_t, tab_v, t, h, v, u)


@njit(cache=True)
def mls_imposed_reactions(m, f, imp_node, imp_comp, imp_table, imp_load, tab_ptr, tab_t, tab_v, t, reaction):
    """reaction[load] = sum over its DOFs of (m a_imposed - f): the force the load exerts (N/m)."""
    for k in range(imp_node.shape[0]):
        reaction[imp_load[k], 0] = 0.0
        reaction[imp_load[k], 1] = 0.0
    for k in range(imp_node.shape[0]):
        i = imp_node[k]
        c = imp_comp[k]
        a = tab_ptr[imp_table[k]]
        b = tab_ptr[imp_table[k] + 1]
        acc = table_value(tab_t, tab_v, a, b, t)[1]
        reaction[imp_load[k], c] += m[i] * acc - f[i, c]


@njit(cache=True)
def mls_pressure(seg, seg_p, seg_load, xb, period, fb, reaction):
    """Follower pressure on boundary segments, half of each segment's force to each end point.

    Parameters
    ----------
    seg : (n_s, 2) int64
        Boundary points a, b (material on the left of a -> b).
    seg_p : (n_s,) float, MPa
    seg_load : (n_s,) int64
    xb : (n_b, 2) float, µm
        Current boundary-point positions.
    period : float, µm
        Period in x (0: none); segment vectors take the minimum image.
    fb : (n_b, 2) float, N/m
        Accumulated in place.
    reaction : (n_loads, 2) float, N/m
        Rows of the pressure loads are overwritten with the applied total.
    """
    for s in range(seg.shape[0]):
        reaction[seg_load[s], 0] = 0.0
        reaction[seg_load[s], 1] = 0.0
    for s in range(seg.shape[0]):
        a = seg[s, 0]
        b = seg[s, 1]
        dx = xb[b, 0] - xb[a, 0]
        dy = xb[b, 1] - xb[a, 1]
        if period > 0.0:
            dx -= period * np.round(dx / period)
        # inward normal times length: left normal (-dy, dx)
        fx = 0.5 * seg_p[s] * (-dy)
        fy = 0.5 * seg_p[s] * dx
        fb[a, 0] += fx
        fb[a, 1] += fy
        fb[b, 0] += fx
        fb[b, 1] += fy
        reaction[seg_load[s], 0] += 2.0 * fx
        reaction[seg_load[s], 1] += 2.0 * fy
