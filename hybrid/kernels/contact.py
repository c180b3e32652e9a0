"""Node-to-segment Mohr-Coulomb contact over the candidate groups of the interface.

A *group* is one (boundary point i of body A, body B) pair with its candidate segments of B.
Each step the closest segment onto which i projects is the contact segment (or, inside a
reflex vertex's wedge, the vertex itself); if i lies inside the other body (negative gap),
the penalty law acts.  The force on i is ``l (p_n n + p_t t)``, ``l`` the tributary length
of i (``tributary``), and its reaction goes to the segment's end points with the linear
weights (1 - xi, xi): action equals reaction, and the moment of the pair is the tangential
force times the gap.  The couples of -0.5 k_n pen^2 grad l make the normal force the exact
gradient of the stored 0.5 k_n l pen^2.  Serial loops: the accumulation order is fixed, so
results do not depend on the number of threads.
"""

import numpy as np
from numba import njit

from .detection import min_image

__all__ = ["group_geometry", "CLOSEST", "PROJECTING", "CONTACT", "mohr_coulomb_forces", "candidate_groups", "segment_frame", "tributary", "CORNER_COS"]

#: the contact face ends where the other boundary turns by more than 30 degrees
CORNER_COS = np.cos(np.radians(30.0))


@njit(cache=True)
def candidate_groups(cand_pt, cand_seg, seg, pt_body, out_n):
    """Split sorted candidates into (point, body) groups.

    Returns
    -------
    grp_start : (g + 1,) int64, candidate offsets
    grp_pt, grp_body : (g,) int64
    """
    m = cand_pt.shape[0]
    start = np.empty(m + 1, np.int64)
    gpt = np.empty(m, np.int64)
    gbody = np.empty(m, np.int64)
    g = 0
    for c in range(m):
        i = cand_pt[c]
        b = pt_body[seg[cand_seg[c], 0]]
        if g == 0 or i != gpt[g - 1] or b != gbody[g - 1]:
            start[g] = c
            gpt[g] = i
            gbody[g] = b
            g += 1
    start[g] = m
    out_n[0] = g
    return start[: g + 1].copy(), gpt[:g].copy(), gbody[:g].copy()


@njit(cache=True, inline="always")
def _turns(dot, e2):
    """True when a segment of squared length e2 turns away from a unit tangent by more
    than the corner angle (dot < CORNER_COS |e|, without a square root)."""
    return dot < 0.0 or dot * dot < CORNER_COS * CORNER_COS * e2


@njit(cache=True, inline="always")
def segment_frame(x, seg, i, s, period):
    """End points, length, unit tangent of segment s, and parameter and signed gap of point i.

    Returns
    -------
    a, b : int64; ln : float, µm; tx, ty : float; xi : float; gap : float, µm (> 0 outside,
    along the outward normal (ty, -tx))
    """
    a = seg[s, 0]
    b = seg[s, 1]
    dx = min_image(x[b, 0] - x[a, 0], period)
    dy = x[b, 1] - x[a, 1]
    ln = np.sqrt(dx * dx + dy * dy)
    tx = dx / ln
    ty = dy / ln
    rx = min_image(x[i, 0] - x[a, 0], period)
    ry = x[i, 1] - x[a, 1]
    xi = (rx * tx + ry * ty) / ln
    gap = rx * ty - ry * tx
    return a, b, ln, tx, ty, xi, gap


#: a half-segment of the node side counts fully when it runs within 20 degrees of the
#: contact tangent, not at all beyond 40 (a smooth step between: the 30-degree corner rule
#: made continuous, so that the tributary has a gradient)
C_LO = np.cos(np.radians(40.0))
C_HI = np.cos(np.radians(20.0))


@njit(cache=True, inline="always")
def _weight(c):
    """Smooth step of |cos| from 0 (c <= C_LO) to 1 (c >= C_HI), and its derivative."""
    z = (c - C_LO) / (C_HI - C_LO)
    if z <= 0.0:
        return 0.0, 0.0
    if z >= 1.0:
        return 1.0, 0.0
    return z * z * (3.0 - 2.0 * z), 6.0 * z * (1.0 - z) / (C_HI - C_LO)


