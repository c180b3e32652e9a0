"""The FEM component: every ``model = "fem"`` body of a scene in flat arrays.

See docs/architecture.md for the protocol and docs/physics.md (section 7.1) for the modelling choices.
Nodes of all bodies are numbered body after body (``body_node``), each body in
reverse Cuthill-McKee order so the block-CSR product streams through memory.
"""

import numpy as np
import scipy.sparse as sp

from hybrid.component import Component, body_table
from hybrid.errors import CaseError
from hybrid.units import acceleration_to_internal, density_to_internal
from hybrid.fem import output as _out
from hybrid.fem.discretize import discretize_body
from hybrid.fem.loads import flatten_loads
from hybrid.fem.meshing import rectangle_mesh, read_mesh
from hybrid.kernels import fem_force as kf
from hybrid.kernels import fem_step as ks

__all__ = ["FemComponent"]


def _body_mesh(body, table):
    """The mesh ``(points, cells)`` of a normalised FEM body (a rectangle or a mesh file)."""
    shape, element, opts = body["shape"], body["element"], body["options"]
    kind = "quad" if element == "Q1" else "triangle"
    if shape["kind"] == "rectangle":
        return rectangle_mesh(shape["bounds"], body["node_spacing"], kind, opts["grade_edge"],
                              opts["grade_ratio"], opts["max_spacing"])
    # a file that load_case found may still be no mesh: only reading it tells
    return read_mesh(shape["path"], kind, table)


def _material(materials, body):
    m = materials[body["material"]]
    return {"model": m["model"], "E": m["E"], "nu": m["nu"],
            "rho": density_to_internal(m["density"]), "damping": m["damping"]}


