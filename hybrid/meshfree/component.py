"""`MeshfreeComponent`: all meshfree (MLS, total Lagrangian) grains of a scene, flat arrays."""

import numpy as np
from skfem.models.elasticity import lame_parameters

from hybrid.component import Component, body_table
from hybrid.errors import CaseError
from hybrid.geometry import shape_polygon
from hybrid.kernels.mls_force import (
    mls_drift,
    mls_elastic_energy,
    mls_gather,
    mls_gather_parallel,
    mls_gravity_damping_forces,
    mls_imposed_reactions,
    mls_internal_forces,
    mls_internal_forces_parallel,
    mls_internal_forces_tangent,
    mls_internal_forces_tangent_parallel,
    mls_tangent_change,
    mls_kick,
    mls_kick_parallel,
    mls_pressure,
    mls_drift_free_parallel,
    mls_drift_imposed,
    mls_scatter,
)
from hybrid.kernels.tables import table_value
from hybrid.meshfree.grain import grain_tables
from hybrid.meshfree.loads import compile_loads
from hybrid.units import acceleration_to_internal, density_to_internal

__all__ = ["MeshfreeComponent"]

_MODELS = {"neo-hookean": 0, "linear-elastic": 1}


def _cache_key(shape, spacing, options, period):
    """Key of a grain's tables up to a translation (identical grains share set-up work)."""
    if period is not None:
        return None
    v = shape_polygon(shape)
    rel = np.round((v - v[0]) / spacing, 9)
    return (rel.tobytes(), float(spacing), tuple(sorted(options.items()))), v[0]


def _coarsening_hint(opts):
    """More words for a table that cannot be built from a coarsened interior."""
    if opts["coarsening"] <= 1.0:
        return ""
    return (f" (with coarsening = {opts['coarsening']:g} the nearest neighbours of a contour node lie "
            f"along the contour, so {opts['support_nodes']} support nodes may not surround it: "
            "support_nodes = 12 builds the wear cells' grains at coarsening 2 to 4)")