@njit(cache=True, inline="always")
def _half(x, i, j, h0, tx, ty, lo_lim, hi_lim, period):
    """Half of the segment i-j seen along the contact tangent t, clipped to [lo, hi].

    Returns (ex, ey, ne, sg, c, full, proj, free): the segment vector i->j, its length, the
    sign and the |cos| of its angle to t, its reference half-length h0 clipped, its projected
    half clipped, and whether the projection is unclipped.
    """
    ex = min_image(x[j, 0] - x[i, 0], period)
    ey = x[j, 1] - x[i, 1]
    ne = np.sqrt(ex * ex + ey * ey)
    o = ex * tx + ey * ty
    sg = 1.0 if o >= 0.0 else -1.0
    pr = 0.5 * o
    pc = min(max(pr, lo_lim), hi_lim)
    full = abs(min(max(sg * h0, lo_lim), hi_lim))
    return ex, ey, ne, sg, abs(o) / ne, full, abs(pc), pc == pr


@njit(cache=True, inline="always")
def _half_gradient(out, k, g, sg, c, ex, ey, ne, tip, tx, ty):
    """Add one half-segment's share of grad l: out[k:k+2] (its vector e), out[5:7] (t).

    g = dl/dc of the half, tip = the projection's factor (0 when clipped)."""
    ux = ex / ne
    uy = ey / ne
    o = sg * c
    out[k] = g * sg * (tx - o * ux) / ne + tip * 0.5 * sg * tx
    out[k + 1] = g * sg * (ty - o * uy) / ne + tip * 0.5 * sg * ty
    out[5] += g * sg * ux + tip * 0.5 * sg * ex
    out[6] += g * sg * uy + tip * 0.5 * sg * ey


@njit(cache=True, inline="always")
def tributary(x, seg, seg_of_a, seg_of_b, seg_half0, i, a, b, tx, ty, xi, lseg, period, clip, out):
    """Tributary length (µm) of point i on the segment a->b (unit tangent t, length lseg), and
    its gradient.

    Each half-segment of i counts with its reference length (``seg_half0``: a deformable
    body's contact keeps its tributary as it strains) times a smooth weight w of its angle to
    t (1 within 20 degrees, 0 beyond 40): a corner node of a square on a floor gets half a
    spacing.  A tip, both of whose halves turn away, counts their projections on t (times
    (1 - w1)(1 - w2)), so that it still pushes.  Lengths are clipped at the ends of the
    contact face where the other boundary turns by more than 30 degrees (so that a face of
    length L carries exactly L whatever the two spacings).

    ``clip`` False: no face-end clipping (a vertex contact has no face).

    ``out`` (7,) receives l, then the derivatives of l with respect to the vector of the
    half before i (i -> seg_of_b[i]'s start) and after i (i -> seg_of_a[i]'s end), and with
    respect to the tangent t.  The contact force adds -0.5 k_n pen^2 grad l, so that it is
    the exact gradient of 0.5 k_n l pen^2 when the bodies turn.
    """
    lo_lim = -np.inf
    hi_lim = np.inf
    sp_m = seg_of_b[a] if clip else -1
    if sp_m >= 0:
        pm = seg[sp_m, 0]
        ex = min_image(x[a, 0] - x[pm, 0], period)
        ey = x[a, 1] - x[pm, 1]
        if _turns(ex * tx + ey * ty, ex * ex + ey * ey):
            lo_lim = -xi * lseg
    sn_m = seg_of_a[b] if clip else -1
    if sn_m >= 0:
        qm = seg[sn_m, 1]
        ex = min_image(x[qm, 0] - x[b, 0], period)
        ey = x[qm, 1] - x[b, 1]
        if _turns(ex * tx + ey * ty, ex * ex + ey * ey):
            hi_lim = (1.0 - xi) * lseg
    for k in range(7):
        out[k] = 0.0
    sp = seg_of_b[i]
    sn = seg_of_a[i]
    e1x = e1y = n1 = s1 = c1 = f1 = p1 = w1 = d1 = 0.0
    e2x = e2y = n2 = s2 = c2 = f2 = p2 = w2 = d2 = 0.0
    u1 = u2 = False
    if sp >= 0:
        e1x, e1y, n1, s1, c1, f1, p1, u1 = _half(x, i, seg[sp, 0], seg_half0[sp], tx, ty, lo_lim, hi_lim, period)
        w1, d1 = _weight(c1)
    if sn >= 0:
        e2x, e2y, n2, s2, c2, f2, p2, u2 = _half(x, i, seg[sn, 1], seg_half0[sn], tx, ty, lo_lim, hi_lim, period)
        w2, d2 = _weight(c2)
    tip = (1.0 - w1) * (1.0 - w2)
    out[0] = f1 * w1 + f2 * w2 + tip * (p1 + p2)
    # dl/dc of each half, then the chain to the half's vector e and to t:
    # c = sg (e . t) / |e|: dc/de = sg (t - c sg u) / |e|, dc/dt = sg u;
    # p = 0.5 sg (e . t) (unclipped): dp/de = 0.5 sg t, dp/dt = 0.5 sg e
    g1 = (f1 - (1.0 - w2) * (p1 + p2)) * d1
    g2 = (f2 - (1.0 - w1) * (p1 + p2)) * d2
    if sp >= 0:
        _half_gradient(out, 1, g1, s1, c1, e1x, e1y, n1, tip if u1 else 0.0, tx, ty)
    if sn >= 0:
        _half_gradient(out, 3, g2, s2, c2, e2x, e2y, n2, tip if u2 else 0.0, tx, ty)
    return out[0]