def _rcm(K):
    """Reverse Cuthill-McKee order of the nodes of a (2n, 2n) stiffness."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    n = K.shape[0] // 2
    C = K.tocoo()
    G = sp.csr_matrix((np.ones(C.nnz), (C.row // 2, C.col // 2)), shape=(n, n))
    return np.asarray(reverse_cuthill_mckee(G, symmetric_mode=True), np.int64)


def _node_distance(body, element):
    """Distance between neighbouring nodes: node_spacing, halved for P2, whose mid-side nodes
    split every edge."""
    return body["node_spacing"] / (2.0 if element == "P2" else 1.0)


class FemComponent(Component):
    """All FEM bodies of a scene (elements P1, P2, Q1; linear elastic or neo-Hookean)."""

    kind = "fem"
    deformable = True

    @classmethod
    def build(cls, case_run, materials, bodies, loads, base_dir=".", *, threads=1, point_offset=0):
        """Build the component from the normalised case tables of
        :func:`hybrid.case.load_case` (`Component.build`; ``base_dir`` is not used, mesh paths
        are absolute there; the threaded force kernel follows the bodies'
        ``options.parallel``, run on numba's threads)."""
        return cls(case_run, materials, bodies, loads, base_dir, point_offset=point_offset)

    def __init__(self, case_run, materials, bodies, loads, base_dir=".", *, point_offset=0):
        self.point_offset = int(point_offset)
        period = case_run["periodic_x"]
        g = np.asarray(case_run["gravity"], float)
        self.gravity = acceleration_to_internal(g).astype(float)
        self.period = float(period or 0.0)
        self.body_index = np.array([i for i, _ in bodies], np.int64)
        self.body_names = [b["name"] for _, b in bodies]
        self.body_groups = [b["group"] for _, b in bodies]
        self.bodies = []
        Ks, Kl, X, mass, damp, facets, groups = [], [], [], [], [], [], {}
        off = 0
        info = {}
        for gi, body in bodies:
            table = body_table(gi, body)
            element = body["element"]
            pts, cells = _body_mesh(body, table)
            mat = _material(materials, body)
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            periodic = None
            if period:
                ext = hi[0] - lo[0]
                if abs(ext - period) <= 1e-9 * period + 1e-12:
                    periodic = (lo[0], hi[0])
                elif ext > period:  # the extent of a mesh file's nodes is known once read
                    raise CaseError("FEM body is wider than periodic_x", table=table,
                                    key="shape", value=float(ext))
            d = discretize_body(pts, cells, element, mat, periodic, table)
            perm = _rcm(d["K"])
            inv = np.empty_like(perm)
            inv[perm] = np.arange(len(perm))
            p2 = np.column_stack([2 * perm, 2 * perm + 1]).ravel()
            K = d["K"][p2][:, p2].tocsr()
            K = (0.5 * (K + K.T)).tocsr()  # symmetric to round-off: make it exact
            n = len(perm)
            Ks.append(K)
            Kl.append(K if mat["model"] == "linear-elastic" else sp.csr_matrix(K.shape))
            X.append(d["X"][perm])
            mass.append(d["mass"][perm])
            damp.append(np.full(n, mat["damping"]))
            fac = inv[d["facets"]] + off
            if fac.shape[1] == 2:
                fac = np.column_stack([fac, np.full(len(fac), -1, np.int64)])
            facets.append(fac)
            key = (element, mat["model"])
            grp = groups.setdefault(key, {"nodes": [], "dNdX": [], "w": [], "N": [],
                                          "mu": [], "lam": []})
            ne = len(d["elem_nodes"])
            grp["nodes"].append(inv[d["elem_nodes"]] + off)
            grp["dNdX"].append(d["elem_dNdX"])
            grp["w"].append(d["elem_w"])
            grp["N"].append(d["elem_N"])
            grp["mu"].append(np.full(ne, d["mu"]))
            grp["lam"].append(np.full(ne, d["lam"]))
            self.bodies.append({
                "name": body["name"], "group": body["group"], "element": element,
                "material": mat, "offset": off, "n_nodes": n, "periodic": periodic,
                "basis": d["basis"], "mesh": d["mesh"], "node_of_dof": inv[d["rep"]] + off,
                "velocity": np.asarray(body["velocity"], float),
            })
            info[body["name"]] = {"X": X[-1], "offset": off, "periodic": periodic is not None,
                                  "bbox": (lo[0], lo[1], hi[0], hi[1]),
                                  "spacing": _node_distance(body, element),
                                  "facets": fac}
            off += n
        self.n_nodes = off
        self.body_node = np.array([b["offset"] for b in self.bodies] + [off], np.int64)
        self.node_X = np.ascontiguousarray(np.vstack(X)) if X else np.zeros((0, 2))
        self.node_mass = np.concatenate(mass) if mass else np.zeros(0)
        self.node_damping = np.concatenate(damp) if damp else np.zeros(0)
        self.K = sp.block_diag(Ks, format="csr") if Ks else sp.csr_matrix((0, 0))
        Klin = sp.block_diag(Kl, format="csr") if Kl else sp.csr_matrix((0, 0))
        self._X_flat = self.node_X.reshape(-1)
        self.parallel = any(b["options"]["parallel"] for _, b in bodies)
        #: linear stiffness in 2 x 2 blocks: the upper block triangle (serial kernel) or the
        #: whole matrix (threaded kernel); unsigned 32-bit indices when they fit
        self.k_symmetric = not self.parallel
        self.k_indptr, self.k_indices, self.k_blocks = _block_csr(Klin, self.k_symmetric)
        self.groups = []
        for (element, model), grp in groups.items():
            self.groups.append({
                "element": element, "nonlinear": model == "neo-hookean",
                "nodes": np.ascontiguousarray(np.vstack(grp["nodes"])),
                "dNdX": np.ascontiguousarray(np.concatenate(grp["dNdX"])),
                "w": np.ascontiguousarray(np.concatenate(grp["w"])),
                "N": np.ascontiguousarray(np.concatenate(grp["N"])),
                "mu": np.concatenate(grp["mu"]), "lam": np.concatenate(grp["lam"]),
            })
        self._nh_groups = [g for g in self.groups if g["nonlinear"]]
        self._gram_eig = None  # largest eigenvalue of M^-1 G of the neo-Hookean elements, on first use
        self.facets = np.vstack(facets) if facets else np.zeros((0, 3), np.int64)
        self._boundary_view(info)
        #: the load dicts on its bodies; reaction row k of the state is ``loads[k]``
        self.loads = [dict(ld) for _, ld in loads]
        self.n_loads = len(loads)
        self._loads = flatten_loads(list(enumerate(dict(ld) for _, ld in loads)), info, self.n_nodes)
        imf = np.repeat((1.0 / self.node_mass)[:, None], 2, axis=1)
        imf.reshape(-1)[self._loads["dof"]] = 0.0
        self.inv_mass_free = np.ascontiguousarray(imf)
        fully = (imf == 0.0).all(axis=1)
        self.boundary_inv_mass = np.where(fully[self.boundary_node], 0.0,
                                          1.0 / self.node_mass[self.boundary_node])
        nonlin = np.zeros(self.n_nodes, bool)
        for b in self.bodies:
            if b["material"]["model"] == "neo-hookean":
                nonlin[b["offset"]:b["offset"] + b["n_nodes"]] = True
        self._p_follow = np.ascontiguousarray(nonlin[self._loads["p_facets"][:, 0]])
        pn = self._loads["p_facets"]
        self._p_nodes = np.unique(pn[pn >= 0]) if len(pn) else np.zeros(0, np.int64)
        self.refresh_damping()

    # ----------------------------------------------------------------- boundary view
    def _boundary_view(self, info):
        f = self.facets
        lin = f[:, 2] < 0
        segs = np.vstack([f[lin][:, :2], f[~lin][:, [0, 2]], f[~lin][:, [2, 1]]])
        nodes = np.unique(segs)
        local = np.full(self.n_nodes, -1, np.int64)
        local[nodes] = np.arange(len(nodes))
        self.boundary_node = nodes.astype(np.int64)
        self.boundary_segments = np.ascontiguousarray(local[segs])
        body_of_node = np.repeat(np.arange(len(self.bodies)), np.diff(self.body_node))
        self.boundary_body = self.body_index[body_of_node[nodes]] if len(nodes) else np.zeros(0, np.int64)
        self.boundary_rigid = np.zeros(len(nodes), bool)
        # tributary lengths of a uniform traction: P1/Q1 L/2 each end; P2 L/6, 2L/3, L/6
        X = self.node_X
        length = np.zeros(len(nodes))
        d = X[f[:, 1]] - X[f[:, 0]]
        if self.period > 0:
            d[:, 0] -= self.period * np.round(d[:, 0] / self.period)
        L_f = np.linalg.norm(d, axis=1)
        np.add.at(length, local[f[lin, 0]], 0.5 * L_f[lin])
        np.add.at(length, local[f[lin, 1]], 0.5 * L_f[lin])
        np.add.at(length, local[f[~lin, 0]], L_f[~lin] / 6)
        np.add.at(length, local[f[~lin, 1]], L_f[~lin] / 6)
        np.add.at(length, local[f[~lin, 2]], 2 * L_f[~lin] / 3)
        self.boundary_length = length
        # the interface's tributary of a point is half of each adjacent segment: scale it to
        # the consistent one (P2: L/6, 2L/3, L/6 of the edge) so contact forces follow the
        # element's consistent load vector
        half = np.zeros(len(nodes))
        sd = X[nodes[self.boundary_segments[:, 1]]] - X[nodes[self.boundary_segments[:, 0]]]
        if self.period > 0:
            sd[:, 0] -= self.period * np.round(sd[:, 0] / self.period)
        sl = np.linalg.norm(sd, axis=1)
        np.add.at(half, self.boundary_segments[:, 0], 0.5 * sl)
        np.add.at(half, self.boundary_segments[:, 1], 0.5 * sl)
        self.boundary_weight = np.divide(length, half, out=np.ones_like(length), where=half > 0)

    # ----------------------------------------------------------------- state and step
    def init_state(self):
        """Arrays a step changes: ``node_x, node_v, node_f, node_f_ext`` (n, 2), ``t`` (1,),
        ``load_reaction`` (n_loads, 2) N/m, ``inverted`` (1,) int64 flag, ``work`` (2,) µJ/m:
        work done by the loads on the body and energy dissipated by damping, summed by the
        kicks (``h * power`` at the kick's velocity)."""
        v = np.zeros((self.n_nodes, 2))
        for b in self.bodies:
            v[b["offset"]:b["offset"] + b["n_nodes"]] = b["velocity"]
        st = {"node_x": self.node_X.copy(), "node_v": v, "node_f": np.zeros((self.n_nodes, 2)),
              "node_f_ext": np.zeros((self.n_nodes, 2)), "t": np.zeros(1),
              "load_reaction": np.zeros((self.n_loads, 2)), "inverted": np.zeros(1, np.int64),
              "work": np.zeros(2), "node_f_p": np.zeros((self.n_nodes, 2)),
              "v_force": np.zeros((self.n_nodes, 2))}
        L = self._loads
        ks.fem_impose(L["dof"], L["dof_table"], L["tab_off"], L["tab_t"], L["tab_v"], 0.0,
                      st["node_v"])
        return st

    def kick(self, st, h, t):
        """``v += h M^-1 f`` on free DOFs; imposed DOFs take their velocity at ``t`` (the end
        of the half step); reactions.

        The ledger (``st["work"]``) adds force times the mean of the velocities before and
        after the kick, the exact kinetic-energy change of a velocity-Verlet kick: damping on
        every DOF, pressure on the loaded nodes, ``m dv - h f`` on imposed DOFs.
        """
        L = self._loads
        ks.fem_kick_loads(st["node_v"], st["node_f"], self.inv_mass_free, h, self._damp_m,
                          st["v_force"], self._has_damping, L["dof"], L["dof_table"],
                          L["dof_row"], L["tab_off"], L["tab_t"], L["tab_v"], t, self.node_mass,
                          L["kin_rows"], self._p_nodes, st["node_f_p"], st["load_reaction"],
                          st["work"])

    def drift(self, st, h, t):
        """``x += h v``, imposed DOFs moving at their velocity at ``t + h/2``."""
        L = self._loads
        ks.fem_drift_loads(st["node_x"], st["node_v"], h, L["dof"], L["dof_table"],
                           L["tab_off"], L["tab_t"], L["tab_v"], t + 0.5 * h)
        st["t"][0] = t + h

    def compute_forces(self, st, t):
        """Overwrite ``node_f`` with internal, gravity, damping, external and pressure forces."""
        st["t"][0] = t
        fn = kf.fem_sym_forces if self.k_symmetric else kf.fem_bsr_forces_parallel
        # damping: the kernel also keeps the velocity its damping force used (the ledger's)
        fn(self.k_indptr, self.k_indices, self.k_blocks, st["node_x"].reshape(-1),
           self._X_flat, st["node_v"].reshape(-1), self.node_mass, self.node_damping,
           self.gravity, st["node_f_ext"].reshape(-1), st["v_force"].reshape(-1),
           self._has_damping, st["node_f"].reshape(-1))
        for g in self._nh_groups:
            kf.fem_neo_hookean_forces(g["nodes"], g["dNdX"], g["w"], g["mu"], g["lam"],
                                      st["node_x"], self.node_X, st["node_f"], st["inverted"])
        L = self._loads
        if len(L["p_value"]):
            st["load_reaction"][L["p_rows"]] = 0.0
            fp = st["node_f_p"]
            fp[self._p_nodes] = 0.0
            ks.fem_pressure(L["p_facets"], L["p_value"], L["p_row"], self._p_follow,
                            self.period, st["node_x"], self.node_X, fp, st["load_reaction"])
            st["node_f"][self._p_nodes] += fp[self._p_nodes]

    def boundary_kinematics(self, st, x_out, v_out):
        """Positions (µm) and velocities (m/s) of the boundary nodes, ``(n_boundary, 2)``."""
        x_out[:] = st["node_x"][self.boundary_node]
        v_out[:] = st["node_v"][self.boundary_node]

    def add_boundary_forces(self, st, f):
        """Add ``f (n_boundary, 2)`` N/m to the boundary nodes' forces."""
        st["node_f"][self.boundary_node] += f

    # ----------------------------------------------------------------- time step
    def omega2_bulk(self):
        """Largest eigenvalue (1/µs^2) of M^-1 K of the free bodies (initial tangent)."""
        return _largest_eig(self.K, np.repeat(self.node_mass, 2))

    dof_keys = ("node_v", "node_f")

    def dof_inv_mass(self, st):
        """(n_nodes, 2): the lumped inverse masses, 0 on the DOFs its loads impose."""
        return self.inv_mass_free

    def point_jacobian(self):
        """The boundary nodes' DOFs as a sparse (2 n_boundary, 2 n_nodes) selection."""
        import scipy.sparse as sp

        nb = len(self.boundary_node)
        rows = np.arange(2 * nb)
        cols = np.column_stack([2 * self.boundary_node, 2 * self.boundary_node + 1]).ravel()
        return sp.csr_matrix((np.ones(2 * nb), (rows, cols)), shape=(2 * nb, 2 * self.n_nodes))

    def stiffness_action(self, u, f):
        """``f -= K u`` with the initial tangent ``K`` (the one `omega2_bulk` reads)."""
        f.reshape(-1)[:] -= self.K @ np.ravel(u)

    def omega2_contact(self, st, rec):
        """Largest squared angular frequency (1/µs^2) added by contact springs on FEM nodes.

        ``rec``: the interface's contact records (``count``, ``a_body``, ``b_body``,
        ``a_point``, ``b_point0``, ``b_point1``, ``xi``, ``k_n``, ``k_t`` N/m/µm, ``a_w``,
        ``b_w`` inverse masses).  Each record adds ``f k w``, k = max(k_n, k_t), to the node(s) of this
        component it touches, ``f = 1 + sqrt(w_other / w_self)`` sharing the pair's stiffness
        between its sides (exact against a fixed body), segment ends weighted by ``1 - xi``
        and ``xi``; springs on one node add up; the bound is the largest node sum.
        """
        if not rec.get("count"):
            return 0.0
        # the normal and tangential springs act in orthogonal directions: the larger bounds
        # the pair (k_n n n^T + k_t t t^T has the eigenvalues k_n and k_t)
        k = np.maximum(rec["k_n"], rec["k_t"])
        pts, vals = [], []
        for side in ("a", "b"):
            mine = np.isin(rec[f"{side}_body"], self.body_index)
            if not mine.any():
                continue
            kk = rec[f"{side}_share"][mine] * k[mine] * rec[f"{side}_w"][mine]
            if side == "a":
                pts.append(rec["a_point"][mine])
                vals.append(kk)
            else:
                xi = rec["xi"][mine]
                pts += [rec["b_point0"][mine], rec["b_point1"][mine]]
                vals += [kk * (1 - xi), kk * xi]
        if not pts:
            return 0.0
        p = np.concatenate(pts)
        u, inv = np.unique(p, return_inverse=True)
        acc = np.zeros(len(u))
        np.add.at(acc, inv, np.concatenate(vals))
        return float(acc.max())

    def refresh_damping(self):
        """Re-read ``node_damping`` after it was changed in place (``relax`` does)."""
        self._damp_m = self.node_damping * self.node_mass
        self._has_damping = bool(np.any(self._damp_m > 0))

    def damping_rate(self):
        """Largest mass-proportional damping rate (1/µs)."""
        return float(self.node_damping.max()) if self.n_nodes else 0.0

    def bulk_omega2_change(self, st):
        """Bound (1/µs^2) on the growth of the bulk's largest eigenvalue at the state's
        deformation: the largest change of the neo-Hookean tangent over its quadrature points
        times the largest eigenvalue of M^-1 G, G the gradient Gram matrix of the neo-Hookean
        elements (`hybrid.kernels.tangent`); 0 without neo-Hookean bodies or at F = 1."""
        d = 0.0
        for g in self._nh_groups:
            d = max(d, kf.fem_neo_hookean_tangent_change(g["nodes"], g["dNdX"], g["mu"], g["lam"],
                                                         st["node_x"], self.node_X))
        if d == 0.0:
            return 0.0
        if self._gram_eig is None:
            rows, cols, vals = [], [], []
            for g in self._nh_groups:
                nodes = g["nodes"]
                vals.append(np.einsum("eq,eqad,eqbd->eab", g["w"], g["dNdX"], g["dNdX"]).ravel())
                rows.append(np.repeat(nodes, nodes.shape[1], axis=1).ravel())
                cols.append(np.tile(nodes, (1, nodes.shape[1])).ravel())
            L = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                              shape=(self.n_nodes, self.n_nodes))
            self._gram_eig = _largest_eig(L, self.node_mass)
        return d * self._gram_eig

    # ----------------------------------------------------------------- the guard
    node_keys = ("node_x", "node_v", "node_f")

    def inverted(self, st):
        return bool(st["inverted"][0])

    def _element_J(self, g, x):
        """det F at the Gauss points of group ``g``'s elements, (E, q), at positions ``x``."""
        nodes = g["nodes"]
        u = x[nodes] - self.node_X[nodes]  # (E, a, 2)
        F = np.einsum("eai,eqaj->eqij", u, g["dNdX"]) + np.eye(2)
        return F[..., 0, 0] * F[..., 1, 1] - F[..., 0, 1] * F[..., 1, 0]

    def inversion(self, st):
        """The first inverted neo-Hookean element (numpy, called once when the flag is up)."""
        x = st["node_x"]
        for g in self._nh_groups:
            nodes = g["nodes"]
            J = self._element_J(g, x)
            bad = np.flatnonzero(np.any((J <= 0.0) & np.isfinite(J), axis=1))
            if len(bad):
                return (f"FEM element inverted (J <= 0): element {int(bad[0])}, at "
                        f"{self.describe_row(int(nodes[bad[0], 0]))}")
        return None

    def frame_inversion(self, st):
        """The first inverted linear-elastic element (J <= 0 of the displaced mesh), once per
        frame.  The small-strain law has no singularity at J = 0 and goes on through it, but
        the mesh then overlaps itself and its boundary folds: the contacts on it, and the
        law itself (strains of order one), no longer describe the body.  Neo-Hookean
        elements are flagged by their force kernel at every step (`inverted`)."""
        x = st["node_x"]
        for g in self.groups:
            if g["nonlinear"]:
                continue
            nodes = g["nodes"]
            J = self._element_J(g, x)
            bad = np.flatnonzero(np.any(J <= 0.0, axis=1))
            if len(bad):
                e = int(bad[0])
                return (f"FEM element inverted (J = {float(J[e].min()):.3g} <= 0) in linear-elastic "
                        f"material: element {e}, at {self.describe_row(int(nodes[e, 0]))}, "
                        f"{len(bad)} elements in all; the small-strain law is far outside its range "
                        "(strains of order one): a material of model = \"neo-hookean\" follows "
                        "large strains")
        return None

    # ----------------------------------------------------------------- output
    def energies(self, st):
        """``(kinetic, elastic)`` in µJ/m."""
        v = st["node_v"]
        kin = 0.5 * float(np.sum(self.node_mass[:, None] * v * v))
        out = np.zeros(1)
        if self.k_symmetric:
            kf.fem_sym_energy(self.k_indptr, self.k_indices, self.k_blocks,
                              st["node_x"].reshape(-1), self._X_flat, out)
        else:
            kf.fem_bsr_energy(self.k_indptr, self.k_indices, self.k_blocks,
                              st["node_x"].reshape(-1), self._X_flat, out)
        el = out[0]
        for g in self._nh_groups:
            kf.fem_neo_hookean_energy(g["nodes"], g["dNdX"], g["w"], g["mu"], g["lam"],
                                      st["node_x"], self.node_X, out)
            el += out[0]
        return kin, float(el)

    def load_reactions(self, st, t):
        """(n_loads, 2) N/m: force each load exerts on its body (at the state's time ``t``)."""
        return st["load_reaction"].copy()

    def gauss_stress(self, st):
        """Cauchy stress at quadrature points, one ``(ne, nq, 4)`` array per element group
        (``sxx, syy, sxy, szz``, MPa)."""
        return _out.gauss_stress(self, st)

    def node_stress(self, st):
        """(n, 4) MPa: area-weighted mean over each node's elements of their mean stress."""
        return _out.node_stress(self, st)

    def node_reference(self):
        """{group: (N, 2) float} reference node positions, µm, bodies in order."""
        return _out.node_reference(self)

    def node_output(self, st, fields):
        """{group: {field: array}} of the requested node fields plus ``active`` (see
        :func:`hybrid.fem.output.node_output`)."""
        return _out.node_output(self, st, fields)

    def node_damage(self, point_damage):
        """{group: (N,) float}: boundary-point damage on its node, 0 inside."""
        return _out.node_damage(self, point_damage)

    def node_cells(self):
        """Elements of every group in its node numbering (`hybrid.fem.cells.node_cells`)."""
        from hybrid.fem.cells import node_cells

        return node_cells(self)

    # ----------------------------------------------------------------- scikit-fem bridge
    def body_displacement(self, st, b):
        """Displacement of body ``b`` as a scikit-fem DOF vector of ``bodies[b]["basis"]``."""
        nodes = self.bodies[b]["node_of_dof"]
        u = st["node_x"][nodes] - self.node_X[nodes]
        return u.reshape(-1)

    def add_external_dof_forces(self, st, b, F):
        """Add a scikit-fem load vector ``F`` (2 n_full,) of body ``b`` to ``node_f_ext``."""
        nodes = self.bodies[b]["node_of_dof"]
        np.add.at(st["node_f_ext"], nodes, np.asarray(F).reshape(-1, 2))


