"""Node-to-segment Mohr-Coulomb contact forces over the candidate groups of the interface.

On the geometry of ``hybrid/kernels/contact_geometry.py`` (contact segment, parameter xi,
gap, tributary length l of point i): if i lies inside the other body (negative gap), the
law of ``hybrid/laws/mohr_coulomb.py`` gives the tractions.  The force on i is
``l (p_n n + p_t t)``, and its reaction goes to the segment's end points with the linear
weights (1 - xi, xi): action equals reaction, and the moment of the pair is the tangential
force times the gap.  The couples of -0.5 k_n pen^2 grad l make the normal force the exact
gradient of the stored 0.5 k_n l pen^2.  Serial loops: the accumulation order is fixed, so
results do not depend on the number of threads.
"""

import numpy as np
from numba import njit

from ..laws.mohr_coulomb import (MC_HIST_E_T, MC_HIST_GAP, MC_HIST_LEN, MC_HIST_PEN, MC_HIST_PN,
                                 MC_HIST_PT, MC_HIST_SEG, mc_tractions)
from .contact_geometry import corner_blend, segment_frame, tributary
from .detection import min_image

__all__ = ["mohr_coulomb_forces"]


@njit(cache=True, inline="always")
def _on_point_and_segment(f, i, a, b, xi, fx, fy):
    """(fx, fy) on point i, its reaction on the segment a->b with the weights (1 - xi, xi)."""
    f[i, 0] += fx
    f[i, 1] += fy
    f[a, 0] -= (1.0 - xi) * fx
    f[a, 1] -= (1.0 - xi) * fy
    f[b, 0] -= xi * fx
    f[b, 1] -= xi * fy


@njit(cache=True, inline="always")
def _couple(f, j, i, fx, fy):
    """-(fx, fy) on point j, +(fx, fy) on point i."""
    f[j, 0] -= fx
    f[j, 1] -= fy
    f[i, 0] += fx
    f[i, 1] += fy


#: a contact that opens off another segment than the one it pressed on opened off the same
#: face when the two segments' normals are within 20 degrees (the next segment of a face's
#: polyline): it keeps the release correction; beyond, it went round a corner
SAME_FACE = np.cos(np.radians(20.0))


@njit(cache=True, inline="always")
def _onset_scale(gap0, pen):
    """Factor on the penalty force of a contact that closed inside the last step.

    The point crossed the face at the fraction so = gap0 / (gap0 + pen) of the step.  The
    trapezoidal work of the force over that step, 0.5 F (gap0 + pen), exceeds the spring's
    0.5 F pen by 0.5 F gap0: an energy error of order (omega dt)^2 per impact that does not
    average out.  Lowering the force of this one step by 0.5 F so takes that work back over
    this step and the next (to first order in the change of the approach speed).  A contact
    that opens inside a step gets the mirror image, a pull of 0.5 F so on the open pair.
    """
    return 1.0 - 0.5 * gap0 / (gap0 + pen)


@njit(cache=True, inline="always")
def _tributary_couples(f, x, seg, seg_of_a, seg_of_b, seg_half0, i, a, b, tx, ty, xi, lseg, period, vertex,
                       nx, ny, pen, q, scratch):
    """Add -q grad l of point i's tributary on the segment a->b (tangent t, normal n; a vertex
    contact when ``vertex``): couples on the node's two half-segments, on the contact
    tangent and, on a face, along t between the point and the face's clipped ends.
    Returns l (without the point's weight)."""
    l = tributary(x, seg, seg_of_a, seg_of_b, seg_half0, i, a, b, tx, ty, xi, lseg, period, not vertex, scratch)
    if q == 0.0:
        return l
    sp = seg_of_b[i]
    if sp >= 0:
        _couple(f, seg[sp, 0], i, q * scratch[1], q * scratch[2])
    sn = seg_of_a[i]
    if sn >= 0:
        _couple(f, seg[sn, 1], i, q * scratch[3], q * scratch[4])
    Tx = scratch[5]
    Ty = scratch[6]
    if vertex:
        # a vertex contact: t = R n with n = (x_v - x_i) / pen
        rx = Ty
        ry = -Tx
        dn = rx * nx + ry * ny
        _couple(f, a if xi == 0.0 else b, i, q * (rx - dn * nx) / pen, q * (ry - dn * ny) / pen)
    else:
        dt_ = Tx * tx + Ty * ty
        _couple(f, b, a, q * (Tx - dt_ * tx) / lseg, q * (Ty - dt_ * ty) / lseg)
        # the face-end limits lo = (x_a - x_i) . t, hi = (x_b - x_i) . t where they clip
        # (net force zero; their turn with t is in T above)
        _couple(f, a, i, q * scratch[7] * tx, q * scratch[7] * ty)
        _couple(f, b, i, q * scratch[8] * tx, q * scratch[8] * ty)
    return l


