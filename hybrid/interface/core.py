"""The interface: one module that couples every pair of bodies, whatever their model.

It owns the global boundary arrays (positions, velocities, forces of all boundary points of
all components), the neighbour (candidate) lists and the contact history.  Components fill
positions and velocities and receive forces; the interface never looks inside a body.

Rebuild rule: candidates are all (point, segment) pairs closer than ``skin``.  The list is
rebuilt as soon as any boundary point has moved more than ``skin / 2 * rebuild_fraction``
since the last build; two points then approach each other by less than ``skin``, so no pair
outside the list can come into contact before the next rebuild.  The step size is capped so
that no point moves more than ``skin / 4`` in one step.

With ``[run] motion_frame = "centred"`` the displacements and speeds of that rule are
measured from one common translation of all points (the centre of their range, `moved`,
`speed_bound`): two points approach each other by at most twice the largest distance from
any common translation, so the rule holds as written, and a scene that slides as a whole
(a workpiece over a still base) rebuilds up to half as often.
"""

import numpy as np

from ..case.load import MOTION_FRAMES
from ..geometry import min_image
from ..kernels.bonds import bond_forces, bond_forces_parallel
from ..kernels.contact_forces import mohr_coulomb_forces
from ..kernels.contact_geometry import (CLOSEST, CONTACT, CORNER_COS, PROJECTING, candidate_groups, group_geometry,
                                        group_geometry_parallel)
from ..kernels.detection import (build_candidates, build_candidates_parallel, max_centred_displacement,
                                 max_centred_speed, max_displacement)
from ..laws.czm import HIST_BROKEN, HIST_D, czm_law_params, czm_new_history
from ..laws.mohr_coulomb import MC_HIST_E_T, MC_HIST_LEN, MC_HIST_PEN, mc_law_params, mc_new_history

__all__ = ["Interface"]


