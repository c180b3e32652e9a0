"""Cohesive bonds: the triangular CZM with fatigue between a node and a segment of another body.

The bond's forces are the exact gradient of its energy (see ``bond_forces``).

One bond per bonded boundary node (one pass, one D): the law applied once, so a bonded face
of length L opened uniformly by d carries p(d) L.  Openings are measured from the bonded
configuration: normal ``gap - gap0``, tangential ``(xi - xi0) * |segment|``.
"""

import numpy as np
from numba import njit, prange

from ..laws.czm import HIST_BROKEN, czm_bond_update, czm_stored_energy
from .contact_geometry import segment_frame

__all__ = ["bond_forces", "bond_forces_parallel"]


@njit(cache=True, inline="always")
def _bond(k, x, seg, period, bond_pt, bond_seg, bond_law, bond_gap0, bond_xi0, law_k0, law_plim,
          law_dres, law_pres, law_dDf, law_pf, law_mag, hist, bond_pn, bond_ptan, bond_len, out):
    """Bond k's law and forces: (0: broken before, 1: forces, 2: forces and stored energy,
    segment ends a, b); ``out`` = force on the node (2), minus the forces on a and b (2 + 2),
    damage dissipation, stored energy (µJ/m)."""
    if hist[k, HIST_BROKEN] > 0.0:
        bond_pn[k] = 0.0
        bond_ptan[k] = 0.0
        return 0, 0, 0
    i = bond_pt[k]
    a, b, ln, tx, ty, xi, gap = segment_frame(x, seg, i, bond_seg[k], period)
    law = bond_law[k]
    open_n = gap - bond_gap0[k]
    open_t = (xi - bond_xi0[k]) * ln
    l = bond_len[k]  # the tributary at bonding: a bond's energy is per reference length
    pn, pt, dd = czm_bond_update(open_n, open_t, law_k0[law], law_plim[law], law_dres[law],
                                 law_pres[law], law_dDf[law], law_pf[law], law_mag[law], hist[k])
    out[6] = dd * l
    kind = 1
    if hist[k, HIST_BROKEN] == 0.0:
        out[7] = l * czm_stored_energy(open_n, open_t, law_k0[law], law_plim[law], law_dres[law],
                                       law_pres[law], hist[k])
        kind = 2
    bond_pn[k] = pn
    bond_ptan[k] = pt
    bond_len[k] = l
    nx = ty
    ny = -tx
    # forces = minus the gradient of the bond energy l phi(open_n, open_t) with respect to
    # the node and the segment ends: the normal part goes to the ends with the node's
    # projection (1 - xi, xi); the tangential part with the bonded material point
    # (1 - xi0, xi0), plus the couple l p_t gap / |segment| from the turning of the
    # segment.  The bond is then exactly conservative on deformable bodies (energy error
    # at round-off) and exerts no net moment (linear and angular momentum conserved).
    fnx = -l * pn * nx
    fny = -l * pn * ny
    ftx = -l * pt * tx
    fty = -l * pt * ty
    xi0 = bond_xi0[k]
    cpl = l * pt * gap / ln
    out[0] = fnx + ftx
    out[1] = fny + fty
    out[2] = (1.0 - xi) * fnx + (1.0 - xi0) * ftx - cpl * nx
    out[3] = (1.0 - xi) * fny + (1.0 - xi0) * fty - cpl * ny
    out[4] = xi * fnx + xi0 * ftx + cpl * nx
    out[5] = xi * fny + xi0 * fty + cpl * ny
    return kind, a, b


@njit(cache=True)
def bond_forces(x, seg, period, bond_pt, bond_seg, bond_law, bond_gap0, bond_xi0,
                law_k0, law_plim, law_dres, law_pres, law_dDf, law_pf, law_mag, hist,
                bond_pn, bond_ptan, bond_len, f, energy):
    """Cohesive forces of all intact bonds for one step; damage updated in ``hist``.

    Parameters
    ----------
    x : (n, 2) float, boundary points, µm
    bond_pt, bond_seg, bond_law : (m,) int64: node, segment, law index of each bond
    bond_gap0, bond_xi0 : (m,) float: gap (µm) and parameter at bonding
    law_* : (n_laws,) float / bool: k0 (MPa/µm), p_lim, delta_res, p_res, dD_f, p_f, magnitude mode
    hist : (m, HIST_SIZE) float, the law's history rows, updated
    bond_pn, bond_ptan : (m,) float, out: normal (> 0 tensile) and tangential tractions, MPa
    bond_len : (m,) float, tributary length at bonding (reference), µm; on a deformable body a
        length recomputed from the deformed boundary would make the bond non-conservative
    f : (n, 2) float, accumulated forces on boundary points, N/m
    energy : (2,) float: [0] stored (set), [1] damage dissipation (accumulated), µJ/m
    """
    stored = 0.0
    out = np.empty(8)
    for k in range(bond_pt.shape[0]):
        kind, a, b = _bond(k, x, seg, period, bond_pt, bond_seg, bond_law, bond_gap0, bond_xi0,
                           law_k0, law_plim, law_dres, law_pres, law_dDf, law_pf, law_mag, hist,
                           bond_pn, bond_ptan, bond_len, out)
        if kind == 0:
            continue
        energy[1] += out[6]
        if kind == 2:
            stored += out[7]
        i = bond_pt[k]
        f[i, 0] += out[0]
        f[i, 1] += out[1]
        f[a, 0] -= out[2]
        f[a, 1] -= out[3]
        f[b, 0] -= out[4]
        f[b, 1] -= out[5]
    energy[0] = stored


@njit(cache=True, parallel=True)
def bond_forces_parallel(x, seg, period, bond_pt, bond_seg, bond_law, bond_gap0, bond_xi0,
                         law_k0, law_plim, law_dres, law_pres, law_dDf, law_pf, law_mag, hist,
                         bond_pn, bond_ptan, bond_len, f, energy):
    """Threaded :func:`bond_forces` (same arguments), with the serial kernel's bits: the
    bonds' laws in parallel (each bond's history is its own), then their forces and energies
    added in bond order, with the same expressions, in one serial pass."""
    m = bond_pt.shape[0]
    work = np.empty((m, 8))  # the rows of _bond's out
    seg_ab = np.empty((m, 2), np.int64)
    state = np.zeros(m, np.int8)
    for k in prange(m):
        kind, a, b = _bond(k, x, seg, period, bond_pt, bond_seg, bond_law, bond_gap0, bond_xi0,
                           law_k0, law_plim, law_dres, law_pres, law_dDf, law_pf, law_mag, hist,
                           bond_pn, bond_ptan, bond_len, work[k])
        state[k] = kind
        seg_ab[k, 0] = a
        seg_ab[k, 1] = b
    stored = 0.0
    for k in range(m):
        if state[k] == 0:
            continue
        energy[1] += work[k, 6]
        if state[k] == 2:
            stored += work[k, 7]
        i = bond_pt[k]
        a = seg_ab[k, 0]
        b = seg_ab[k, 1]
        f[i, 0] += work[k, 0]
        f[i, 1] += work[k, 1]
        f[a, 0] -= work[k, 2]
        f[a, 1] -= work[k, 3]
        f[b, 0] -= work[k, 4]
        f[b, 1] -= work[k, 5]
    energy[0] = stored