@njit(cache=True, inline="always")
def _has_gradient(out):
    for k in range(1, 7):
        if out[k] != 0.0:
            return True
    return False


#: group_geometry modes
CLOSEST, PROJECTING, CONTACT = 0, 1, 2


@njit(cache=True)
def group_geometry(x, seg, seg_of_a, seg_of_b, pt_weight, seg_half0, grp_start, grp_pt, cand_seg,
                   period, mode, g_seg, g_xi, g_gap, g_len, g_n, g_vtx, g_grad):
    """Contact geometry of every group: closest segment, parameter, gap, tributary length.

    Parameters
    ----------
    pt_weight : (n,) float, the body's consistent tributary length of a point divided by the
        half-sum of its adjacent segments (1 but for P2 elements: 2/3 at corners, 4/3 mid-side)
    seg_half0 : (s,) float, half the length of each segment at set-up (µm)
    mode : int
        ``PROJECTING`` (bonds): only segments onto which the point projects (0 <= xi <= 1)
        qualify, the closest of them by distance to its line; a group without one gets
        ``g_seg = -1``.  ``CONTACT``: the same, but a point whose closest boundary feature
        is a vertex lies inside the other body only if it is behind the lines of both
        segments at that vertex; otherwise it is outside and the group is open.  (Behind the
        line of a segment it projects onto is not inside: near a sharp tip the band behind
        one side reaches beyond the other.)  ``CLOSEST`` (time-step estimate): the closest
        segment by distance.
    g_seg : (g,) int64, out
    g_xi, g_gap, g_len : (g,) float, out: parameter on the segment, signed gap (µm, < 0
        penetration), tributary length of the point projected on the segment (µm)
    g_n : (g, 2) float, out: outward unit normal of the segment
    g_vtx : (g,) bool, out: the contact is with a vertex (the end of g_seg at g_xi = 0 or 1)
    g_grad : (g,) bool, out: the tributary length has a non-zero gradient (the force kernel
        then adds its couples).  In ``CONTACT`` mode the tributary is computed only for
        groups in contact (gap < 0; 0 for the others).
    """
    ng = grp_pt.shape[0]
    scratch = np.empty(7)
    for g in range(ng):
        i = grp_pt[g]
        g_vtx[g] = False
        g_grad[g] = False
        best = -1
        bd = np.inf
        bxi = 0.0
        cbest = -1
        cbd = np.inf
        cxi = 0.0
        bscore = -2.0
        tix = 0.0
        tiy = 0.0
        if mode == PROJECTING and seg_of_a[i] >= 0 and seg_of_b[i] >= 0:
            # the point's own boundary direction: a bond is made with the segment that faces
            # it (the most anti-parallel of those at the same distance), not with the side of
            # a grain whose corner it shares
            tix = min_image(x[seg[seg_of_a[i], 1], 0] - x[seg[seg_of_b[i], 0], 0], period)
            tiy = x[seg[seg_of_a[i], 1], 1] - x[seg[seg_of_b[i], 0], 1]
            tl = np.sqrt(tix * tix + tiy * tiy)
            if tl > 0.0:
                tix /= tl
                tiy /= tl
        for c in range(grp_start[g], grp_start[g + 1]):
            s = cand_seg[c]
            a = seg[s, 0]
            b = seg[s, 1]
            dx = min_image(x[b, 0] - x[a, 0], period)
            dy = x[b, 1] - x[a, 1]
            rx = min_image(x[i, 0] - x[a, 0], period)
            ry = x[i, 1] - x[a, 1]
            l2 = dx * dx + dy * dy
            xi = (rx * dx + ry * dy) / l2
            # squared distances: no square root per candidate
            if mode != PROJECTING:
                xc = min(max(xi, 0.0), 1.0)
                ex = rx - xc * dx
                ey = ry - xc * dy
                d2c = ex * ex + ey * ey
                if d2c < cbd:
                    cbd = d2c
                    cbest = s
                    cxi = xi
                if mode == CLOSEST:
                    continue
            if xi < 0.0 or xi > 1.0:
                continue
            cr = rx * dy - ry * dx
            d2 = cr * cr / l2
            if mode == PROJECTING:
                # ties (a point at a vertex shared by two segments, 1e-5 of a segment):
                # the segment that faces the point
                score = -(tix * dx + tiy * dy) / np.sqrt(l2)
                tie = 1e-10 * l2
                closer = d2 < bd - tie
                if closer or (d2 <= bd + tie and score > bscore + 1e-6):
                    bd = d2 if closer else min(bd, d2)
                    best = s
                    bxi = xi
                    bscore = score
            elif d2 < bd:
                bd = d2
                best = s
                bxi = xi
        if mode == CLOSEST:
            best = cbest
            bxi = cxi
        elif mode == CONTACT and cbest >= 0 and (cxi < 0.0 or cxi > 1.0):
            # the closest boundary feature is a vertex V.  Near a reflex vertex a point of
            # the outside always projects onto one of its two segments, and near a convex
            # one a point of the inside does: so the point is inside exactly when V is reflex
            # (the boundary turns right there, the Fourier debris are not convex), or, on a
            # straight run where round-off makes V the closest, behind the face.  The
            # contact is then with V itself (normal from the point to V, gap minus the
            # distance), recorded on the segment that ends at V (a deterministic choice:
            # both segments are at the same distance), with no face-end clipping of the
            # tributary.  At a convex vertex the point is outside, whatever a longer band
            # behind one side says.
            vtx = seg[cbest, 1] if cxi > 1.0 else seg[cbest, 0]
            s_in = seg_of_b[vtx]
            s_out = seg_of_a[vtx]
            best = -1
            if s_in >= 0 and s_out >= 0 and cbd > 0.0:
                a = seg[s_in, 0]
                q = seg[s_out, 1]
                ax = min_image(x[vtx, 0] - x[a, 0], period)
                ay = x[vtx, 1] - x[a, 1]
                bx = min_image(x[q, 0] - x[vtx, 0], period)
                by = x[q, 1] - x[vtx, 1]
                # pseudo-normal test: behind the sum of the two segments' outward normals (the
                # normal cone of a convex vertex points out, of a reflex one in; on a straight
                # run of segments it is the face's own normal)
                la = np.sqrt(ax * ax + ay * ay)
                lb = np.sqrt(bx * bx + by * by)
                px = min_image(x[i, 0] - x[vtx, 0], period)
                py = x[i, 1] - x[vtx, 1]
                if px * (ay / la + by / lb) - py * (ax / la + bx / lb) < 0.0:
                    dist = np.sqrt(cbd)
                    nx = min_image(x[vtx, 0] - x[i, 0], period) / dist
                    ny = (x[vtx, 1] - x[i, 1]) / dist
                    g_seg[g] = s_in
                    g_vtx[g] = True
                    g_n[g, 0] = nx
                    g_n[g, 1] = ny
                    g_xi[g] = 1.0
                    g_gap[g] = -dist
                    g_len[g] = pt_weight[i] * tributary(x, seg, seg_of_a, seg_of_b, seg_half0, i, a, vtx, -ny, nx,
                                                        1.0, la, period, False, scratch)
                    g_grad[g] = _has_gradient(scratch)
                    continue
        g_seg[g] = best
        if best < 0:
            g_gap[g] = np.inf
            continue
        a, b, ln, tx, ty, _, gap = segment_frame(x, seg, i, best, period)
        g_n[g, 0] = ty
        g_n[g, 1] = -tx
        g_xi[g] = bxi
        g_gap[g] = gap
        if mode == CONTACT and gap >= 0.0:
            g_len[g] = 0.0
            continue
        g_len[g] = pt_weight[i] * tributary(x, seg, seg_of_a, seg_of_b, seg_half0, i, a, b, tx, ty, bxi, ln, period,
                                            True, scratch)
        g_grad[g] = _has_gradient(scratch)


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


