"""All rigid bodies of a scene in flat arrays: mass properties, boundary points, loads."""

import numpy as np

from ..component import Component, body_table
from ..errors import CaseError
from ..geometry import polygon_mass_properties, shape_polygon
from ..kernels.rigid import rigid_boundary_kinematics, rigid_drift, rigid_kick, rigid_scatter
from ..tables import eval_table, table_arrays
from ..units import acceleration_to_internal, density_to_internal
from .geometry import sample_chain, sample_contour

__all__ = ["RigidComponent", "periodic_chains"]


def periodic_chains(v, period, spacing, tol=1e-9):
    """Boundary of a polygon spanning the period: two chains joined across the seam.

    The polygon must have vertical end edges at ``x_min`` and ``x_min + period`` covering the
    same y-range.  Its end faces are dropped; the bottom chain (left to right) and the top
    chain (right to left) each close across the seam with the minimum-image convention.

    Returns
    -------
    points : (m, 2) float, µm
    segments : (m, 2) int64
    """
    v = np.asarray(v, float)
    n = len(v)
    x0 = v[:, 0].min()
    x1 = x0 + period
    on_left = np.abs(v[:, 0] - x0) < tol * max(1.0, period)
    on_right = np.abs(v[:, 0] - x1) < tol * max(1.0, period)
    # corner vertices: left-bottom is the left vertex followed (ccw) by a non-left vertex
    lb = [i for i in range(n) if on_left[i] and not on_left[(i + 1) % n]]
    rt = [i for i in range(n) if on_right[i] and not on_right[(i + 1) % n]]
    rb = [i for i in range(n) if on_right[i] and not on_right[(i - 1) % n]]
    lt = [i for i in range(n) if on_left[i] and not on_left[(i - 1) % n]]
    if not (len(lb) == len(rt) == len(rb) == len(lt) == 1):
        raise ValueError("a periodic body needs straight vertical end faces")
    lb, rt, rb, lt = lb[0], rt[0], rb[0], lt[0]
    if abs(v[lb, 1] - v[rb, 1]) > 1e-9 * period or abs(v[lt, 1] - v[rt, 1]) > 1e-9 * period:
        raise ValueError("the end faces of a periodic body must match across the seam")

    def chain(i_start, i_end):
        pts = []
        i = i_start
        while i != i_end:
            j = (i + 1) % n
            pts.append(sample_chain(v[i], v[j], spacing))
            i = j
        return np.vstack(pts)

    bottom = chain(lb, rb)  # lb included, rb (image of lb) excluded
    top = chain(rt, lt)  # rt included, lt (image of rt) excluded
    pts = np.vstack([bottom, top])
    nb_, nt = len(bottom), len(top)
    seg_b = np.column_stack([np.arange(nb_), (np.arange(nb_) + 1) % nb_])
    seg_t = nb_ + np.column_stack([np.arange(nt), (np.arange(nt) + 1) % nt])
    return pts, np.vstack([seg_b, seg_t]).astype(np.int64)