class MeshfreeComponent(Component):
    """All meshfree grains of a scene (the body protocol of docs/architecture.md).

    Build with `MeshfreeComponent.build`. Model arrays (frozen after build) are attributes;
    everything a step changes lives in the dict returned by `init_state`:
    ``node_u`` (n, 2) µm displacement parameters, ``node_v`` (n, 2) m/s, ``node_f`` (n, 2)
    N/m, ``time`` (1,) µs, ``load_reaction`` (n_loads, 2) N/m, ``imposed`` (n, 2) bool (the
    DOFs whose velocity is imposed: loads, frozen grains), ``body_ejected`` (n_bodies,) bool
    (set by `deactivate`).

    Node positions are ``node_X + node_u``; MLS does not interpolate, so the true position
    of a material point (boundary points included) is ``X + sum_j phi_j(X) u_j``.
    """

    kind = "meshfree"
    deformable = True

    @classmethod
    def build(cls, case_run, materials, bodies, loads, base_dir=".", *, threads=1, point_offset=0):
        """Build the component from the normalised case tables of
        :func:`hybrid.case.load_case` (read as they are: every default filled, every value
        checked there).

        Parameters
        ----------
        case_run : dict
            ``periodic_x`` (float or None, µm), ``gravity`` ([gx, gy] m/s^2).
        materials : dict
            name -> {"model", "E", "nu", "density", "damping"}.
        bodies : list of (int, dict)
            (global body index, body table) of the meshfree bodies.
        loads : list of (int, dict)
            (load index, load table) of the loads on these bodies.
        base_dir : str
            Unused (meshfree bodies read no files).
        threads : int
            Above 1 (and with more than one grain) the threaded kernels: internal forces by
            body, gather, kick and drift by row, each with the serial kernel's bits (the
            scatter stays serial).  1.83x on the paper's 959 grains with 2 idle cores, but
            many times slower when the other core is busy (numba's pool then waits for it).
        point_offset : int
            Where its boundary points start in the scene's global arrays.
        """
        self = cls()
        self.point_offset = int(point_offset)
        self.parallel = int(threads) > 1 and len(bodies) > 1
        self._gram_eig = None  # gram_eigenvalue(), on first use
        self.period = case_run["periodic_x"]
        g = case_run["gravity"]
        self.gravity = np.array([acceleration_to_internal(g[0]), acceleration_to_internal(g[1])])
        self.loads = [ld for _, ld in loads]
        self.body_index = np.array([i for i, _ in bodies], dtype=np.int64)
        self.body_names = [b["name"] for _, b in bodies]
        self.body_groups = [b["group"] for _, b in bodies]
        nb = len(bodies)
        self.body_model = np.zeros(nb, dtype=np.int64)
        self.body_lam = np.zeros(nb)
        self.body_mu = np.zeros(nb)
        self.body_rho = np.zeros(nb)
        self.body_damp = np.zeros(nb)
        self.body_periodic = np.zeros(nb, dtype=bool)
        self.vc_error = np.zeros((nb, 2))  # integration-consistency error before / after, µm
        parts, cache, use32, body_info, vel = [], {}, True, {}, []
        for k, (gi, body) in enumerate(bodies):
            table = body_table(gi, body)
            opts = body["options"]
            use32 &= opts["table_dtype"] == "float32"
            mat = materials[body["material"]]
            self.body_model[k] = _MODELS[mat["model"]]
            # plane strain: the 3D Lamé constants (MPa)
            self.body_lam[k], self.body_mu[k] = lame_parameters(mat["E"], mat["nu"])
            self.body_rho[k] = density_to_internal(mat["density"])
            self.body_damp[k] = mat["damping"]
            h = body["node_spacing"]
            verts = shape_polygon(body["shape"])
            lo, hi = verts.min(axis=0), verts.max(axis=0)
            per = None
            if self.period is not None and abs((hi[0] - lo[0]) - self.period) < 1e-9 * self.period:
                per = self.period
                self.body_periodic[k] = True
            key = _cache_key(body["shape"], h, opts, per)
            try:
                if key is not None and key[0] in cache:
                    t, origin = cache[key[0]]
                    shift = key[1] - origin
                    t = dict(t, nodes=t["nodes"] + shift, b_x=t["b_x"] + shift, gp_x=t["gp_x"] + shift)
                else:
                    t = grain_tables(body["shape"], h, opts, per)
                    if key is not None:
                        cache[key[0]] = (t, key[1])
            except ValueError as exc:  # a singular MLS moment, ...: known once the tables are built
                raise CaseError(f"cannot build the meshfree tables: {exc}{_coarsening_hint(opts)}", table=table,
                                key="node_spacing", value=h) from None
            if (t["area"] <= 0).any():  # the nodes' areas come from the tables built here
                raise CaseError(f"a node gets no mass (raise support_nodes){_coarsening_hint(opts)}", table=table,
                                key="node_spacing", value=h)
            self.vc_error[k] = t["vc_before"], t["vc_after"]
            parts.append(t)
            body_info[body["name"]] = (k, h, lo, hi)
            vel.append(np.asarray(body["velocity"], dtype=np.float64))
        self._concatenate(parts, use32)
        self.body_velocity = np.array(vel).reshape(-1, 2)
        self.node_mass = np.repeat(self.body_rho, np.diff(self.body_node)) * self.node_area
        floor = np.array([b["options"]["min_node_mass"] for _, b in bodies], dtype=np.float64)
        #: (n_bodies, 2): relative change of each grain's polar moment of inertia about its
        #: centre of mass, and the fraction of its mass moved, by ``min_node_mass``
        self.mass_redistribution = np.zeros((nb, 2))
        if floor.any():
            from hybrid.meshfree.mass import FloorError, raise_light_nodes

            try:
                self.mass_redistribution[:] = raise_light_nodes(self.node_mass, self.node_X, self.body_node, floor)
            except FloorError as exc:
                k = exc.grain
                raise CaseError(str(exc), table=body_table(*bodies[k]), key="options.min_node_mass",
                                value=float(floor[k])) from None
        self.node_inv_mass = 1.0 / self.node_mass
        self.node_damping = np.repeat(self.body_damp, np.diff(self.body_node))
        sq = np.bincount(self.b_owner, self.b_phi**2 / self.node_mass[self.b_nbr], self._n_bnd)
        self.boundary_inv_mass = sq
        self.load = compile_loads(loads, body_info, self.node_X, self.body_node, self.b_x, self.body_bnd, self._seg_global, self._seg_body)
        #: (n, 2) bool: DOFs whose velocity a load imposes (the state's ``imposed`` starts so)
        self.imposed = ~self.load["free"]
        self.boundary_rigid = np.zeros(self._n_bnd, dtype=bool)
        return self

    def _concatenate(self, parts, use32):
        """Flat arrays over all grains (global node numbering)."""
        n_nodes = np.array([len(p["nodes"]) for p in parts], dtype=np.int64)
        n_gp = np.array([len(p["gp_w"]) for p in parts], dtype=np.int64)
        n_b = np.array([len(p["b_x"]) for p in parts], dtype=np.int64)
        self.body_node = np.concatenate([[0], np.cumsum(n_nodes)]).astype(np.int64)
        self.body_gp = np.concatenate([[0], np.cumsum(n_gp)]).astype(np.int64)
        self.body_bnd = np.concatenate([[0], np.cumsum(n_b)]).astype(np.int64)
        cat = lambda key: np.concatenate([p[key] for p in parts]) if parts else np.zeros(0)  # noqa: E731
        self.n_nodes = int(self.body_node[-1])
        self.node_X = np.ascontiguousarray(cat("nodes").reshape(-1, 2))
        self.node_area = cat("area")
        self.gp_w = cat("gp_w")
        self.gp_x = cat("gp_x").reshape(-1, 2)
        nnz = [len(p["gp_nbr"]) for p in parts]
        self.gp_ptr = np.concatenate([[0], np.cumsum(np.concatenate([np.diff(p["gp_ptr"]) for p in parts]) if parts else [])]).astype(np.int64)
        nbr = np.concatenate([p["gp_nbr"] + o for p, o in zip(parts, self.body_node[:-1])]) if parts else np.zeros(0, np.int64)
        # 32-bit neighbour indices (4 bytes less per table entry, measured ~5 % faster)
        self.gp_nbr = nbr.astype(np.uint32 if self.n_nodes < 2**32 else np.int64)
        self.gp_dphi = np.ascontiguousarray(cat("gp_dphi").reshape(-1, 2).astype(np.float32 if use32 else np.float64))
        self.gp_dphi64 = None if not use32 else cat("gp_dphi").reshape(-1, 2)
        self._n_bnd = int(self.body_bnd[-1])
        self.b_x = np.ascontiguousarray(cat("b_x").reshape(-1, 2))
        self.b_ptr = np.concatenate([[0], np.cumsum(np.concatenate([np.diff(p["b_ptr"]) for p in parts]) if parts else [])]).astype(np.int64)
        self.b_nbr = np.concatenate([p["b_nbr"] + o for p, o in zip(parts, self.body_node[:-1])]).astype(np.int64) if parts else np.zeros(0, np.int64)
        self.b_phi = cat("b_phi")
        # output tables (not used by the step): phi at the nodes and at the Gauss points
        self.n_ptr = np.concatenate([[0], np.cumsum(np.concatenate([np.diff(p["n_ptr"]) for p in parts]) if parts else [])]).astype(np.int64)
        self.n_nbr = np.concatenate([p["n_nbr"] + o for p, o in zip(parts, self.body_node[:-1])]).astype(np.int64) if parts else np.zeros(0, np.int64)
        self.n_phi = cat("n_phi")
        self.gp_phi = cat("gp_phi")
        # node under each boundary point (output: the interface's point damage onto nodes)
        self.boundary_node = np.concatenate([p["b_node"] + o for p, o in zip(parts, self.body_node[:-1])]).astype(np.int64) if parts else np.zeros(0, np.int64)
        # background triangles in global node numbering (output: the cells of result files)
        self.cell_tri = np.concatenate([p["tri"] + o for p, o in zip(parts, self.body_node[:-1])]).astype(np.int64) if parts else np.zeros((0, 3), np.int64)
        self.b_owner = np.repeat(np.arange(self._n_bnd), np.diff(self.b_ptr))
        self.boundary_body_local = np.repeat(np.arange(len(parts)), n_b)
        self.boundary_body = self.body_index[self.boundary_body_local] if len(parts) else np.zeros(0, np.int64)
        self.boundary_length = cat("b_length")
        segs = [p["segments"] + o for p, o in zip(parts, self.body_bnd[:-1])]
        self.boundary_segments = np.ascontiguousarray(np.concatenate(segs).astype(np.int64)) if parts else np.zeros((0, 2), np.int64)
        self._seg_global = self.boundary_segments
        self._seg_body = self.boundary_body_local[self.boundary_segments[:, 0]]
        self._nnz = int(sum(nnz))
        self._zero_b = np.zeros_like(self.b_x)  # the velocity gather's base (read only)

    # ----------------------------------------------------------------- state and stepping
    def init_state(self):
        """Fresh state dict (see the class docstring)."""
        v = np.repeat(self.body_velocity, np.diff(self.body_node), axis=0).reshape(-1, 2)
        v = np.ascontiguousarray(v, dtype=np.float64)
        ld = self.load
        for i, c, tb in zip(ld["imp_node"], ld["imp_comp"], ld["imp_table"]):
            a, b = ld["tab_ptr"][tb], ld["tab_ptr"][tb + 1]
            v[i, c] = table_value(ld["tab_t"], ld["tab_v"], a, b, 0.0)[0]
        return {
            "node_u": np.zeros((self.n_nodes, 2)),
            "node_v": v,
            "node_f": np.zeros((self.n_nodes, 2)),
            "time": np.zeros(1),
            "load_reaction": np.zeros((len(self.loads), 2)),
            "imposed": self.imposed.copy(),  # grows when a grain is ejected (frozen)
            "body_ejected": np.zeros(len(self.body_index), dtype=bool),  # node output's `active`
            "work": np.zeros(2),  # external work of loads and gravity, dissipated by damping (µJ/m)
            "_bad": np.zeros(1, dtype=np.int64),
            "_xb": np.zeros((self._n_bnd, 2)),
            "_fb": np.zeros((self._n_bnd, 2)),
        }

    def deactivate(self, st, global_bodies):
        """Freeze ejected grains (their nodes stop moving); returns the kinetic energy they
        carry away (µJ/m).  Their elastic energy stays in the ledger's elastic term."""
        lut = {int(g): k for k, g in enumerate(self.body_index)}
        ks = [lut[int(g)] for g in global_bodies if int(g) in lut]
        e = 0.0
        for k in ks:  # a handful of bodies, once each, at ejection
            a, b = self.body_node[k], self.body_node[k + 1]
            v = st["node_v"][a:b]
            e += 0.5 * float(np.sum(self.node_mass[a:b, None] * v * v))
            v[:] = 0.0
            st["imposed"][a:b] = True
            st["body_ejected"][k] = True
        return e

    def internal_forces(self, u, f, linear=False):
        """f += internal forces at displacement u (N/m); ``linear`` uses small strain for all."""
        model = np.ones_like(self.body_model) if linear else self.body_model
        bad = np.zeros(1, dtype=np.int64)
        kern = mls_internal_forces_parallel if self.parallel else mls_internal_forces
        kern(self.body_gp, self.gp_ptr, self.gp_nbr, self.gp_dphi, self.gp_w, model, self.body_lam, self.body_mu, u, f, bad)
        return int(bad[0])

    def compute_forces(self, st, t):
        """Zero node_f; add internal forces, gravity, damping and pressure loads (time t, µs)."""
        self._compute_forces(st, t, None)

    def compute_forces_and_bulk_change(self, st, t):
        """`compute_forces` and `bulk_omega2_change` in one pass over the Gauss points (the
        same bits as the two calls: the tangent pass reads the F the forces use)."""
        if not np.any(self.body_model == 0):
            self._compute_forces(st, t, None)
            return 0.0
        out = np.empty(len(self.body_index))
        self._compute_forces(st, t, out)
        return self._bulk_change(out)

    def _compute_forces(self, st, t, tangent):
        f = st["node_f"]
        f[:] = 0.0
        st["time"][0] = t
        args = (self.body_gp, self.gp_ptr, self.gp_nbr, self.gp_dphi, self.gp_w, self.body_model, self.body_lam,
                self.body_mu, st["node_u"], f, st["_bad"])
        if tangent is None:
            (mls_internal_forces_parallel if self.parallel else mls_internal_forces)(*args)
        else:
            kern = mls_internal_forces_tangent_parallel if self.parallel else mls_internal_forces_tangent
            kern(*args, st["body_ejected"], tangent)
        # st["_bad"][0] > 0: inverted material (NaN stress); the runner's guard reads it
        if self.gravity.any() or self.body_damp.any():
            mls_gravity_damping_forces(self.node_mass, st["node_v"], self.gravity[0], self.gravity[1], self.node_damping, f)
        ld = self.load
        if len(ld["pres_p"]):
            xb, fb = st["_xb"], st["_fb"]
            mls_gather(self.b_ptr, self.b_nbr, self.b_phi, self.b_x, st["node_u"], xb)
            fb[:] = 0.0
            mls_pressure(ld["pres_seg"], ld["pres_p"], ld["pres_load"], xb, self.period or 0.0, fb, st["load_reaction"])
            mls_scatter(self.b_ptr, self.b_nbr, self.b_phi, fb, f)

    def kick(self, st, h, t):
        """v += h f / m on free DOFs; records the reactions of imposed DOFs from node_f.

        Imposed DOFs keep the velocity `drift` gave them (their table's value at the end of
        the drift); the imposed acceleration that enters the reaction is dated by the time
        of the last `compute_forces` (``st["time"]``), not by ``t``.
        """
        ld = self.load
        if len(ld["imp_node"]):
            tr = st["time"][0]
            mls_imposed_reactions(self.node_mass, st["node_f"], ld["imp_node"], ld["imp_comp"], ld["imp_table"], ld["imp_load"], ld["tab_ptr"], ld["tab_t"], ld["tab_v"], tr, st["load_reaction"])
        kick = mls_kick_parallel if self.parallel else mls_kick
        kick(self.node_inv_mass, st["imposed"], st["node_f"], h, st["node_v"])

    def drift(self, st, h, t):
        """u += h v; imposed DOFs follow their velocity tables over [t, t + h] exactly.

        Also books the energy ledger ``st["work"]``: damping dissipation with the half-step
        velocity, gravity work, the work of imposed DOFs (their reaction force from the last
        force evaluation) and of pressure loads over the step's displacement.
        """
        ld = self.load
        u, v, w = st["node_u"], st["node_v"], st["work"]
        if self.body_damp.any():
            w[1] += h * float(np.sum(self.node_damping * self.node_mass * (v[:, 0] ** 2 + v[:, 1] ** 2)))
        grav = self.gravity.any()
        if grav:
            s0 = self.node_mass @ u
        imp = len(ld["imp_node"]) > 0
        if imp:
            i, c = ld["imp_node"], ld["imp_comp"]
            u_imp = u[i, c].copy()
            acc = np.zeros(len(i))  # slope of the table at the last force time
            for k in np.unique(ld["imp_table"]):
                a, b = ld["tab_ptr"][k], ld["tab_ptr"][k + 1]
                tt, vv = ld["tab_t"][a:b], ld["tab_v"][a:b]
                j = int(np.searchsorted(tt, st["time"][0], side="right")) - 1
                if 0 <= j < len(tt) - 1:
                    acc[ld["imp_table"] == k] = (vv[j + 1] - vv[j]) / (tt[j + 1] - tt[j])
            r_imp = self.node_mass[i] * acc - st["node_f"][i, c]
        pres = len(ld["pres_p"]) > 0
        if pres:
            xb0 = np.empty((self._n_bnd, 2))
            mls_gather(self.b_ptr, self.b_nbr, self.b_phi, self.b_x, u, xb0)
        if self.parallel:
            mls_drift_free_parallel(st["imposed"], h, st["node_v"], st["node_u"])
            mls_drift_imposed(ld["imp_node"], ld["imp_comp"], ld["imp_table"], ld["tab_ptr"], ld["tab_t"], ld["tab_v"], t, h, st["node_v"], st["node_u"])
        else:
            mls_drift(st["imposed"], ld["imp_node"], ld["imp_comp"], ld["imp_table"], ld["tab_ptr"], ld["tab_t"], ld["tab_v"], t, h, st["node_v"], st["node_u"])
        if grav:
            w[0] += float(self.gravity @ (self.node_mass @ u - s0))
        if imp:
            w[0] += float(np.sum(r_imp * (u[i, c] - u_imp)))
        if pres:
            xb1 = np.empty((self._n_bnd, 2))
            mls_gather(self.b_ptr, self.b_nbr, self.b_phi, self.b_x, u, xb1)
            w[0] += float(np.sum(st["_fb"] * (xb1 - xb0)))

    # ----------------------------------------------------------------- boundary view
    def boundary_kinematics(self, st, x_out, v_out):
        """x_b = X_b + sum_j phi_j(X_b) u_j, v_b = sum_j phi_j(X_b) v_j into (n_boundary, 2) slices."""
        gather = mls_gather_parallel if self.parallel else mls_gather
        gather(self.b_ptr, self.b_nbr, self.b_phi, self.b_x, st["node_u"], x_out)
        gather(self.b_ptr, self.b_nbr, self.b_phi, self._zero_b, st["node_v"], v_out)

    def add_boundary_forces(self, st, f):
        """Add forces on boundary points (n_boundary, 2) N/m to the nodes through the same phi."""
        # serial: a node-centric threaded scatter measured slower (2.1 against 1.6-1.9 ms on
        # the paper's scene), its indirect reads cost more than the second core gives
        mls_scatter(self.b_ptr, self.b_nbr, self.b_phi, np.ascontiguousarray(f, dtype=np.float64), st["node_f"])

    def positions(self, st):
        """Nodal position parameters X + u, (n, 2) µm (not the material points: MLS)."""
        return self.node_X + st["node_u"]

    # ----------------------------------------------------------------- stability, energy
    def omega2_bulk(self):
        """Largest eigenvalue of M^-1 K of the free grains at set-up, 1/µs^2 (the scene keeps
        it in ``Model.omega2_bulk``)."""
        from hybrid.meshfree.stability import largest_eigenvalue

        return largest_eigenvalue(self)

    dof_keys = ("node_v", "node_f")

    def dof_inv_mass(self, st):
        """(n_nodes, 2): the lumped inverse masses, 0 on imposed DOFs (loads, frozen grains)."""
        return np.where(st["imposed"], 0.0, self.node_inv_mass[:, None])

    def point_jacobian(self):
        """``v_b = sum_j phi_j(X_b) v_j`` as a sparse (2 n_boundary, 2 n_nodes) matrix."""
        import scipy.sparse as sp

        rows = np.concatenate([2 * self.b_owner, 2 * self.b_owner + 1])
        cols = np.concatenate([2 * self.b_nbr, 2 * self.b_nbr + 1])
        phi = np.asarray(self.b_phi, np.float64)
        return sp.csr_matrix((np.concatenate([phi, phi]), (rows, cols)),
                             shape=(2 * self._n_bnd, 2 * self.n_nodes))

    def stiffness_action(self, u, f):
        """``f -= K u``: the small-strain internal force of ``u`` (the stepping kernel)."""
        self.internal_forces(np.ascontiguousarray(u), f, linear=True)

    def omega2_contact(self, st, rec):
        """Bound on the largest eigenvalue of M^-1 K_c, K_c = sum_b k_b phi_b phi_b^T (1/µs^2),
        the stiffness per boundary point taken from the interface's contact records
        (`hybrid.interface.Interface.contact_records`; `hybrid.meshfree.stability`)."""
        from hybrid.meshfree.stability import contact_bound, point_stiffness

        return contact_bound(self, point_stiffness(self, rec))

    def damping_rate(self):
        """Largest mass-proportional damping rate (1/µs)."""
        return float(self.body_damp.max()) if len(self.body_damp) else 0.0

    def bulk_omega2_change(self, st):
        """Bound (1/µs^2) on the growth of the bulk's largest eigenvalue at the state's
        deformation: the largest change of the neo-Hookean tangent over the Gauss points of
        the grains not ejected, times the largest eigenvalue of M^-1 G, G their gradient
        Gram matrix (`hybrid.kernels.tangent`); 0 at the reference state."""
        if not np.any(self.body_model == 0):
            return 0.0
        out = np.empty(len(self.body_index))
        mls_tangent_change(self.body_gp, self.gp_ptr, self.gp_nbr, self.gp_dphi, self.body_model,
                           self.body_lam, self.body_mu, st["body_ejected"], st["node_u"], out)
        return self._bulk_change(out)

    def _bulk_change(self, out):
        """The bound of `bulk_omega2_change` from the per-body tangent changes ``out``."""
        d = float(out.max()) if len(out) else 0.0
        return d * self.gram_eigenvalue() if d > 0.0 else 0.0

    def gram_eigenvalue(self):
        """Largest eigenvalue of M^-1 G (1/(µs^2 MPa)) over the neo-Hookean grains, G the
        gradient Gram matrix of their Gauss points (`hybrid.meshfree.stability`); computed
        on first use and kept (it depends on the model only)."""
        if self._gram_eig is None:
            from hybrid.meshfree.stability import gram_eigenvalue

            self._gram_eig = gram_eigenvalue(self)
        return self._gram_eig

    def load_reactions(self, st, t):
        """(n_loads, 2) float, N/m: the force each of its loads exerts on its body (at the
        state's time ``t``)."""
        return st["load_reaction"].copy()

    def energies(self, st):
        """(kinetic, elastic) energy of all grains, µJ/m."""
        v = st["node_v"]
        kin = 0.5 * float(np.sum(self.node_mass * (v[:, 0] ** 2 + v[:, 1] ** 2)))
        e = np.zeros(len(self.body_index))
        mls_elastic_energy(self.body_gp, self.gp_ptr, self.gp_nbr, self.gp_dphi, self.gp_w, self.body_model, self.body_lam, self.body_mu, st["node_u"], e)
        return kin, float(e.sum())

    def gauss_stress(self, st):
        """Cauchy stress at the Gauss points, (n_g, 3) MPa as (xx, yy, xy), and their positions.

        Returns
        -------
        sigma : (n_g, 3) float, MPa
        X : (n_g, 2) float, µm
            Reference positions of the Gauss points.
        """
        from hybrid.meshfree.stress import gauss_stress

        return gauss_stress(self, st)

    def node_reference(self):
        """Reference positions of the field nodes per group, {group: (N, 2) µm}."""
        from hybrid.meshfree.output import node_reference

        return node_reference(self)

    def node_output(self, st, fields):
        """Per-node output fields per group, {group: {field: array}} (`hybrid.meshfree.output`)."""
        from hybrid.meshfree.output import node_output

        return node_output(self, st, fields)

    def node_damage(self, point_damage):
        """{group: (N,) float}: boundary-point damage (n_boundary,) on its node, 0 inside."""
        from hybrid.meshfree.output import node_damage

        return node_damage(self, point_damage)

    def node_cells(self):
        """Cells of every group in its node numbering (`hybrid.meshfree.cells.node_cells`)."""
        from hybrid.meshfree.cells import node_cells

        return node_cells(self)

    node_keys = ("node_u", "node_v", "node_f")

    def inverted(self, st):
        return bool(st["_bad"][0])

    def inversion(self, st):
        gp = self.gauss_inverted(st)
        if gp is None:
            return None
        return (f"meshfree material inverted (J <= 0) at {int(st['_bad'][0])} Gauss points (first in "
                f"body {self._name_of(gp[1])!r}, Gauss point {gp[0]})")

    def gauss_inverted(self, st):
        """(Gauss point within its body, global body) of the first Gauss point with J <= 0,
        or None (the instability guard's report; numpy, called once when the flag is up)."""
        u = st["node_u"][self.gp_nbr.astype(np.int64)]
        d = self.gp_dphi.astype(np.float64)
        start = self.gp_ptr[:-1]
        F = np.stack([np.add.reduceat(u[:, i] * d[:, j], start) if len(start) else np.zeros(0)
                      for i in range(2) for j in range(2)], axis=1)
        empty = np.diff(self.gp_ptr) == 0
        F[empty] = 0.0
        with np.errstate(invalid="ignore"):
            J = (1.0 + F[:, 0]) * (1.0 + F[:, 3]) - F[:, 1] * F[:, 2]
        with np.errstate(invalid="ignore"):
            bad = np.flatnonzero((J <= 0.0) & np.isfinite(J) & ~empty)
        if not len(bad):
            return None
        k = int(np.searchsorted(self.body_gp, bad[0], side="right")) - 1
        return int(bad[0] - self.body_gp[k]), int(self.body_index[k])