@njit(cache=True)
def mohr_coulomb_forces(dt, x, v, seg, seg_of_a, seg_of_b, seg_half0, pt_weight, period,
                        pt_body, pt_group, pt_rigid, pt_inv_mass, body_mass,
                        grp_pt, grp_body, grp_skip, pair_law, law_kn, law_kt, law_mu, law_zeta,
                        g_seg, g_xi, g_gap, g_len, g_n, g_vtx, g_grad, body_clen,
                        g_slip, g_hist, g_fn, g_ft, f, energy):
    """Mohr-Coulomb penalty forces of all groups for one step.

    Parameters
    ----------
    dt : float, µs (the step: slip increments are v_t dt)
    x, v : (n, 2) float, boundary points, µm and m/s
    seg_of_a, seg_of_b, seg_half0, pt_weight, period : as for ``group_geometry`` (the
        gradient of the tributary length)
    pt_rigid : (n,) bool; pt_inv_mass : (n,) float; body_mass : (n_bodies,) float
    grp_skip : (g,) bool, groups carried by an intact cohesive bond
    law_* : (n_laws,) float: k_n, k_t (MPa/µm), mu, damping ratio
    body_clen : (n_bodies,) float, scratch: contact length per body this step
    g_slip : (g,) float, elastic tangential slip (µm), history, updated
    g_hist : (g, 7) float, history of the last step: penetration (µm), normal and tangential
        tractions (MPa), tangential spring energy (µJ/m), contact segment, tributary length
        (µm), gap of an open contact (µm, -1 unknown); for the dissipation and the onset and
        release corrections of the next
    g_fn, g_ft : (g,) float, out: normal and tangential force of the group (N/m)
    f : (n, 2) float, accumulated forces on boundary points (N/m)
    energy : (3,) float: [0] stored (set), [1] friction dissipation, [2] damping
        dissipation (accumulated), µJ/m
    """
    ng = grp_pt.shape[0]
    scratch = np.empty(7)
    for g in range(ng):
        if g_seg[g] >= 0 and g_gap[g] < 0.0 and not grp_skip[g]:
            body_clen[pt_body[grp_pt[g]]] += g_len[g]
            body_clen[grp_body[g]] += g_len[g]
    stored = 0.0
    for g in range(ng):
        g_fn[g] = 0.0
        g_ft[g] = 0.0
        s = g_seg[g]
        i = grp_pt[g]
        if s < 0 or g_gap[g] >= 0.0 or grp_skip[g] or g_len[g] <= 0.0:
            # contact open: the tangential spring unloads by slipping (its energy is
            # dissipated by friction), the normal spring is empty
            pen0 = g_hist[g, 0]
            seen = s >= 0 and not grp_skip[g] and g_gap[g] >= 0.0
            if pen0 > 0.0 and not grp_skip[g]:
                # opened inside this step: the normal traction's own path from pen0 to 0
                # (the damper's and the clip's share)
                law = pair_law[pt_group[i], pt_group[seg[int(g_hist[g, 4]), 0]]]
                l0 = g_hist[g, 5]
                energy[2] += l0 * (0.5 * law_kn[law] * pen0 * pen0 - 0.5 * g_hist[g, 1] * pen0)
            if pen0 > 0.0 and seen:
                # at gap g_gap: the tangential spring's trapezoidal work of the step, and the
                # release correction of the penalty force (see _onset_scale)
                a = seg[s, 0]
                b = seg[s, 1]
                l0 = g_hist[g, 5]
                xi = g_xi[g]
                nx = g_n[g, 0]
                ny = g_n[g, 1]
                vrx = v[i, 0] - ((1.0 - xi) * v[a, 0] + xi * v[b, 0])
                vry = v[i, 1] - ((1.0 - xi) * v[a, 1] + xi * v[b, 1])
                vt = -vrx * ny + vry * nx
                energy[1] += g_hist[g, 3] - 0.5 * l0 * g_hist[g, 2] * vt * dt
                c = -0.5 * l0 * g_hist[g, 1] * g_gap[g] / (g_gap[g] + pen0)
                _on_point_and_segment(f, i, a, b, xi, c * nx, c * ny)
            else:
                energy[1] += g_hist[g, 3]
            g_slip[g] = 0.0
            g_hist[g, 0] = 0.0
            g_hist[g, 1] = 0.0
            g_hist[g, 2] = 0.0
            g_hist[g, 3] = 0.0
            g_hist[g, 4] = -1.0
            g_hist[g, 5] = 0.0
            g_hist[g, 6] = g_gap[g] if seen else -1.0
            continue
        a = seg[s, 0]
        b = seg[s, 1]
        law = pair_law[pt_group[i], pt_group[a]]
        kn = law_kn[law]
        kt = law_kt[law]
        l = g_len[g]
        pen = -g_gap[g]
        xi = g_xi[g]
        nx = g_n[g, 0]
        ny = g_n[g, 1]
        tx = -ny
        ty = nx
        vrx = v[i, 0] - ((1.0 - xi) * v[a, 0] + xi * v[b, 0])
        vry = v[i, 1] - ((1.0 - xi) * v[a, 1] + xi * v[b, 1])
        vn = vrx * nx + vry * ny  # > 0 separating
        vt = vrx * tx + vry * ty
        pn = kn * pen
        zeta = law_zeta[law]
        if zeta > 0.0:
            # effective masses: a rigid body's mass is shared by contact length
            if pt_rigid[i]:
                wi = 0.0 if pt_inv_mass[i] == 0.0 else body_clen[pt_body[i]] / (body_mass[pt_body[i]] * l)
            else:
                wi = pt_inv_mass[i]
            if pt_rigid[a]:
                ws = 0.0 if pt_inv_mass[a] == 0.0 else body_clen[grp_body[g]] / (body_mass[grp_body[g]] * l)
            else:
                ws = (1.0 - xi) * pt_inv_mass[a] + xi * pt_inv_mass[b]
            if wi + ws > 0.0:
                pn -= 2.0 * zeta * np.sqrt(kn * l / (wi + ws)) / l * vn  # per unit length
        if pn < 0.0:
            pn = 0.0
        # tangential spring with Coulomb cap
        s_old = g_slip[g]
        ds = vt * dt
        st = s_old + ds
        pt = -kt * st
        cap = law_mu[law] * pn
        if abs(pt) > cap:
            pt = cap if pt > 0.0 else -cap
            st = -pt / kt
        g_slip[g] = st
        # dissipation from the law's own increments over the step: the trapezoidal work of
        # each traction on its relative displacement, minus the change of its spring energy
        # (zero for an elastic spring; the damper, the no-tension clip and Coulomb sliding)
        pen0 = g_hist[g, 0]
        gap0 = g_hist[g, 6]
        if pen0 == 0.0 or g_hist[g, 4] == s:
            energy[2] += l * (0.5 * (g_hist[g, 1] + pn) * (pen - pen0) - 0.5 * kn * (pen * pen - pen0 * pen0))
        elif pn > 0.0:
            # the contact moved to another segment: pen and pen0 are measured from different
            # lines, so book the damper's own power instead
            energy[2] += l * (kn * pen - pn) * vn * dt
        energy[1] += l * (-0.5 * (g_hist[g, 2] + pt) * ds - 0.5 * kt * (st * st - s_old * s_old))
        e_t = 0.5 * kt * st * st * l
        g_hist[g, 0] = pen
        g_hist[g, 1] = pn
        g_hist[g, 2] = pt
        g_hist[g, 3] = e_t
        g_hist[g, 4] = s
        g_hist[g, 5] = l
        g_hist[g, 6] = -1.0
        stored += 0.5 * kn * pen * pen * l + e_t
        # a contact that closed inside this step pushes with the onset correction
        pa = pn
        if pen0 == 0.0 and gap0 > 0.0:
            pa = pn * _onset_scale(gap0, pen)
        fx = l * (pa * nx + pt * tx)
        fy = l * (pa * ny + pt * ty)
        _on_point_and_segment(f, i, a, b, xi, fx, fy)
        g_fn[g] = pa * l
        g_ft[g] = pt * l
        # the tributary's share of the gradient of 0.5 k_n l pen^2: couples on the node's
        # two half-segments and on the contact tangent (net force and net moment zero)
        if not g_grad[g]:
            continue
        q = 0.5 * kn * pen * pen * pt_weight[i]
        lx = min_image(x[b, 0] - x[a, 0], period)
        ly = x[b, 1] - x[a, 1]
        lseg = np.sqrt(lx * lx + ly * ly)
        tributary(x, seg, seg_of_a, seg_of_b, seg_half0, i, a, b, tx, ty, xi, lseg, period, not g_vtx[g], scratch)
        sp = seg_of_b[i]
        if sp >= 0:
            _couple(f, seg[sp, 0], i, q * scratch[1], q * scratch[2])
        sn = seg_of_a[i]
        if sn >= 0:
            _couple(f, seg[sn, 1], i, q * scratch[3], q * scratch[4])
        Tx = scratch[5]
        Ty = scratch[6]
        if g_vtx[g]:
            # a vertex contact: t = R n with n = (x_v - x_i) / pen
            rx = Ty
            ry = -Tx
            dn = rx * nx + ry * ny
            _couple(f, a if xi == 0.0 else b, i, q * (rx - dn * nx) / pen, q * (ry - dn * ny) / pen)
        else:
            dt_ = Tx * tx + Ty * ty
            _couple(f, b, a, q * (Tx - dt_ * tx) / lseg, q * (Ty - dt_ * ty) / lseg)
    energy[0] = stored
    for g in range(ng):
        body_clen[pt_body[grp_pt[g]]] = 0.0
        body_clen[grp_body[g]] = 0.0
