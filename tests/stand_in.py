"""A deformable stand-in body for testing the body protocol: a wheel truss of point masses.

Every boundary point is a DOF (like FEM nodes): springs join neighbours on the rim and each
node to the opposite one.  Plain numpy: it is test code, not a production component.
"""

import numpy as np

from hybrid.component import Component


class SpringWheel(Component):
    """One wheel; ``first_body`` and ``point_offset`` place it in a scene (see
    ``hybrid.scene.build_scene``'s ``extra_components``), ``threads`` is not used."""

    kind = "springs"
    deformable = True

    def __init__(self, center, radius, n, mass, k, velocity=(0.0, 0.0), group="wheel", *,
                 first_body=0, point_offset=0, threads=1):
        a = 2 * np.pi * np.arange(n) / n
        self.x0 = np.asarray(center) + radius * np.column_stack([np.cos(a), np.sin(a)])
        self.m = np.full(n, mass / n)
        self.k = k
        rim = np.column_stack([np.arange(n), (np.arange(n) + 1) % n])
        spokes = np.column_stack([np.arange(n // 2), np.arange(n // 2) + n // 2])
        self.springs = np.vstack([rim, spokes])
        self.rest = np.linalg.norm(self.x0[self.springs[:, 1]] - self.x0[self.springs[:, 0]], axis=1)
        self.body_index = np.full(1, first_body, np.int64)
        self.boundary_body = np.full(n, first_body, np.int64)
        self.point_offset = point_offset
        self.boundary_segments = rim.astype(np.int64)
        self.boundary_inv_mass = 1.0 / self.m
        self.boundary_rigid = np.zeros(n, bool)
        self.v0 = np.tile(np.asarray(velocity, float), (n, 1))
        self.body_groups = [group]
        self.body_names = ["wheel"]

    def init_state(self):
        n = len(self.m)
        return {"x": self.x0.copy(), "v": self.v0.copy(), "f": np.zeros((n, 2)), "work": np.zeros(2)}

    def kick(self, st, h, t):
        st["v"] += h * st["f"] / self.m[:, None]

    def drift(self, st, h, t):
        st["x"] += h * st["v"]

    def compute_forces(self, st, t):
        x = st["x"]
        i, j = self.springs[:, 0], self.springs[:, 1]
        d = x[j] - x[i]
        ln = np.linalg.norm(d, axis=1)
        fs = (self.k * (ln - self.rest) / ln)[:, None] * d
        f = st["f"]
        f[:] = 0.0
        np.add.at(f, i, fs)
        np.add.at(f, j, -fs)

    def boundary_kinematics(self, st, x_out, v_out):
        x_out[:] = st["x"]
        v_out[:] = st["v"]

    def add_boundary_forces(self, st, f):
        st["f"] += f

    def omega2_bulk(self):
        n = len(self.m)
        K = np.zeros((2 * n, 2 * n))
        for i, j in self.springs:
            d = self.x0[j] - self.x0[i]
            e = d / np.linalg.norm(d)
            kk = self.k * np.outer(e, e)
            for a, b, s in ((i, i, 1), (j, j, 1), (i, j, -1), (j, i, -1)):
                K[2 * a:2 * a + 2, 2 * b:2 * b + 2] += s * kk
        minv = np.repeat(1.0 / np.sqrt(self.m), 2)
        return float(np.linalg.eigvalsh(minv[:, None] * K * minv[None, :])[-1])

    def omega2_contact(self, st, rec):
        if rec["count"] == 0:
            return 0.0
        acc = np.zeros(len(self.m))
        off = self.point_offset
        for side, pts in (("a", [rec["a_point"]]), ("b", [rec["b_point0"], rec["b_point1"]])):
            for p in pts:
                loc = p - off
                m = (loc >= 0) & (loc < len(self.m))
                f = rec[f"{side}_share"][m]
                np.add.at(acc, loc[m], f * (rec["k_n"][m] + rec["k_t"][m]))
        return float(np.max(acc / self.m))

    def energies(self, st):
        x = st["x"]
        ln = np.linalg.norm(x[self.springs[:, 1]] - x[self.springs[:, 0]], axis=1)
        return (float(0.5 * np.sum(self.m[:, None] * st["v"] ** 2)),
                float(0.5 * self.k * np.sum((ln - self.rest) ** 2)))
