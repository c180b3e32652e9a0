"""Node-to-segment Mohr-Coulomb contact over the candidate groups of the interface.

A *group* is one (boundary point i of body A, body B) pair with its candidate segments of B.
Each step the closest segment onto which i projects is the contact segment; if i lies
behind it (negative gap), the penalty law acts.  The force on i is ``l (p_n n + p_t t)``,
``l`` the tributary length of i projected on the segment, and its reaction goes to the
segment's end points with the linear weights (1 - xi, xi): action equals reaction, and the
moment of the pair is the tangential force times the gap.  Serial loops: the accumulation
order is fixed, so results do not depend on the number of threads.
"""

import numpy as np
from numba import njit

from .detection import min_image

__all__ = ["group_geometry", "mohr_coulomb_forces", "candidate_groups", "segment_frame", "tributary", "CORNER_COS"]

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


@njit(cache=True, inline="always")
def _half(x, i, j, tx, ty, lo_lim, hi_lim, period):
    """Half of the segment i-j as seen along the contact tangent t, clipped to [lo, hi]:
    (its full half-length if it runs within the corner angle of t, else 0; its projection)."""
    ex = min_image(x[j, 0] - x[i, 0], period)
    ey = x[j, 1] - x[i, 1]
    o = ex * tx + ey * ty
    proj = abs(min(max(0.5 * o, lo_lim), hi_lim))
    full = 0.0
    if not _turns(abs(o), ex * ex + ey * ey):
        h = 0.5 * np.sqrt(ex * ex + ey * ey)
        full = abs(min(max(-h if o < 0.0 else h, lo_lim), hi_lim))
    return full, proj


@njit(cache=True, inline="always")
def tributary(x, seg, seg_of_a, seg_of_b, i, a, b, tx, ty, xi, lseg, period):
    """Tributary length (µm) of point i on the segment a->b (unit tangent t, length lseg).

    Half of each segment adjacent to i, projected on t, clipped at the ends of the contact
    face where the other boundary turns by more than 30 degrees (so that a face of length L
    carries exactly L whatever the two spacings).
    """
    lo_lim = -np.inf
    hi_lim = np.inf
    sp_m = seg_of_b[a]
    if sp_m >= 0:
        pm = seg[sp_m, 0]
        ex = min_image(x[a, 0] - x[pm, 0], period)
        ey = x[a, 1] - x[pm, 1]
        if _turns(ex * tx + ey * ty, ex * ex + ey * ey):
            lo_lim = -xi * lseg
    sn_m = seg_of_a[b]
    if sn_m >= 0:
        qm = seg[sn_m, 1]
        ex = min_image(x[qm, 0] - x[b, 0], period)
        ey = x[qm, 1] - x[b, 1]
        if _turns(ex * tx + ey * ty, ex * ex + ey * ey):
            hi_lim = (1.0 - xi) * lseg
    # each half-segment of i counts with its whole length (not its projection: the contact
    # stays conservative when the bodies turn) if it runs within the corner angle of the
    # contact tangent, and not at all if it turns away (the side of a corner)
    # a tip (both halves turning away) keeps the projected lengths, so that it still pushes
    trib = 0.0
    proj = 0.0
    sp = seg_of_b[i]
    if sp >= 0:
        t_, p_ = _half(x, i, seg[sp, 0], tx, ty, lo_lim, hi_lim, period)
        trib += t_
        proj += p_
    sn = seg_of_a[i]
    if sn >= 0:
        t_, p_ = _half(x, i, seg[sn, 1], tx, ty, lo_lim, hi_lim, period)
        trib += t_
        proj += p_
    return trib if trib > 0.0 else proj


