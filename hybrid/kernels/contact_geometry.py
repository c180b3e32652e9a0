"""Contact geometry over the candidate groups of the interface.

A *group* is one (boundary point i of body A, body B) pair with its candidate segments of B
(``candidate_groups``).  Each step the closest segment onto which i projects is the contact
segment (or, inside a reflex vertex's wedge, the vertex itself), with the point's parameter
on it, its signed gap and its tributary length (``group_geometry``, ``segment_frame``,
``tributary``).  The forces on that geometry are in ``hybrid/kernels/contact_forces.py``,
the bonds' in ``hybrid/kernels/bonds.py``.
"""

import numpy as np
from numba import njit, prange

from .detection import min_image

__all__ = ["CORNER_COS", "CLOSEST", "PROJECTING", "CONTACT", "candidate_groups", "segment_frame", "corner_blend",
           "tributary", "group_geometry", "group_geometry_parallel"]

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
    contact face where the other boundary turns away (a convex corner) by more than 30
    degrees (so that a face of length L carries exactly L whatever the two spacings); a
    reflex corner does not end the face: a point beyond it is in contact with the vertex
    (``group_geometry``), whose unclipped tributary then continues the face's.

    ``clip`` False: no face-end clipping (a vertex contact has no face).

    ``out`` (9,) receives l, then the derivatives of l with respect to the vector of the
    half before i (i -> seg_of_b[i]'s start) and after i (i -> seg_of_a[i]'s end), with
    respect to the tangent t, and (out[7], out[8]) with respect to the two face-end limits
    ``lo = (x_a - x_i) . t`` and ``hi = (x_b - x_i) . t`` where they clip (their own
    dependence on t is in out[5:7]).  The contact force adds -0.5 k_n pen^2 grad l, so that
    it is the exact gradient of 0.5 k_n l pen^2 when the bodies turn and when a point
    slides along a face towards its clipped end.
    """
    lo_lim = -np.inf
    hi_lim = np.inf
    sp_m = seg_of_b[a] if clip else -1
    if sp_m >= 0:
        pm = seg[sp_m, 0]
        ex = min_image(x[a, 0] - x[pm, 0], period)
        ey = x[a, 1] - x[pm, 1]
        # only a convex end (the boundary, counter-clockwise, turns left at a): at a reflex
        # one the neighbouring face carries on, and an unclipped tributary there is the one
        # of the vertex contact beyond it (continuous energy across the two)
        if ex * ty - ey * tx > 0.0 and _turns(ex * tx + ey * ty, ex * ex + ey * ey):
            lo_lim = -xi * lseg
    sn_m = seg_of_a[b] if clip else -1
    if sn_m >= 0:
        qm = seg[sn_m, 1]
        ex = min_image(x[qm, 0] - x[b, 0], period)
        ey = x[qm, 1] - x[b, 1]
        if tx * ey - ty * ex > 0.0 and _turns(ex * tx + ey * ty, ex * ex + ey * ey):
            hi_lim = (1.0 - xi) * lseg
    for k in range(9):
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
    # the limits' share: a full half clipped at a limit counts |limit| (times its weight), a
    # projection clipped at it counts |limit| (times tip)
    if lo_lim > -np.inf or hi_lim < np.inf:
        dlo = 0.0
        dhi = 0.0
        for (has, s_, h0, e_x, e_y, w_) in ((sp >= 0, s1, seg_half0[sp] if sp >= 0 else 0.0, e1x, e1y, w1),
                                          (sn >= 0, s2, seg_half0[sn] if sn >= 0 else 0.0, e2x, e2y, w2)):
            if not has:
                continue
            v = s_ * h0
            if v < lo_lim:
                dlo += w_ * (1.0 if lo_lim > 0.0 else -1.0)
            elif v > hi_lim:
                dhi += w_ * (1.0 if hi_lim > 0.0 else -1.0)
            pr = 0.5 * (e_x * tx + e_y * ty)
            if pr < lo_lim:
                dlo += tip * (1.0 if lo_lim > 0.0 else -1.0)
            elif pr > hi_lim:
                dhi += tip * (1.0 if hi_lim > 0.0 else -1.0)
        if dlo != 0.0 or dhi != 0.0:
            out[7] = dlo
            out[8] = dhi
            # d lo / d t = x_a - x_i, d hi / d t = x_b - x_i
            out[5] += dlo * min_image(x[a, 0] - x[i, 0], period) + dhi * min_image(x[b, 0] - x[i, 0], period)
            out[6] += dlo * (x[a, 1] - x[i, 1]) + dhi * (x[b, 1] - x[i, 1])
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
def corner_blend(x, seg, seg_of_a, seg_of_b, i, s, xi, gap, period):
    """The blend of a contact on face s with the face beyond its nearer end, when that end
    is a convex corner V and point i is inside (docs/physics.md section 3, "The bisector of
    a convex corner").

    The closest face changes at the corner's bisector, where the depth is continuous but
    the tributary is not (its tangent and its clipping belong to the face).  With d the
    depth below s and d2 the distance to the other face s2 (d2 >= d: s is the closer),
    u = d2 / d - 1 and ``beta = (1 - S(u)) / 2``, S the C2 step 10 u^3 - 15 u^4 + 6 u^5 (1/2
    at the bisector, 0 from d2 = 2 d on), the tributary is ``(1 - beta) l_s + beta l_s2``:
    the same from both sides at the bisector.  d2 is the depth below the line of s2 where i
    projects onto s2, and its distance to V where i lies beyond V's normal to s2 (the two
    agree on that normal): at a corner that turns by less than 60 degrees the blend reaches
    past that normal (u < 1 there), and ending it there made the tributary jump.

    Returns (s2, beta, dbeta_du, u, xi2, d2, g2x, g2y, w2a, w2b): s2 = -1 (and beta 0) when
    no blend applies; (g2x, g2y) the gradient of d2 with respect to the point, and
    ``-w2a (g2x, g2y)``, ``-w2b (g2x, g2y)`` its gradient with respect to the ends of s2.
    """
    d = -gap
    if d <= 0.0:
        return -1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    a = seg[s, 0]
    b = seg[s, 1]
    if xi > 0.5:
        s2 = seg_of_a[b]
        v = b
    else:
        s2 = seg_of_b[a]
        v = a
    if s2 < 0:
        return -1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    # convex at V: the counter-clockwise boundary turns left (incoming x outgoing > 0)
    p = seg[s2, 1] if v == b else seg[s2, 0]  # the far end of s2
    ex = min_image(x[b, 0] - x[a, 0], period)
    ey = x[b, 1] - x[a, 1]
    fx = min_image(x[p, 0] - x[v, 0], period)
    fy = x[p, 1] - x[v, 1]
    cross = ex * fy - ey * fx if v == b else -(fx * ey - fy * ex)
    if not cross > 0.0:
        return -1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    _, _, _, t2x, t2y, xi2, gap2 = segment_frame(x, seg, i, s2, period)
    # the fraction of s2 from V towards its far end: < 0 beyond V's normal to s2
    zeta = xi2 if v == b else 1.0 - xi2
    if zeta > 1.0:
        return -1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if zeta >= 0.0:
        if not gap2 < 0.0:
            return -1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        d2 = -gap2
        g2x = -t2y  # minus the outward normal (t2y, -t2x) of s2
        g2y = t2x
        w2a = 1.0 - xi2
        w2b = xi2
    else:
        rx = min_image(x[i, 0] - x[v, 0], period)
        ry = x[i, 1] - x[v, 1]
        d2 = np.sqrt(rx * rx + ry * ry)
        g2x = rx / d2
        g2y = ry / d2
        w2a = 1.0 if v == b else 0.0  # V is the start of s2 (after s) or its end (before s)
        w2b = 1.0 - w2a
    u = max(d2 / d - 1.0, 0.0)
    if u >= 1.0:
        return -1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    # a C2 step (its force is continuous with its first derivative)
    beta = 0.5 * (1.0 - u * u * u * (10.0 + u * (6.0 * u - 15.0)))
    return s2, beta, -15.0 * u * u * (1.0 - u) * (1.0 - u), u, xi2, d2, g2x, g2y, w2a, w2b


@njit(cache=True, inline="always")
def _has_gradient(out):
    for k in range(1, 9):
        if out[k] != 0.0:
            return True
    return False


#: group_geometry modes
CLOSEST, PROJECTING, CONTACT = 0, 1, 2


@njit(cache=True)
def group_geometry(x, seg, seg_of_a, seg_of_b, pt_weight, seg_half0, grp_start, grp_pt, cand_seg,
                   period, mode, grp_seg, grp_xi, grp_gap, grp_len, grp_n, grp_vtx, grp_grad):
    """Contact geometry of every group: closest segment, parameter, gap, tributary length.

    Parameters
    ----------
    pt_weight : (n,) float, the body's consistent tributary length of a point divided by the
        half-sum of its adjacent segments (1 but for P2 elements: 2/3 at corners, 4/3 mid-side)
    seg_half0 : (s,) float, half the length of each segment at set-up (µm)
    mode : int
        ``PROJECTING`` (bonds): only segments onto which the point projects (0 <= xi <= 1)
        qualify, the closest of them by distance to its line; a group without one gets
        ``grp_seg = -1``.  ``CONTACT``: the same, but a point whose closest boundary feature
        is a vertex lies inside the other body only if it is behind the lines of both
        segments at that vertex; otherwise it is outside and the group is open.  (Behind the
        line of a segment it projects onto is not inside: near a sharp tip the band behind
        one side reaches beyond the other.)  ``CLOSEST`` (time-step estimate): the closest
        segment by distance.
    grp_seg : (g,) int64, out
    grp_xi, grp_gap, grp_len : (g,) float, out: parameter on the segment, signed gap (µm, < 0
        penetration), tributary length of the point projected on the segment (µm)
    grp_n : (g, 2) float, out: outward unit normal of the segment
    grp_vtx : (g,) bool, out: the contact is with a vertex (the end of grp_seg at grp_xi = 0 or 1)
    grp_grad : (g,) bool, out: the tributary length has a non-zero gradient (the force kernel
        then adds its couples).  In ``CONTACT`` mode the tributary is computed only for
        groups in contact (gap < 0; 0 for the others).
    """
    ng = grp_pt.shape[0]
    scratch = np.empty(9)
    for g in range(ng):
        _one_group(g, x, seg, seg_of_a, seg_of_b, pt_weight, seg_half0, grp_start, grp_pt, cand_seg, period, mode,
                   grp_seg, grp_xi, grp_gap, grp_len, grp_n, grp_vtx, grp_grad, scratch)


#: groups per task of the threaded geometry
CHUNK = 2048


@njit(cache=True, parallel=True)
def group_geometry_parallel(x, seg, seg_of_a, seg_of_b, pt_weight, seg_half0, grp_start, grp_pt, cand_seg,
                            period, mode, grp_seg, grp_xi, grp_gap, grp_len, grp_n, grp_vtx, grp_grad):
    """`group_geometry` (same arguments) with the groups in chunks on numba's threads (``[run]
    threads`` > 1): each group's geometry is its own, so the bits are the serial kernel's."""
    ng = grp_pt.shape[0]
    m = (ng + CHUNK - 1) // CHUNK
    for c in prange(m):
        scratch = np.empty(9)
        for g in range(c * CHUNK, min(ng, (c + 1) * CHUNK)):
            _one_group(g, x, seg, seg_of_a, seg_of_b, pt_weight, seg_half0, grp_start, grp_pt, cand_seg, period,
                       mode, grp_seg, grp_xi, grp_gap, grp_len, grp_n, grp_vtx, grp_grad, scratch)


@njit(cache=True, inline="always")
def _one_group(g, x, seg, seg_of_a, seg_of_b, pt_weight, seg_half0, grp_start, grp_pt, cand_seg, period, mode,
               grp_seg, grp_xi, grp_gap, grp_len, grp_n, grp_vtx, grp_grad, scratch):
    """`group_geometry` of group g."""
    i = grp_pt[g]
    grp_vtx[g] = False
    grp_grad[g] = False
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
                grp_seg[g] = s_in
                grp_vtx[g] = True
                grp_n[g, 0] = nx
                grp_n[g, 1] = ny
                grp_xi[g] = 1.0
                grp_gap[g] = -dist
                grp_len[g] = pt_weight[i] * tributary(x, seg, seg_of_a, seg_of_b, seg_half0, i, a, vtx, -ny, nx,
                                                    1.0, la, period, False, scratch)
                grp_grad[g] = _has_gradient(scratch)
                return
    grp_seg[g] = best
    if best < 0:
        grp_gap[g] = np.inf
        return
    a, b, ln, tx, ty, _, gap = segment_frame(x, seg, i, best, period)
    grp_n[g, 0] = ty
    grp_n[g, 1] = -tx
    grp_xi[g] = bxi
    grp_gap[g] = gap
    if mode == CONTACT and gap >= 0.0:
        grp_len[g] = 0.0
        return
    grp_len[g] = pt_weight[i] * tributary(x, seg, seg_of_a, seg_of_b, seg_half0, i, a, b, tx, ty, bxi, ln, period,
                                        True, scratch)
    grp_grad[g] = _has_gradient(scratch)
    if mode == CONTACT:
        s2, beta, _, _, xi2, _, _, _, _, _ = corner_blend(x, seg, seg_of_a, seg_of_b, i, best, bxi, gap, period)
        if s2 >= 0:
            a2, b2, ln2, t2x, t2y, _, _ = segment_frame(x, seg, i, s2, period)
            l2 = tributary(x, seg, seg_of_a, seg_of_b, seg_half0, i, a2, b2, t2x, t2y, xi2, ln2, period, True, scratch)
            grp_len[g] = (1.0 - beta) * grp_len[g] + beta * pt_weight[i] * l2
            grp_grad[g] = True