class RigidComponent(Component):
    """Rigid polygons and discs: 3 DOFs each, boundary points rigidly attached.

    Static arrays (model): ``mass (nb, 3)``, ``pt_body (np,)`` local body of each boundary point,
    ``pt_r0 (np, 2)`` point offsets from the centre of mass at angle 0, ``damping (nb,)``.
    State: ``q, u (nb, 3)``, forces ``f_if, f_ext, f_damp (nb, 3)``, ``reaction (nb, 3)``,
    ``target (nb, 3)`` (the imposed velocities of the kick), ``imposed (nb, 3)`` bool (the
    DOFs whose velocity is imposed: loads, periodic rotation, frozen bodies), ``work (2,)``.
    """

    kind = "rigid"

    @classmethod
    def build(cls, run, materials, bodies, loads, base_dir=None, *, threads=1, point_offset=0):
        """Build from normalised case entries (`Component.build`; the rigid kernels are
        serial, ``threads`` is not used)."""
        self = cls()
        self.point_offset = int(point_offset)
        period = run["periodic_x"]
        nb = len(bodies)
        self.body_index = np.array([gi for gi, _ in bodies], np.int64)
        self.body_names = [b["name"] for _, b in bodies]
        self.body_groups = [b["group"] for _, b in bodies]
        self.mass = np.zeros((nb, 3))
        self.q0 = np.zeros((nb, 3))
        self.u0 = np.zeros((nb, 3))
        self.damping = np.zeros(nb)
        self.fixed = np.zeros(nb, bool)
        self.periodic = np.zeros(nb, bool)
        self.area = np.zeros(nb)
        self.perimeter = np.zeros(nb)
        self.vertices = []
        pts, segs, owner = [], [], []
        n_pts = 0
        for k, (gi, b) in enumerate(bodies):
            table = body_table(gi, b)
            v = shape_polygon(b["shape"])
            mat = materials[b["material"]]
            rho = density_to_internal(mat["density"])
            area, c, j = polygon_mass_properties(v)
            spacing = b["node_spacing"]
            width = v[:, 0].max() - v[:, 0].min()
            if period is not None and abs(width - period) <= 1e-9 * period:
                try:
                    p, s = periodic_chains(v, period, spacing)
                except ValueError as e:
                    raise CaseError(str(e), table=table, key="shape") from None
                self.periodic[k] = True
            else:
                if period is not None and width > period:
                    raise CaseError(
                        f"body is wider ({width:g} um) than periodic_x ({period:g} um)",
                        table=table, key="shape")
                p, s = sample_contour(v, spacing)
            self.vertices.append(v)
            self.area[k] = area
            self.perimeter[k] = float(np.sum(np.linalg.norm(np.diff(np.vstack([v, v[:1]]), axis=0), axis=1)))
            m = rho * area
            self.mass[k] = (m, m, rho * j)
            self.q0[k, :2] = c
            self.u0[k, :2] = b["velocity"]
            self.u0[k, 2] = b["angular_velocity"]
            self.damping[k] = mat["damping"]
            self.fixed[k] = b["fixed"]
            pts.append(p - c)
            segs.append(s + n_pts)
            owner.append(np.full(len(p), k, np.int64))
            n_pts += len(p)
        self.pt_r0 = np.ascontiguousarray(np.vstack(pts)) if pts else np.zeros((0, 2))
        self.boundary_segments = np.vstack(segs) if segs else np.zeros((0, 2), np.int64)
        self.pt_body = np.concatenate(owner) if owner else np.zeros(0, np.int64)
        self.boundary_body = self.body_index[self.pt_body]
        self.boundary_rigid = np.ones(n_pts, bool)
        self.gravity = np.array([acceleration_to_internal(g) for g in run["gravity"]])

        # constraints: fixed bodies, periodic bodies (rotation held), loads
        self.imposed = np.zeros((nb, 3), bool)
        self.imposed[self.fixed] = True
        self.imposed[self.periodic, 2] = True
        self.u0[self.fixed] = 0.0
        self.u0[self.periodic, 2] = 0.0
        name_to_local = {n: k for k, n in enumerate(self.body_names)}
        self.loads = []
        for li, ld in loads:
            k = name_to_local[ld["body"]]
            kind = ld["kind"]
            entry = {"index": li, "body": k, "kind": kind, "value": ld["value"]}
            if kind in ("velocity_table", "force_table", "damper_table"):
                entry["table"] = table_arrays(ld["value"])  # converted once, read every step
            if kind in ("damper", "damper_table"):
                entry["dead_band"] = np.asarray(ld["dead_band"], float)
            if kind in ("fix", "velocity", "velocity_table"):
                if kind == "fix":
                    comps = [("xy".index(c)) for c in ld["value"]]
                elif kind == "velocity":
                    comps = [d for d in range(2) if ld["value"][d] is not None]
                else:  # velocity_table: a component is free in every row or in none
                    comps = [d for d in range(2) if ld["value"][0][1 + d] is not None]
                entry["comps"] = comps
                self.imposed[k, comps] = True
                self.imposed[k, 2] = True  # a kinematic support holds the rotation
                self.u0[k, 2] = 0.0
            self.loads.append(entry)
        # global body index -> local one (-1: not a rigid body), up to its largest body
        self._local_of = np.full(int(self.body_index.max(initial=-1)) + 1, -1, np.int64)
        self._local_of[self.body_index] = np.arange(nb)
        # largest rate c / m of the dampers (time-step bound through the damping ratio)
        self.damper_rate = 0.0
        for ld in self.loads:
            if ld["kind"] in ("damper", "damper_table"):
                c = np.max(ld["table"][1], axis=0) if "table" in ld else np.asarray(ld["value"])
                self.damper_rate = max(self.damper_rate, float(np.max(c / self.mass[ld["body"], :2])))
        self.boundary_inv_mass = np.where(self.fixed[self.pt_body], 0.0, 1.0 / self.mass[self.pt_body, 0])
        return self

    # ------------------------------------------------------------------------------
    def init_state(self):
        nb = self.n_bodies
        return {
            "q": self.q0.copy(),
            "u": self.u0.copy(),
            "f_if": np.zeros((nb, 3)),
            "f_ext": np.zeros((nb, 3)),
            "f_damp": np.zeros((nb, 3)),
            "reaction": np.zeros((nb, 3)),
            "target": np.zeros((nb, 3)),
            "work": np.zeros(2),
            "imposed": self.imposed.copy(),  # grows when a body is ejected (frozen)
        }

    def _targets(self, st, t):
        tgt = st["target"]
        tgt[:] = 0.0
        for ld in self.loads:
            k = ld["body"]
            if ld["kind"] == "velocity":
                for d in ld["comps"]:
                    tgt[k, d] = ld["value"][d]
            elif ld["kind"] == "velocity_table":
                val, _ = eval_table(ld["table"], t)
                for d in ld["comps"]:
                    tgt[k, d] = val[d]
        return tgt

    def kick(self, st, h, t):
        """``u += h M^-1 f`` on free DOFs; imposed ones take their velocity at ``t`` (the
        end of the half step) and the force this needs is their ``reaction``."""
        tgt = self._targets(st, t)
        rigid_kick(h, self.mass, st["imposed"], tgt, st["f_if"], st["f_ext"], st["f_damp"],
                   st["u"], st["reaction"], st["work"])

    def drift(self, st, h, t):
        rigid_drift(h, st["u"], st["q"])

    def compute_forces(self, st, t):
        st["f_if"][:] = 0.0
        fe = st["f_ext"]
        fe[:, :2] = self.mass[:, :2] * self.gravity
        fe[:, 2] = 0.0
        for ld in self.loads:
            if ld["kind"] == "force":
                fe[ld["body"], :2] += [0.0 if c is None else c for c in ld["value"]]
            elif ld["kind"] == "force_table":
                val, _ = eval_table(ld["table"], t)
                fe[ld["body"], :2] += np.nan_to_num(val)
        np.multiply(st["u"], self.mass, out=st["f_damp"])
        st["f_damp"] *= -self.damping[:, None]
        for ld in self.loads:  # dampers at the half-step velocity, booked as dissipation
            if ld["kind"] in ("damper", "damper_table"):
                st["f_damp"][ld["body"], :2] += _damper_force(self._damper_c(ld, t), ld["dead_band"],
                                                              st["u"][ld["body"], :2])

    def boundary_kinematics(self, st, x_out, v_out):
        rigid_boundary_kinematics(st["q"], st["u"], self.pt_body, self.pt_r0, x_out, v_out)

    def add_boundary_forces(self, st, f):
        rigid_scatter(st["q"], self.pt_body, self.pt_r0, f, st["f_if"])

    def boundary_acceleration_bound(self, st):
        """Largest acceleration of a boundary point (µm/µs^2) at the current forces: per free
        body ``|a| + |alpha| r_max + omega^2 r_max`` (translation, angular acceleration and
        the centripetal part), r_max its farthest point from its centre; imposed DOFs 0."""
        if self.n_bodies == 0 or len(self.pt_body) == 0:
            return 0.0
        r = getattr(self, "_r_max", None)
        if r is None:
            r = self._r_max = np.zeros(self.n_bodies)
            np.maximum.at(r, self.pt_body, np.hypot(self.pt_r0[:, 0], self.pt_r0[:, 1]))
        f = st["f_if"] + st["f_ext"] + st["f_damp"]
        a = np.where(st["imposed"], 0.0, f / self.mass)
        w = st["u"][:, 2]
        return float(np.max(np.hypot(a[:, 0], a[:, 1]) + (np.abs(a[:, 2]) + w * w) * r))

    # ------------------------------------------------------------------------------
    def damping_rate(self):
        return max(float(self.damping.max()) if len(self.damping) else 0.0, self.damper_rate)

    dof_keys = ("u", "f_if")

    def dof_inv_mass(self, st):
        """(n_bodies, 3): 1/m, 1/m, 1/I; 0 on imposed DOFs (fixed, driven, frozen bodies)."""
        return np.where(st["imposed"], 0.0, 1.0 / self.mass)

    def omega2_contact(self, st, rec):
        """Largest eigenvalue of M^-1 K_contact over bodies, K built per body (3x3).

        Each candidate contact adds ``f k g g^T`` to the block of each rigid body it touches,
        g = (dir, r x dir) for the normal and the tangential spring; f = 1 + sqrt(w_other /
        w_self) splits the pair's stiffness between its two sides so that the sum of the
        blocks bounds the coupled stiffness (exact for a body on a fixed one and for equal
        bodies).  Imposed DOFs carry no mass in the estimate.
        """
        nb = self.n_bodies
        if nb == 0 or rec["count"] == 0:
            return 0.0
        kmat = np.zeros((nb, 3, 3))
        q = st["q"]
        for side in ("a", "b"):
            body = rec[f"{side}_body"]
            lb = self._lookup(body)
            m = lb >= 0
            if not np.any(m):
                continue
            k_loc = lb[m]
            f = rec[f"{side}_share"][m]
            r = rec["a_x" if side == "a" else "x_c"][m] - q[k_loc, :2]
            nrm = rec["normal"][m]
            tng = np.column_stack([-nrm[:, 1], nrm[:, 0]])
            for kk, dirn in ((rec["k_n"][m], nrm), (rec["k_t"][m], tng)):
                g = np.column_stack([dirn, r[:, 0] * dirn[:, 1] - r[:, 1] * dirn[:, 0]])
                contrib = (f * kk)[:, None, None] * g[:, :, None] * g[:, None, :]
                np.add.at(kmat, k_loc, contrib)
        minv_sqrt = np.where(self.imposed, 0.0, 1.0 / np.sqrt(self.mass))
        a = minv_sqrt[:, :, None] * kmat * minv_sqrt[:, None, :]
        return float(np.linalg.eigvalsh(a)[:, -1].max())

    @property
    def body_mass(self):
        """(n_bodies,) float: the mass of each body (`Component.body_mass`)."""
        return self.mass[:, 0]

    node_keys = ("q", "u", "f_if")

    def row_bodies(self):
        return np.asarray(self.body_index, np.int64)

    def describe_row(self, row):
        if row >= self.n_bodies:
            return f"{self.kind} row {row}"
        return f"body {self.body_names[row]!r}"

    def _lookup(self, global_body):
        """Local body index of each global one, -1 for the bodies of other components."""
        lut = self._local_of
        g = np.asarray(global_body, np.int64)
        inside = g < len(lut)
        return np.where(inside, lut[np.where(inside, g, 0)] if len(lut) else -1, -1)

    def energies(self, st):
        return float(0.5 * np.sum(self.mass * st["u"] ** 2)), 0.0

    def deactivate(self, st, global_bodies):
        """Freeze ejected bodies; returns the kinetic energy they carry away (µJ/m)."""
        k = self._lookup(np.asarray(global_bodies, np.int64))
        k = k[k >= 0]
        e = float(0.5 * np.sum(self.mass[k] * st["u"][k] ** 2))
        st["u"][k] = 0.0
        st["imposed"][k] = True
        return e

    def load_reactions(self, st, t):
        """(n_loads, 2) N/m: the force each load exerts on its body at time ``t``."""
        out = np.zeros((len(self.loads), 2))
        for j, ld in enumerate(self.loads):
            k = ld["body"]
            if ld["kind"] in ("fix", "velocity", "velocity_table"):
                for d in ld["comps"]:
                    out[j, d] = st["reaction"][k, d]
            elif ld["kind"] == "force":
                out[j] = [0.0 if c is None else c for c in ld["value"]]
            elif ld["kind"] == "force_table":
                out[j] = np.nan_to_num(eval_table(ld["table"], t)[0])
            elif ld["kind"] in ("damper", "damper_table"):
                out[j] = _damper_force(self._damper_c(ld, t), ld["dead_band"], st["u"][k, :2])
        return out

    @staticmethod
    def _damper_c(ld, t):
        """(2,) damping coefficients of a damper load at time t, N/m per m/s."""
        if ld["kind"] == "damper":
            return np.asarray(ld["value"], float)
        return eval_table(ld["table"], t)[0]


def _damper_force(c, band, v):
    """Force (2,) N/m of a damper of coefficients c (N/m per m/s) with a dead band (m/s) at
    velocity v (m/s): -c (|v| - band) sign(v) beyond the band, 0 within it."""
    excess = np.maximum(np.abs(v) - np.asarray(band), 0.0)
    return -np.asarray(c) * excess * np.sign(v)