@njit(cache=True)
def group_geometry(x, seg, seg_of_a, seg_of_b, pt_weight, grp_start, grp_pt, cand_seg, period,
                   projecting_only, g_seg, g_xi, g_gap, g_len, g_n):
    """Contact geometry of every group: closest segment, parameter, gap, tributary length.

    Parameters
    ----------
    pt_weight : (n,) float, the body's consistent tributary length of a point divided by the
        half-sum of its adjacent segments (1 but for P2 elements: 2/3 at corners, 4/3 mid-side)
    projecting_only : bool
        True: only segments onto which the point projects (0 <= xi <= 1) qualify, and a
        group without one gets ``g_seg = -1``.  False (time-step estimate): the closest
        segment by distance.
    g_seg : (g,) int64, out
    g_xi, g_gap, g_len : (g,) float, out: parameter on the segment, signed gap (µm, < 0
        penetration), tributary length of the point projected on the segment (µm)
    g_n : (g, 2) float, out: outward unit normal of the segment
    """
    ng = grp_pt.shape[0]
    for g in range(ng):
        i = grp_pt[g]
        best = -1
        bd = np.inf
        bxi = 0.0
        bgap = 0.0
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
            if projecting_only:
                if xi < 0.0 or xi > 1.0:
                    continue
                cr = rx * dy - ry * dx
                d2 = cr * cr / l2
            else:
                xc = min(max(xi, 0.0), 1.0)
                ex = rx - xc * dx
                ey = ry - xc * dy
                d2 = ex * ex + ey * ey
            if d2 < bd:
                bd = d2
                best = s
                bxi = xi
        g_seg[g] = best
        if best < 0:
            g_gap[g] = np.inf
            continue
        a, b, ln, tx, ty, _, gap = segment_frame(x, seg, i, best, period)
        g_n[g, 0] = ty
        g_n[g, 1] = -tx
        g_xi[g] = bxi
        g_gap[g] = gap
        g_len[g] = pt_weight[i] * tributary(x, seg, seg_of_a, seg_of_b, i, a, b, tx, ty, bxi, ln, period)


@njit(cache=True)
def mohr_coulomb_forces(dt, x, v, seg, pt_body, pt_group, pt_rigid, pt_inv_mass, body_mass,
                        grp_pt, grp_body, grp_skip, pair_law, law_kn, law_kt, law_mu, law_zeta,
                        g_seg, g_xi, g_gap, g_len, g_n, body_clen,
                        g_slip, g_hist, g_fn, g_ft, f, energy):
    """Mohr-Coulomb penalty forces of all groups for one step.

    Parameters
    ----------
    dt : float, µs (the step: slip increments are v_t dt)
    x, v : (n, 2) float, boundary points, µm and m/s
    pt_rigid : (n,) bool; pt_inv_mass : (n,) float; body_mass : (n_bodies,) float
    grp_skip : (g,) bool, groups carried by an intact cohesive bond
    law_* : (n_laws,) float: k_n, k_t (MPa/µm), mu, damping ratio
    body_clen : (n_bodies,) float, scratch: contact length per body this step
    g_slip : (g,) float, elastic tangential slip (µm), history, updated
    g_hist : (g, 5) float, history of the last step: penetration (µm), normal and tangential
        tractions (MPa), tangential spring energy (µJ/m), contact segment; for the dissipation
        of the next
    g_fn, g_ft : (g,) float, out: normal and tangential force of the group (N/m)
    f : (n, 2) float, accumulated forces on boundary points (N/m)
    energy : (3,) float: [0] stored (set), [1] friction dissipation, [2] damping
        dissipation (accumulated), µJ/m
    """
    ng = grp_pt.shape[0]
    for g in range(ng):
        if g_seg[g] >= 0 and g_gap[g] < 0.0 and not grp_skip[g]:
            body_clen[pt_body[grp_pt[g]]] += g_len[g]
            body_clen[grp_body[g]] += g_len[g]
    stored = 0.0
    for g in range(ng):
        g_fn[g] = 0.0
        g_ft[g] = 0.0
        s = g_seg[g]
        if s < 0 or g_gap[g] >= 0.0 or grp_skip[g]:
            # contact open: the tangential spring unloads by slipping (its energy is
            # dissipated by friction), the normal spring is empty
            energy[1] += g_hist[g, 3]
            g_slip[g] = 0.0
            g_hist[g, 0] = 0.0
            g_hist[g, 1] = 0.0
            g_hist[g, 2] = 0.0
            g_hist[g, 3] = 0.0
            g_hist[g, 4] = -1.0
            continue
        i = grp_pt[g]
        a = seg[s, 0]
        b = seg[s, 1]
        law = pair_law[pt_group[i], pt_group[a]]
        kn = law_kn[law]
        kt = law_kt[law]
        l = g_len[g]
        if l <= 0.0:
            continue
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
        stored += 0.5 * kn * pen * pen * l + e_t
        fx = l * (pn * nx + pt * tx)
        fy = l * (pn * ny + pt * ty)
        f[i, 0] += fx
        f[i, 1] += fy
        f[a, 0] -= (1.0 - xi) * fx
        f[a, 1] -= (1.0 - xi) * fy
        f[b, 0] -= xi * fx
        f[b, 1] -= xi * fy
        g_fn[g] = pn * l
        g_ft[g] = pt * l
    energy[0] = stored
    for g in range(ng):
        body_clen[pt_body[grp_pt[g]]] = 0.0
        body_clen[grp_body[g]] = 0.0