def _block_csr(K, upper):
    """2 x 2 block-CSR arrays ``(indptr, indices, blocks (4 nnzb,))`` of a (2n, 2n) matrix.

    ``upper``: keep the blocks on and above the diagonal only (K symmetric), the diagonal
    block first in every row that has blocks.  Indices are uint32 when they fit, else uint64.
    """
    bsr = sp.bsr_matrix(K, blocksize=(2, 2))
    bsr.sort_indices()
    indptr, indices, data = bsr.indptr, bsr.indices, bsr.data
    if upper:
        rows = np.repeat(np.arange(len(indptr) - 1), np.diff(indptr))
        keep = indices >= rows
        counts = np.bincount(rows[keep], minlength=len(indptr) - 1)
        indptr = np.concatenate([[0], np.cumsum(counts)])
        indices, data = indices[keep], data[keep]
        first = indptr[:-1][counts > 0]
        if not np.array_equal(indices[first], np.flatnonzero(counts)):
            raise RuntimeError("stiffness row without a diagonal block")
    dtype = np.uint32 if len(indices) < 2**32 - 1 and len(indptr) < 2**32 - 1 else np.uint64
    return (np.ascontiguousarray(indptr, dtype), np.ascontiguousarray(indices, dtype),
            np.ascontiguousarray(data, float).reshape(-1))


def _largest_eig(K, m):
    """Largest eigenvalue of M^-1 K for diagonal M (symmetric form D^-1/2 K D^-1/2)."""
    if K.shape[0] == 0:
        return 0.0
    from scipy.sparse.linalg import eigsh

    d = sp.diags(1.0 / np.sqrt(m))
    A = (d @ K @ d).tocsr()
    if A.shape[0] < 200:
        return float(np.linalg.eigvalsh(A.toarray())[-1])
    val = eigsh(A, k=1, which="LA", tol=1e-8, return_eigenvectors=False,
                v0=np.random.default_rng(0).standard_normal(A.shape[0]))
    return float(val[0])
