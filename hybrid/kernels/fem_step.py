"""Explicit update kernels of FEM nodes: kick, drift, imposed velocities, edge loads.

Imposed DOFs are listed flat (``dof = 2 * node + component``) with the velocity table they
follow; tables are stored flat (``tab_off`` rows per table, times ``tab_t`` µs, values
``tab_v`` m/s), piecewise linear in time, constant beyond their ends, and evaluated by
:func:`hybrid.kernels.tables.table_value`.
"""

import numpy as np
from numba import njit

from hybrid.kernels.tables import table_value

__all__ = ["fem_kick", "fem_kick_loads", "fem_drift", "fem_drift_loads", "fem_impose",
           "fem_pressure"]


@njit(cache=True)
def fem_kick(v, f, inv_mass_free, h):
    """``v += h f / m`` on free DOFs.

    Parameters
    ----------
    v : (n, 2) float, m/s (updated)
    f : (n, 2) float, N/m
    inv_mass_free : (n, 2) float
        ``1/m`` on free DOFs, 0 on imposed ones.
    h : float, µs
    """
    for i in range(v.shape[0]):
        v[i, 0] += h * f[i, 0] * inv_mass_free[i, 0]
        v[i, 1] += h * f[i, 1] * inv_mass_free[i, 1]


@njit(cache=True)
def fem_drift(x, v, h):
    """``x += h v``; x (n, 2) µm, v (n, 2) m/s, h µs."""
    for i in range(x.shape[0]):
        x[i, 0] += h * v[i, 0]
        x[i, 1] += h * v[i, 1]


@njit(cache=True)
def fem_impose(dof, dof_table, tab_off, tab_t, tab_v, t, v):
    """Set imposed DOFs to their table's velocity at time t.

    dof : (nd,) int64, flat DOF index; dof_table : (nd,) int64; v : (n, 2) float, m/s.
    """
    vf = v.reshape(-1)
    for k in range(len(dof)):
        val, _ = table_value(tab_t, tab_v, tab_off[dof_table[k]], tab_off[dof_table[k] + 1], t)
        vf[dof[k]] = val


@njit(cache=True)
def _mi(d, period):
    if period > 0.0:
        return d - period * np.floor(d / period + 0.5)
    return d


@njit(cache=True)
def fem_pressure(facets, facet_p, facet_row, facet_follow, period, x, X, f, reaction):
    """Add follower pressure on boundary facets, and record it as the loads' reactions.

    Parameters
    ----------
    facets : (nf, 3) int64
        Nodes a, b and mid-side node (-1 for linear facets), material on the left of a -> b.
    facet_p : (nf,) float, MPa
        Pressure pushing into the body.
    facet_row : (nf,) int64
        Load row of each facet (its reaction row must be zeroed by the caller).
    facet_follow : (nf,) bool
        True: the pressure follows the current edge ``x`` (neo-Hookean bodies); False: dead
        load on the reference edge ``X`` (small-strain bodies).
    period : float, µm
        Period in x (0: none); facet vectors use the minimum image across the seam.
    x, X : (n, 2) float, µm
    f : (n, 2) float, N/m (added to)
    reaction : (n_loads, 2) float, N/m (added to)
    """
    g = 0.5 / np.sqrt(3.0)
    for k in range(facets.shape[0]):
        a = facets[k, 0]
        b = facets[k, 1]
        m = facets[k, 2]
        p = facet_p[k]
        r = facet_row[k]
        y = x if facet_follow[k] else X
        xa = y[a, 0]
        ya = y[a, 1]
        dbx = _mi(y[b, 0] - xa, period)
        dby = y[b, 1] - ya
        if m < 0:
            # inward normal times length: rotate (b - a) by +90 degrees
            fx = -p * dby
            fy = p * dbx
            f[a, 0] += 0.5 * fx
            f[a, 1] += 0.5 * fy
            f[b, 0] += 0.5 * fx
            f[b, 1] += 0.5 * fy
            reaction[r, 0] += fx
            reaction[r, 1] += fy
        else:
            dmx = _mi(y[m, 0] - xa, period)
            dmy = y[m, 1] - ya
            for s in (0.5 - g, 0.5 + g):
                # quadratic edge x(s) = Na xa + Nb xb + Nm xm, two-point Gauss (exact)
                na = (1 - s) * (1 - 2 * s)
                nb = s * (2 * s - 1)
                nm = 4 * s * (1 - s)
                # tangent: dNa + dNb + dNm = 0, so positions relative to a suffice
                tx = (4 * s - 1) * dbx + (4 - 8 * s) * dmx
                ty = (4 * s - 1) * dby + (4 - 8 * s) * dmy
                fx = -0.5 * p * ty
                fy = 0.5 * p * tx
                f[a, 0] += na * fx
                f[a, 1] += na * fy
                f[b, 0] += nb * fx
                f[b, 1] += nb * fy
                f[m, 0] += nm * fx
                f[m, 1] += nm * fy
                reaction[r, 0] += fx
                reaction[r, 1] += fy