class Interface:
    """Global boundary view and contact laws between groups.

    Everything set up once is computed here, from the components' initial states (the
    skin, the body ranks, the sharp corners, the segments' reference half-lengths, the
    laws' parameter arrays); the interface is not written after construction: what a step
    changes, scratch included, lives in the state dict of ``init_state``.

    Parameters
    ----------
    components : list of Component
    comp_states : list of dict, the components' initial states (``Component.init_state``)
    body_group : (n_bodies,) int64, group id of each body
    group_names : list of str
    contacts : list of normalised ``[[contacts]]`` dicts
    period : float or None
    threads : int, ``[run] threads`` (above 1 the threaded kernels, with the serial bits)
    motion_frame : "lab" or "centred", ``[run] motion_frame``: where the rebuild rule and
        the step's motion cap measure displacements and speeds from (module docstring)
    """

    REBUILD_FRACTION = 0.9
    # the detection's binning length over the median boundary segment (benchmarks/bench_detection.py)
    PIECE_FACTOR = 2.0

    def __init__(self, components, comp_states, body_group, group_names, contacts, period, threads=1,
                 motion_frame="lab"):
        self.period = float(period) if period else 0.0
        if motion_frame not in MOTION_FRAMES:
            raise ValueError(f"motion_frame must be one of {MOTION_FRAMES}, not {motion_frame!r}")
        self.motion_frame = motion_frame
        # [run] threads > 1: the bonds' laws in parallel (the serial kernel's bits)
        self._bond_kernel = bond_forces_parallel if int(threads) > 1 else bond_forces
        # and the detection's points (the same candidates)
        self._detect = build_candidates_parallel if int(threads) > 1 else build_candidates
        # and the groups' contact geometry (the serial kernel's bits)
        self._geometry = group_geometry_parallel if int(threads) > 1 else group_geometry
        self.group_names = list(group_names)
        self.components = components
        offs = [0]
        for c in components:
            if c.point_offset != offs[-1]:  # the scene builds each component at its offset
                raise ValueError(f"component {c.kind!r} was built at point offset {c.point_offset}, "
                                 f"its points start at {offs[-1]}")
            offs.append(offs[-1] + c.n_boundary)
        self.offsets = offs
        n = offs[-1]
        self.n_points = n
        cat = (lambda arrs, dt, shape: np.concatenate(arrs).astype(dt) if arrs else np.zeros(shape, dt))
        self.pt_body = cat([c.boundary_body for c in components], np.int64, 0)
        self.seg = cat([c.boundary_segments + c.point_offset for c in components], np.int64, (0, 2)).reshape(-1, 2)
        self.pt_inv_mass = cat([c.boundary_inv_mass for c in components], float, 0)
        self.pt_rigid = cat([c.boundary_rigid for c in components], bool, 0)
        self.pt_weight = cat([c.boundary_weight if c.boundary_weight is not None
                              else np.ones(c.n_boundary) for c in components], float, 0)
        self.body_group = np.asarray(body_group, np.int64)
        self.pt_group = self.body_group[self.pt_body] if n else np.zeros(0, np.int64)
        nbod = len(self.body_group)
        self.body_mass = np.zeros(nbod)
        for c in components:
            self.body_mass[c.body_index] = c.body_mass
        self.seg_of_a = np.full(n, -1, np.int64)
        self.seg_of_b = np.full(n, -1, np.int64)
        self.seg_of_a[self.seg[:, 0]] = np.arange(len(self.seg))
        self.seg_of_b[self.seg[:, 1]] = np.arange(len(self.seg))

        # laws: every contact entry gives one Mohr-Coulomb law (czm: its after-break law)
        g = len(group_names)
        gid = {name: k for k, name in enumerate(group_names)}
        self.pair_law = np.full((max(g, 1), max(g, 1)), -1, np.int64)
        for j, ct in enumerate(contacts):
            a, b = (gid[x] for x in ct["between"])
            self.pair_law[a, b] = self.pair_law[b, a] = j
        mc = mc_law_params(contacts)
        self.law_kn = mc["k_n"]
        self.law_kt = mc["k_t"]
        self.law_mu = mc["mu"]
        self.law_zeta = mc["damping"]
        self.max_zeta = float(self.law_zeta.max()) if len(contacts) else 0.0
        czm = czm_law_params(contacts)
        self.law_is_czm = czm["is_czm"]
        self.czm_laws = [int(j) for j in np.flatnonzero(self.law_is_czm)]
        self.czm_k0 = czm["k0"]
        self.czm_p_lim = czm["p_lim"]
        self.czm_delta_res = czm["delta_res"]
        self.czm_p_res = czm["p_res"]
        self.czm_dD_f = czm["dD_f"]
        self.czm_p_f = czm["p_f"]
        self.czm_magnitude = czm["magnitude"]
        self.czm_bond_gap = czm["bond_gap"]
        self.has_bonds = bool(self.czm_laws)
        self.active = bool(len(contacts)) and n > 0
        self._setup_geometry(self.boundary_positions(comp_states) if self.active else None)

    # ------------------------------------------------------------------------------
    def init_state(self, comp_states):
        """Interface arrays; a scene without contact laws allocates none."""
        if not self.active:
            return {"grp_pt": np.zeros(0, np.int64), "n_rebuilds": np.zeros(1, np.int64)}
        n = self.n_points
        st = {
            "x": np.zeros((n, 2)),
            "v": np.zeros((n, 2)),
            "f": np.zeros((n, 2)),
            "x_ref": np.zeros((n, 2)),
            "energy": np.zeros(3),  # stored, friction, damping
            "diss": np.zeros(2),    # accumulated friction, damping dissipation
            "n_rebuilds": np.zeros(1, np.int64),
            "pt_active": np.ones(n, bool),
            # scratch of the Mohr-Coulomb kernel: contact length per body (zeros between steps)
            "body_contact_len": np.zeros(len(self.body_group)),
        }
        self.gather_kinematics(st, comp_states)
        self.rebuild(st)
        if self.has_bonds:
            self._create_bonds(st)
            self._map_bonds(st)
        return st

    def _create_bonds(self, st):
        """Bonds at t = 0: point-segment pairs of CZM groups closer than bond_gap."""
        g = len(st["grp_pt"])
        seg_ = np.full(g, -1, np.int64)
        xi = np.zeros(g); gap = np.zeros(g); ln = np.zeros(g); nrm = np.zeros((g, 2))
        if g:
            self._geometry(st["x"], self.seg, self.seg_of_a, self.seg_of_b, self.pt_weight, self.seg_half0, st["grp_start"], st["grp_pt"],
                           st["cand_seg"], self.period, PROJECTING, seg_, xi, gap, ln, nrm,
                           np.zeros(g, bool), np.zeros(g, bool))
        ok = seg_ >= 0
        law = np.full(g, -1, np.int64)
        law[ok] = self.pair_law[self.pt_group[st["grp_pt"][ok]], self.pt_group[self.seg[seg_[ok], 0]]]
        is_czm = np.zeros(g, bool)
        is_czm[ok] = self.law_is_czm[law[ok]]
        bonded = is_czm & (np.abs(gap) <= np.where(is_czm, self.czm_bond_gap[np.maximum(law, 0)], -1.0))
        # one bond per node of the node side: the law applied once along a bonded face
        node_side = self.body_rank[self.pt_body[st["grp_pt"]]] < self.body_rank[st["grp_body"]]
        guard = bonded & ~node_side & self.pt_corner[st["grp_pt"]]
        bonded &= node_side
        m = int(bonded.sum())
        st.update({
            "bond_pt": st["grp_pt"][bonded].copy(), "bond_seg": seg_[bonded].copy(),
            "bond_body": st["grp_body"][bonded].copy(), "bond_law": law[bonded].copy(),
            "bond_gap0": gap[bonded].copy(), "bond_xi0": xi[bonded].copy(),
            "bond_hist": czm_new_history(m), "bond_pn": np.zeros(m), "bond_ptan": np.zeros(m),
            "bond_len": ln[bonded].copy(), "bond_energy": np.zeros(1), "bond_diss": np.zeros(1),
        })
        nbod = len(self.body_group)
        st["bond_key"] = st["bond_pt"] * nbod + st["bond_body"]
        self._create_guards(st, st["grp_pt"][guard], st["grp_body"][guard])

    def _create_guards(self, st, corner_pt, corner_body):
        """Corner guards: a sharp corner of the far side at a bonded interface.

        The contact also tests the far side's sharp corners (the third grain's corner at a
        triple junction, a face end); at a bonded face such a corner sits at zero gap, and
        left to Mohr-Coulomb it chatters between segments of two grains, creating energy
        from round-off (docs/physics.md section 5).  Its contact is held off while the bond
        of the face nearest to it (same two bodies, node on the other one) is intact: the
        corner follows the interface it sits on, and carries nothing itself.
        """
        nbod = len(self.body_group)
        x = st["x"]
        pair = self.pt_body[st["bond_pt"]] * nbod + st["bond_body"]
        order = np.argsort(pair, kind="stable")
        sp = pair[order]
        want = corner_body * nbod + self.pt_body[corner_pt]  # the face's bonds: node on the other body
        lo = np.searchsorted(sp, want, side="left")
        hi = np.searchsorted(sp, want, side="right")
        guardian = np.full(len(corner_pt), -1, np.int64)
        for k in np.flatnonzero(hi > lo):  # set-up only: a few corners per junction
            cand = order[lo[k]:hi[k]]
            d = x[st["bond_pt"][cand]] - x[corner_pt[k]]
            d[:, 0] = min_image(d[:, 0], self.period)
            guardian[k] = cand[np.argmin(np.einsum("ij,ij->i", d, d))]
        keep = guardian >= 0
        st["guard_key"] = (corner_pt * nbod + corner_body)[keep]
        st["guard_bond"] = guardian[keep]

    def _map_bonds(self, st):
        """Groups carried by an intact bond skip the Mohr-Coulomb law (after each rebuild)."""
        key = st["grp_key"]
        for name in ("bond", "guard"):
            keys = st.get(f"{name}_key", np.zeros(0, np.int64))
            if not len(st["grp_pt"]):
                st[f"{name}_group"] = np.full(len(keys), -1, np.int64)
                continue
            pos = np.minimum(np.searchsorted(key, keys), len(key) - 1)
            st[f"{name}_group"] = np.where(key[pos] == keys, pos, -1)
        self._update_skip(st)

    def _update_skip(self, st):
        bg = st["bond_group"]
        ok = bg >= 0
        st["grp_skip"][bg[ok]] = st["bond_hist"][ok, HIST_BROKEN] == 0.0
        if "guard_group" in st:
            gg = st["guard_group"]
            ok = gg >= 0
            st["grp_skip"][gg[ok]] = st["bond_hist"][st["guard_bond"][ok], HIST_BROKEN] == 0.0

    def deactivate_bodies(self, st, bodies):
        """Take bodies (global indices) out of the contact detection, from now on.

        Returns the stored normal energy (µJ/m) of the contacts they leave, for the ledger's
        ``removed``; their tangential springs are released as friction by the rebuild, as
        for any pair leaving the lists.  The stored contact energy of the last step drops
        by both, so the ledger stays closed until the next step recomputes it.
        """
        gone = np.isin(self.pt_body, bodies)
        e_n = e_t = 0.0
        if "grp_hist" in st and len(st["grp_pt"]):
            mine = gone[st["grp_pt"]] | np.isin(st["grp_body"], bodies)
            h = st["grp_hist"][mine]
            law = self.pair_law[self.pt_group[st["grp_pt"][mine]], self.body_group[st["grp_body"][mine]]]
            e_n = float(np.sum(0.5 * self.law_kn[law] * h[:, MC_HIST_PEN] ** 2 * h[:, MC_HIST_LEN]))
            e_t = float(np.sum(h[:, MC_HIST_E_T]))
        st["pt_active"][gone] = False
        self.rebuild(st)
        if "energy" in st:
            st["energy"][0] -= e_n + e_t
        return e_n

    def bond_counts(self, st):
        """Per body: number of bonds and of broken bonds (a bond counts for both its bodies)."""
        nbod = len(self.body_group)
        if "bond_pt" not in st:
            return np.zeros(nbod, np.int64), np.zeros(nbod, np.int64)
        bodies = np.concatenate([self.pt_body[st["bond_pt"]], st["bond_body"]])
        broken = np.tile(st["bond_hist"][:, HIST_BROKEN] > 0, 2)
        return (np.bincount(bodies, minlength=nbod),
                np.bincount(bodies, weights=broken, minlength=nbod).astype(np.int64))

    def point_damage(self, st):
        """(n_points,) float: the damage D of the bond of each bonded boundary point (max), else 0."""
        d = np.zeros(self.n_points)
        if "bond_pt" in st and len(st["bond_pt"]):
            np.maximum.at(d, st["bond_pt"], st["bond_hist"][:, HIST_D])
            a = self.seg[st["bond_seg"]]
            np.maximum.at(d, a[:, 0], st["bond_hist"][:, HIST_D])
            np.maximum.at(d, a[:, 1], st["bond_hist"][:, HIST_D])
        return d

    def _setup_geometry(self, x):
        """Skin, body ranks, sharp corners, segment half-lengths and the cell cap, from the
        boundary positions ``x`` (n_points, 2) at t = 0 (None: no contact laws)."""
        n = self.n_points
        nbod = len(self.body_group)
        self.max_cells = 4 * (n + len(self.seg)) + 64
        if x is None or n == 0 or len(self.seg) == 0:
            self.skin = 0.0
            self.body_rank = np.arange(nbod, dtype=np.int64)
            self.pt_corner = np.zeros(n, bool)
            self.seg_half0 = np.zeros(len(self.seg))
            self.piece_len = 0.0
            return
        d = x[self.seg[:, 1]] - x[self.seg[:, 0]]
        d[:, 0] = min_image(d[:, 0], self.period)
        slen = np.linalg.norm(d, axis=1)
        self.seg_half0 = 0.5 * slen  # the contact tributary's reference lengths
        # the detection's binning length: longer segments are binned as pieces, so that the
        # few long edges of a graded mesh do not set the cells of every point
        self.piece_len = self.PIECE_FACTOR * float(np.median(slen))
        sb = self.pt_body[self.seg[:, 0]]
        cnt = np.bincount(sb, minlength=nbod).astype(float)
        perim = np.bincount(sb, weights=slen, minlength=nbod)
        mean_len = np.divide(perim, cnt, out=np.full(nbod, np.inf), where=cnt > 0)
        # one pass per body pair: the smaller body (then the finer boundary) is the node side,
        # so a whole face of the smaller body lies on the other and carries k_n d L exactly
        order = np.lexsort((np.arange(nbod), np.round(mean_len, 12), np.round(perim, 9)))
        self.body_rank = np.empty(nbod, np.int64)
        self.body_rank[order] = np.arange(nbod)
        # sharp convex corners (the boundary turns left by more than 30 degrees)
        prev = self.seg[self.seg_of_b, 0]
        nxt = self.seg[self.seg_of_a, 1]
        d1 = x - x[prev]
        d2 = x[nxt] - x
        d1[:, 0] = min_image(d1[:, 0], self.period)
        d2[:, 0] = min_image(d2[:, 0], self.period)
        cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
        dot = np.einsum("ij,ij->i", d1, d2)
        n1 = np.linalg.norm(d1, axis=1)
        n2 = np.linalg.norm(d2, axis=1)
        self.pt_corner = (cross > 0) & (dot < CORNER_COS * n1 * n2) & (self.seg_of_a >= 0) & (self.seg_of_b >= 0)
        self.skin = 0.5 * float(mean_len[np.isfinite(mean_len)].min())
        if self.has_bonds:  # every bonded pair must be a candidate at t = 0
            self.skin = max(self.skin, 1.5 * float(self.czm_bond_gap.max()))

    # ------------------------------------------------------------------------------
    def boundary_positions(self, comp_states):
        """(n_points, 2) positions of all boundary points (for figures, set-up checks)."""
        x = np.zeros((self.n_points, 2))
        v = np.zeros((self.n_points, 2))
        for c, cs in zip(self.components, comp_states):
            sl = slice(c.point_offset, c.point_offset + c.n_boundary)
            c.boundary_kinematics(cs, x[sl], v[sl])
        return x

    def gather_kinematics(self, st, comp_states):
        for c, cs in zip(self.components, comp_states):
            sl = slice(c.point_offset, c.point_offset + c.n_boundary)
            c.boundary_kinematics(cs, st["x"][sl], st["v"][sl])

    def scatter_forces(self, st, comp_states):
        for c, cs in zip(self.components, comp_states):
            sl = slice(c.point_offset, c.point_offset + c.n_boundary)
            c.add_boundary_forces(cs, st["f"][sl])

    def moved(self, x, x0):
        """Half the most that two boundary points can have approached each other between
        positions ``x0`` and ``x`` (µm): the largest displacement, or with ``motion_frame =
        "centred"`` the largest distance of a displacement from the common translation."""
        if self.motion_frame == "centred":
            return max_centred_displacement(x, x0, self.period)
        return max_displacement(x, x0, self.period)

    def speed_bound(self, v):
        """Half the most at which two boundary points of velocities ``v`` (n, 2) approach each
        other (µm/µs): the largest speed, or the largest distance from the common velocity."""
        if not len(v):
            return 0.0
        if self.motion_frame == "centred":
            return float(max_centred_speed(v))
        return float(np.sqrt(np.max(np.einsum("ij,ij->i", v, v))))

    def needs_rebuild(self, st):
        if not self.active:
            return False
        return 2.0 * self.moved(st["x"], st["x_ref"]) > self.REBUILD_FRACTION * self.skin

    def detection_reach(self, st):
        """(depth per point, minimum cell) of a candidate search at the state's positions: a
        point in contact keeps its reach however deep it has gone (a contact in progress is
        never dropped by a rebuild), and the cell covers the deepest reach plus half the
        longest piece (`Interface.piece_len`; the longest segment when nothing is cut)."""
        x = st["x"]
        d = x[self.seg[:, 1]] - x[self.seg[:, 0]]
        d[:, 0] = min_image(d[:, 0], self.period)
        lmax = float(np.sqrt(np.max(np.einsum("ij,ij->i", d, d))))
        depth = np.zeros(len(x))
        if "grp_hist" in st and len(st["grp_hist"]):
            np.maximum.at(depth, st["grp_pt"], st["grp_hist"][:, MC_HIST_PEN])
        half = 0.5 * (min(lmax, self.piece_len) if self.piece_len > 0.0 else lmax)
        return depth, (self.skin + float(depth.max(initial=0.0)) + half) * 1.000001

    def rebuild(self, st):
        """New candidate lists; contact history carried over by (point, body) key."""
        if not self.active:
            st["grp_pt"] = np.zeros(0, np.int64)
            return
        cnt = np.zeros(1, np.int64)
        x = st["x"]
        if not np.isfinite(x).all():
            # a state stepped past the guard (a scene stepped by hand): say so, rather than
            # fail in the cell lists
            from ..guard import InstabilityError

            k = int(np.flatnonzero(~np.isfinite(x).all(axis=1))[0])
            raise InstabilityError(f"non-finite boundary positions at a neighbour-list rebuild (first: "
                                   f"point {k - int(np.flatnonzero(self.pt_body == self.pt_body[k])[0])} of "
                                   f"body {int(self.pt_body[k])}): the state has blown up; `hybrid run` "
                                   "and `hybrid.run` stop at the step that made it (`hybrid.guard.check_step`)")
        depth, cell = self.detection_reach(st)
        cand_pt, cand_seg = self._detect(x, self.seg, self.pt_body, self.pt_group, st["pt_active"],
                                         self.pt_corner, self.body_rank, self.pair_law, self.period, self.skin,
                                         cell, self.max_cells, cnt, depth, self.piece_len)
        ng = np.zeros(1, np.int64)
        start, gpt, gbody = candidate_groups(cand_pt, cand_seg, self.seg, self.pt_body, ng)
        nbod = len(self.body_group)
        new_key = gpt * nbod + gbody
        slip = np.zeros(len(gpt))
        hist = mc_new_history(len(gpt))
        if "grp_key" in st and len(st["grp_key"]):
            old_key = st["grp_key"]
            pos = np.searchsorted(old_key, new_key)
            pos = np.minimum(pos, len(old_key) - 1)
            hit = old_key[pos] == new_key
            slip[hit] = st["grp_slip"][pos[hit]]
            hist[hit] = st["grp_hist"][pos[hit]]
            # a pair that leaves the list while in contact releases its tangential spring
            lost = np.ones(len(old_key), bool)
            lost[pos[hit]] = False
            st["diss"][0] += float(st["grp_hist"][lost, MC_HIST_E_T].sum())
        g = len(gpt)
        st.update({
            "cand_seg": cand_seg, "grp_start": start, "grp_pt": gpt, "grp_body": gbody,
            "grp_key": new_key, "grp_skip": np.zeros(g, bool), "grp_slip": slip, "grp_hist": hist,
            "grp_seg": np.full(g, -1, np.int64), "grp_xi": np.zeros(g), "grp_gap": np.zeros(g),
            "grp_len": np.zeros(g), "grp_n": np.zeros((g, 2)), "grp_vtx": np.zeros(g, bool),
            "grp_grad": np.zeros(g, bool),
            "grp_fn": np.zeros(g), "grp_ft": np.zeros(g),
        })
        st["x_ref"][:] = x
        st["n_rebuilds"][0] += 1
        if "bond_key" in st:
            self._map_bonds(st)

    def contact_forces(self, st, dt):
        """Contact forces of this step into ``st["f"]`` (zeroed first): the bonds' CZM, then
        Mohr-Coulomb on the candidate groups; their energies into ``st``."""
        st["f"][:] = 0.0
        if "bond_pt" in st and len(st["bond_pt"]):
            eb = np.zeros(2)
            self._bond_kernel(st["x"], self.seg, self.period, st["bond_pt"],
                        st["bond_seg"], st["bond_law"], st["bond_gap0"], st["bond_xi0"], self.czm_k0,
                        self.czm_p_lim, self.czm_delta_res, self.czm_p_res, self.czm_dD_f, self.czm_p_f,
                        self.czm_magnitude, st["bond_hist"], st["bond_pn"], st["bond_ptan"], st["bond_len"],
                        st["f"], eb)
            st["bond_energy"][0] = eb[0]
            st["bond_diss"][0] += eb[1]
            self._update_skip(st)  # a bond broken now hands its pair to Mohr-Coulomb this step
        if not self.active or len(st["grp_pt"]) == 0:
            st["energy"][0] = 0.0
            return
        self._geometry(st["x"], self.seg, self.seg_of_a, self.seg_of_b, self.pt_weight, self.seg_half0, st["grp_start"], st["grp_pt"],
                       st["cand_seg"], self.period, CONTACT, st["grp_seg"], st["grp_xi"], st["grp_gap"],
                       st["grp_len"], st["grp_n"], st["grp_vtx"], st["grp_grad"])
        e = np.zeros(3)
        mohr_coulomb_forces(dt, st["x"], st["v"], self.seg, self.seg_of_a, self.seg_of_b, self.seg_half0,
                            self.pt_weight, self.period, self.pt_body, self.pt_group, self.pt_rigid,
                            self.pt_inv_mass, self.body_mass, st["grp_pt"], st["grp_body"], st["grp_skip"],
                            self.pair_law, self.law_kn, self.law_kt, self.law_mu, self.law_zeta,
                            st["grp_seg"], st["grp_xi"], st["grp_gap"], st["grp_len"], st["grp_n"], st["grp_vtx"],
                            st["grp_grad"], st["body_contact_len"],
                            st["grp_slip"], st["grp_hist"], st["grp_fn"], st["grp_ft"], st["f"], e)
        st["energy"][0] = e[0]
        st["diss"][0] += e[1]
        st["diss"][1] += e[2]

    def active_contacts(self, st):
        """Active contacts of the last step: position (m, 2), normal and tangential force
        (N/m), bodies (m, 2) (point side, segment side)."""
        if not self.active or len(st.get("grp_pt", ())) == 0:
            return {"position": np.zeros((0, 2)), "normal_force": np.zeros(0),
                    "tangential_force": np.zeros(0), "bodies": np.zeros((0, 2), np.int64)}
        m = st["grp_fn"] != 0.0
        gpt = st["grp_pt"][m]
        return {"position": st["x"][gpt].copy(), "normal_force": st["grp_fn"][m].copy(),
                "tangential_force": st["grp_ft"][m].copy(),
                "bodies": np.column_stack([self.pt_body[gpt], st["grp_body"][m]])}

    # ------------------------------------------------------------------------------
    def contact_records(self, st):
        """Every candidate group as a potential contact spring, for the time-step estimate.

        Returns a dict: ``count``; ``a_point, a_body, b_body, b_point0, b_point1`` (int64);
        ``xi``; ``a_x, x_c, normal`` (count, 2); ``k_n, k_t`` (N/m/µm: law stiffness times the
        point's tributary length); ``a_w, b_w`` translational inverse masses of the two sides;
        ``a_share, b_share`` the factor ``1 + sqrt(w_other / w_self)`` (1 where ``w_self`` is 0)
        by which each side takes the pair's stiffness, so that the sum of the two sides' bounds
        bounds the coupled stiffness (exact for a body on a fixed one and for equal bodies);
        ``law`` the index of each record's contact law (its ``[[contacts]]`` entry); ``gap``
        (µm) the signed distance of the point to its closest candidate segment (< 0 inside);
        ``skip`` the records held by an intact bond; ``closed`` those in contact at the last
        force evaluation (its depth, or its penetration history, > 0: at a reflex vertex a
        point in contact may lie on the outer side of its closest segment's line).
        """
        gpt = st.get("grp_pt", np.zeros(0, np.int64))
        g = len(gpt)
        rec = {"count": g}
        if g == 0:
            return rec
        seg_ = np.full(g, -1, np.int64)
        xi = np.zeros(g); gap = np.zeros(g); ln = np.zeros(g); nrm = np.zeros((g, 2))
        self._geometry(st["x"], self.seg, self.seg_of_a, self.seg_of_b, self.pt_weight, self.seg_half0, st["grp_start"], gpt,
                       st["cand_seg"], self.period, CLOSEST, seg_, xi, gap, ln, nrm, np.zeros(g, bool),
                       np.zeros(g, bool))
        x = st["x"]
        trib = ln  # projected tributary, as the force uses it
        a0 = self.seg[seg_, 0]
        a1 = self.seg[seg_, 1]
        xc = np.clip(xi, 0.0, 1.0)
        dseg = x[a1] - x[a0]
        dseg[:, 0] = min_image(dseg[:, 0], self.period)
        law = self.pair_law[self.pt_group[gpt], self.pt_group[a0]]
        aw = self.pt_inv_mass[gpt]
        wb = (1 - xc) * self.pt_inv_mass[a0] + xc * self.pt_inv_mass[a1]
        rec.update({
            "a_point": gpt, "a_body": self.pt_body[gpt], "b_body": st["grp_body"],
            "b_point0": a0, "b_point1": a1, "xi": xc, "a_x": x[gpt].copy(),
            "x_c": x[a0] + xc[:, None] * dseg, "normal": nrm,
            # a frictionless law has no tangential spring
            "k_n": self.law_kn[law] * trib,
            "k_t": np.where((self.law_mu[law] > 0) | self.law_is_czm[law], self.law_kt[law], 0.0) * trib,
            "a_w": aw, "b_w": wb, "law": law,
            "a_share": _share(aw, wb), "b_share": _share(wb, aw), "gap": gap,
            "skip": st["grp_skip"].copy() if "grp_skip" in st else np.zeros(g, bool),
            "closed": (st["grp_hist"][:, MC_HIST_PEN] > 0.0) | (st["grp_gap"] < 0.0)
            if "grp_hist" in st else np.zeros(g, bool),
        })
        return rec


def _share(w_self, w_other):
    """``1 + sqrt(w_other / w_self)``, 1 where ``w_self`` is 0: the share of a contact pair's
    stiffness that the time-step estimate gives the side of inverse mass ``w_self``."""
    return 1.0 + np.sqrt(np.divide(w_other, w_self, out=np.zeros_like(w_self), where=w_self > 0))