@njit(cache=True)
def mohr_coulomb_forces(dt, x, v, seg, seg_of_a, seg_of_b, seg_half0, pt_weight, period,
                        pt_body, pt_group, pt_rigid, pt_inv_mass, body_mass,
                        grp_pt, grp_body, grp_skip, pair_law, law_kn, law_kt, law_mu, law_zeta,
                        grp_seg, grp_xi, grp_gap, grp_len, grp_n, grp_vtx, grp_grad, body_contact_len,
                        grp_slip, grp_hist, grp_fn, grp_ft, f, energy):
    """Mohr-Coulomb penalty forces of all groups for one step.

    Parameters
    ----------
    dt : float, µs (the step: slip increments are v_t dt)
    x, v : (n, 2) float, boundary points, µm and m/s
    seg_of_a, seg_of_b, seg_half0, pt_weight, period : as for ``group_geometry`` (the
        gradient of the tributary length)
    pt_rigid : (n,) bool; pt_inv_mass : (n,) float; body_mass : (n_bodies,) float
    grp_skip : (g,) bool, groups carried by an intact cohesive bond
    law_* : (n_laws,) float: k_n, k_t (MPa/µm), mu, damping ratio (``mc_law_params``)
    body_contact_len : (n_bodies,) float, scratch: contact length per body this step (zeros
        on entry, zeros again on return)
    grp_slip : (g,) float, elastic tangential slip (µm), history, updated
    grp_hist : (g, MC_HIST_SIZE) float, history of the last step (columns named in
        ``hybrid/laws/mohr_coulomb.py``): penetration (µm), normal and tangential tractions
        (MPa), tangential spring energy (µJ/m), contact segment, tributary length (µm), gap
        of an open contact (µm, -1 unknown); for the dissipation and the onset and release
        corrections of the next
    grp_fn, grp_ft : (g,) float, out: normal and tangential force of the group (N/m)
    f : (n, 2) float, accumulated forces on boundary points (N/m)
    energy : (3,) float: [0] stored (set), [1] friction dissipation, [2] damping
        dissipation (accumulated), µJ/m
    """
    ng = grp_pt.shape[0]
    scratch = np.empty(9)
    for g in range(ng):
        if grp_seg[g] >= 0 and grp_gap[g] < 0.0 and not grp_skip[g]:
            body_contact_len[pt_body[grp_pt[g]]] += grp_len[g]
            body_contact_len[grp_body[g]] += grp_len[g]
    stored = 0.0
    for g in range(ng):
        grp_fn[g] = 0.0
        grp_ft[g] = 0.0
        s = grp_seg[g]
        i = grp_pt[g]
        if s < 0 or grp_gap[g] >= 0.0 or grp_skip[g] or grp_len[g] <= 0.0:
            # contact open: the tangential spring unloads by slipping (its energy is
            # dissipated by friction), the normal spring is empty
            pen0 = grp_hist[g, MC_HIST_PEN]
            seen = s >= 0 and not grp_skip[g] and grp_gap[g] >= 0.0
            s0 = int(grp_hist[g, MC_HIST_SEG])
            if pen0 > 0.0 and not grp_skip[g]:
                law = pair_law[pt_group[i], pt_group[seg[s0, 0]]]
                l0 = grp_hist[g, MC_HIST_LEN]
                a, b, _, tx, ty, xi, _ = segment_frame(x, seg, i, s0, period)
                if seen and (s == s0 or grp_n[g, 0] * ty - grp_n[g, 1] * tx >= SAME_FACE):
                    # opened inside this step, off the face it pressed on (or off the next
                    # segment of that face, within SAME_FACE): the normal
                    # traction's own path from pen0 to 0 (the damper's and the clip's share),
                    # the tangential spring's trapezoidal work of the step, and the release
                    # correction of the penalty force at gap grp_gap (see _onset_scale)
                    energy[2] += l0 * (0.5 * law_kn[law] * pen0 * pen0 - 0.5 * grp_hist[g, MC_HIST_PN] * pen0)
                    a = seg[s, 0]
                    b = seg[s, 1]
                    xi = grp_xi[g]
                    nx = grp_n[g, 0]
                    ny = grp_n[g, 1]
                    vrx = v[i, 0] - ((1.0 - xi) * v[a, 0] + xi * v[b, 0])
                    vry = v[i, 1] - ((1.0 - xi) * v[a, 1] + xi * v[b, 1])
                    vt = -vrx * ny + vry * nx
                    energy[1] += grp_hist[g, MC_HIST_E_T] - 0.5 * l0 * grp_hist[g, MC_HIST_PT] * vt * dt
                    c = -0.5 * l0 * grp_hist[g, MC_HIST_PN] * grp_gap[g] / (grp_gap[g] + pen0)
                    _on_point_and_segment(f, i, a, b, xi, c * nx, c * ny)
                else:
                    # opened off another face (the point went round a convex corner of the
                    # other body, onto its next face or into the corner's outer region): no
                    # path from pen0 to 0 along that face was travelled, so the old
                    # tractions' trapezoidal work is booked at the rates along their face
                    # over this step, and the spring's energy 0.5 k_n pen0^2 is given up
                    xi = min(max(xi, 0.0), 1.0)
                    vrx = v[i, 0] - ((1.0 - xi) * v[a, 0] + xi * v[b, 0])
                    vry = v[i, 1] - ((1.0 - xi) * v[a, 1] + xi * v[b, 1])
                    vn0 = vrx * ty - vry * tx  # along the old face's outward normal (ty, -tx)
                    vt = vrx * tx + vry * ty
                    energy[2] += l0 * (0.5 * law_kn[law] * pen0 * pen0 - 0.5 * grp_hist[g, MC_HIST_PN] * vn0 * dt)
                    energy[1] += grp_hist[g, MC_HIST_E_T] - 0.5 * l0 * grp_hist[g, MC_HIST_PT] * vt * dt
            else:
                energy[1] += grp_hist[g, MC_HIST_E_T]
            grp_slip[g] = 0.0
            grp_hist[g, MC_HIST_PEN] = 0.0
            grp_hist[g, MC_HIST_PN] = 0.0
            grp_hist[g, MC_HIST_PT] = 0.0
            grp_hist[g, MC_HIST_E_T] = 0.0
            grp_hist[g, MC_HIST_SEG] = -1.0
            grp_hist[g, MC_HIST_LEN] = 0.0
            grp_hist[g, MC_HIST_GAP] = grp_gap[g] if seen else -1.0
            continue
        a = seg[s, 0]
        b = seg[s, 1]
        law = pair_law[pt_group[i], pt_group[a]]
        kn = law_kn[law]
        kt = law_kt[law]
        l = grp_len[g]
        pen = -grp_gap[g]
        xi = grp_xi[g]
        nx = grp_n[g, 0]
        ny = grp_n[g, 1]
        tx = -ny
        ty = nx
        vrx = v[i, 0] - ((1.0 - xi) * v[a, 0] + xi * v[b, 0])
        vry = v[i, 1] - ((1.0 - xi) * v[a, 1] + xi * v[b, 1])
        vn = vrx * nx + vry * ny  # > 0 separating
        vt = vrx * tx + vry * ty
        zeta = law_zeta[law]
        c_n = 0.0
        if zeta > 0.0:
            # effective masses: a rigid body's mass is shared by contact length
            if pt_rigid[i]:
                wi = 0.0 if pt_inv_mass[i] == 0.0 else body_contact_len[pt_body[i]] / (body_mass[pt_body[i]] * l)
            else:
                wi = pt_inv_mass[i]
            if pt_rigid[a]:
                ws = 0.0 if pt_inv_mass[a] == 0.0 else body_contact_len[grp_body[g]] / (body_mass[grp_body[g]] * l)
            else:
                ws = (1.0 - xi) * pt_inv_mass[a] + xi * pt_inv_mass[b]
            if wi + ws > 0.0:
                c_n = 2.0 * zeta * np.sqrt(kn * l / (wi + ws)) / l  # per unit length
        s_old = grp_slip[g]
        ds = vt * dt
        pn, pt, st = mc_tractions(pen, s_old, ds, kn, kt, law_mu[law], c_n, -vn)
        grp_slip[g] = st
        # dissipation from the law's own increments over the step: the trapezoidal work of
        # each traction on its relative displacement, minus the change of its spring energy
        # (zero for an elastic spring; the damper, the no-tension clip and Coulomb sliding)
        pen0 = grp_hist[g, MC_HIST_PEN]
        gap0 = grp_hist[g, MC_HIST_GAP]
        if pen0 == 0.0 or grp_hist[g, MC_HIST_SEG] == s:
            energy[2] += l * (0.5 * (grp_hist[g, MC_HIST_PN] + pn) * (pen - pen0) - 0.5 * kn * (pen * pen - pen0 * pen0))
        else:
            # the contact moved to another segment: pen and pen0 are measured from different
            # lines, so book the work of the damper's and the clip's share of the traction,
            # trapezoidal as above: the old traction at the rate along the old face (the
            # depth itself is continuous across the change, so the spring's part is kept)
            s0 = int(grp_hist[g, MC_HIST_SEG])
            a0, b0, _, t0x, t0y, xi0, _ = segment_frame(x, seg, i, s0, period)
            xi0 = min(max(xi0, 0.0), 1.0)
            vn0 = ((v[i, 0] - ((1.0 - xi0) * v[a0, 0] + xi0 * v[b0, 0])) * t0y
                   - (v[i, 1] - ((1.0 - xi0) * v[a0, 1] + xi0 * v[b0, 1])) * t0x)
            energy[2] += 0.5 * dt * (grp_hist[g, MC_HIST_LEN] * (kn * pen0 - grp_hist[g, MC_HIST_PN]) * vn0
                                     + l * (kn * pen - pn) * vn)
        energy[1] += l * (-0.5 * (grp_hist[g, MC_HIST_PT] + pt) * ds - 0.5 * kt * (st * st - s_old * s_old))
        e_t = 0.5 * kt * st * st * l
        grp_hist[g, MC_HIST_PEN] = pen
        grp_hist[g, MC_HIST_PN] = pn
        grp_hist[g, MC_HIST_PT] = pt
        grp_hist[g, MC_HIST_E_T] = e_t
        grp_hist[g, MC_HIST_SEG] = s
        grp_hist[g, MC_HIST_LEN] = l
        grp_hist[g, MC_HIST_GAP] = -1.0
        stored += 0.5 * kn * pen * pen * l + e_t
        # a contact that closed inside this step pushes with the onset correction
        pa = pn
        if pen0 == 0.0 and gap0 > 0.0:
            pa = pn * _onset_scale(gap0, pen)
        fx = l * (pa * nx + pt * tx)
        fy = l * (pa * ny + pt * ty)
        _on_point_and_segment(f, i, a, b, xi, fx, fy)
        grp_fn[g] = pa * l
        grp_ft[g] = pt * l
        # the tributary's share of the gradient of 0.5 k_n l pen^2: couples on the node's
        # two half-segments and on the contact tangent (net force and net moment zero)
        if not grp_grad[g]:
            continue
        q = 0.5 * kn * pen * pen * pt_weight[i]
        lx = min_image(x[b, 0] - x[a, 0], period)
        ly = x[b, 1] - x[a, 1]
        lseg = np.sqrt(lx * lx + ly * ly)
        s2 = -1
        beta = dbeta = xi2 = d2 = g2x = g2y = w2a = w2b = 0.0
        if not grp_vtx[g]:
            s2, beta, dbeta, _, xi2, d2, g2x, g2y, w2a, w2b = corner_blend(x, seg, seg_of_a, seg_of_b, i, s, xi,
                                                                           grp_gap[g], period)
        ls = _tributary_couples(f, x, seg, seg_of_a, seg_of_b, seg_half0, i, a, b, tx, ty, xi, lseg, period,
                                grp_vtx[g], nx, ny, pen, q * (1.0 - beta), scratch)
        if s2 >= 0:
            # near the bisector of a convex corner: l = (1 - beta) l_s + beta l_s2
            # (contact_geometry.corner_blend), each part's couples, then the weight's own
            # gradient -q (l_s2 - l_s) dbeta/du grad u, u = d2 / d - 1
            a2, b2, ln2, t2x, t2y, _, _ = segment_frame(x, seg, i, s2, period)
            l2 = _tributary_couples(f, x, seg, seg_of_a, seg_of_b, seg_half0, i, a2, b2, t2x, t2y, xi2, ln2,
                                    period, False, t2y, -t2x, pen, q * beta, scratch)
            c = q * (l2 - ls) * dbeta
            # grad d = (-n on i, (1 - xi) n on a, xi n on b); grad d2 = (g2 on i, -w2a g2 on
            # a2, -w2b g2 on b2): below the line of s2 g2 = -n2 and (w2a, w2b) = (1 - xi2,
            # xi2), beyond V's normal to s2 g2 points from V to i and V takes it all
            r = d2 / (pen * pen)
            f[i, 0] -= c * (g2x / pen + r * nx)
            f[i, 1] -= c * (g2y / pen + r * ny)
            f[a, 0] += c * r * (1.0 - xi) * nx
            f[a, 1] += c * r * (1.0 - xi) * ny
            f[b, 0] += c * r * xi * nx
            f[b, 1] += c * r * xi * ny
            f[a2, 0] += c * w2a * g2x / pen
            f[a2, 1] += c * w2a * g2y / pen
            f[b2, 0] += c * w2b * g2x / pen
            f[b2, 1] += c * w2b * g2y / pen
    energy[0] = stored
    for g in range(ng):
        body_contact_len[pt_body[grp_pt[g]]] = 0.0
        body_contact_len[grp_body[g]] = 0.0