@njit(cache=True)
def fem_kick_loads(v, f, inv_mass_free, h, damp_m, v_force, has_damping, dof, dof_table,
                   dof_row, tab_off, tab_t, tab_v, t, mass, kin_rows, p_nodes, f_p,
                   reaction, work):
    """One kick of a component with its loads and energy ledger, in one pass.

    Free DOFs: ``v += h f / m``.  Imposed DOFs take their table's velocity at ``t``; the
    reactions of kinematic loads are ``sum (m a_imposed - f)`` over their DOFs (``f``: the
    total force on the DOF but the load's own, ``a_imposed`` the table's slope).  The ledger adds force times the mean of the velocities before
    and after the kick (the exact kinetic-energy change of a velocity-Verlet kick): to
    ``work[0]`` the pressure forces ``f_p`` on ``p_nodes`` and ``m dv - h f`` on imposed DOFs,
    to ``work[1]`` the damping force ``c m v_force`` on every DOF when ``has_damping``.

    Parameters
    ----------
    v : (n, 2) float, m/s (updated)
    f : (n, 2) float, N/m
        Total force on every node (imposed DOFs: without their load's own).
    inv_mass_free : (n, 2) float
        ``1/m`` on free DOFs, 0 on imposed ones.
    h : float, µs
    damp_m : (n,) float
        ``c m`` of every node.
    v_force : (n, 2) float, m/s
        Velocity the damping force of ``f`` used.
    has_damping : bool
    dof, dof_table, dof_row : (nd,) int64
        Imposed DOFs (``2 node + component``), their table and load row.
    tab_off, tab_t, tab_v : velocity tables (see :func:`hybrid.kernels.tables.table_value`)
    t : float, µs
    mass : (n,) float
    kin_rows : (nk,) int64
        Rows of the kinematic loads (overwritten).
    p_nodes : (npn,) int64
        Nodes carrying pressure forces ``f_p (n, 2)`` N/m.
    reaction : (n_loads, 2) float, N/m
    work : (2,) float, µJ/m (added to)
    """
    wp = 0.0
    for k in range(len(p_nodes)):
        i = p_nodes[k]
        wp += f_p[i, 0] * v[i, 0] + f_p[i, 1] * v[i, 1]
    wd = 0.0
    if has_damping:
        for i in range(v.shape[0]):
            cm = damp_m[i]
            for c in range(2):
                w = inv_mass_free[i, c]
                if w != 0.0:
                    v0 = v[i, c]
                    v1 = v0 + h * f[i, c] * w
                    v[i, c] = v1
                    wd += cm * v_force[i, c] * (v0 + v1)
    else:
        fem_kick(v, f, inv_mass_free, h)
    for k in range(len(kin_rows)):
        reaction[kin_rows[k], 0] = 0.0
        reaction[kin_rows[k], 1] = 0.0
    vf = v.reshape(-1)
    ff = f.reshape(-1)
    vff = v_force.reshape(-1)
    wi = 0.0
    for k in range(len(dof)):
        d = dof[k]
        val, s = table_value(tab_t, tab_v, tab_off[dof_table[k]], tab_off[dof_table[k] + 1], t)
        m = mass[d // 2]
        fd = ff[d]
        v0 = vf[d]
        reaction[dof_row[k], d % 2] += m * s - fd
        wi += (m * (val - v0) - h * fd) * (v0 + val)
        if has_damping:
            wd += damp_m[d // 2] * vff[d] * (v0 + val)
        vf[d] = val
    for k in range(len(p_nodes)):
        i = p_nodes[k]
        wp += f_p[i, 0] * v[i, 0] + f_p[i, 1] * v[i, 1]
    work[0] += 0.5 * (h * wp + wi)
    work[1] += 0.5 * h * wd


@njit(cache=True)
def fem_drift_loads(x, v, h, dof, dof_table, tab_off, tab_t, tab_v, t_mid):
    """Imposed DOFs take their velocity at ``t_mid`` (µs), then ``x += h v`` (as
    :func:`fem_impose` followed by :func:`fem_drift`)."""
    fem_impose(dof, dof_table, tab_off, tab_t, tab_v, t_mid, v)
    fem_drift(x, v, h)
