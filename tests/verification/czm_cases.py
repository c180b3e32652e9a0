"""Case builders and measurements shared by the cohesion tests and benchmarks (not a test module).

Every case is a plain dict for ``hybrid.build_scene``.  A *pair* is two bodies, ``lo`` below
the line y = 0 and ``hi`` above it, of any two models, bonded (czm laws) or touching
(Mohr-Coulomb) along that line.  The whole pair can be rotated about the origin and shifted
in x (across the periodic seam when ``period`` is set) without changing its physics.
"""

import copy

import numpy as np

import hybrid
from hybrid.integrate import energies

__all__ = ["MATERIALS", "law", "pair_case", "rotate_case", "rigid_line_case", "body_sums",
           "pair_moment", "InterfaceWork", "bond_gaps", "contact_gaps", "run_steps", "ledger_error", "build"]

#: a stiff elastic solid (deformable bodies) and a rock (rigid bodies)
MATERIALS = {
    "solid": {"model": "linear-elastic", "E": 2.0e4, "nu": 0.3, "density": 2700.0},
    "rock": {"model": "rigid", "density": 2700.0},
}

#: law parameters of the pair tests, scaled to the deformable bodies: delta_lim = 1e-3 um
PAIR_LAW = {"k0": 1.0e5, "p_lim": 100.0, "delta_res": 4.0e-3, "p_res": 0.0, "bond_gap": 0.01}


def law(name, groups=("lo", "hi"), **kw):
    """A ``[[contacts]]`` entry of law ``name`` ("mohr-coulomb", "czm", "czm-fatigue")."""
    if name == "mohr-coulomb":
        d = {"between": list(groups), "law": name, "k_n": PAIR_LAW["k0"], "k_t": PAIR_LAW["k0"], "mu": 0.3}
    else:
        d = {"between": list(groups), "law": name, **PAIR_LAW, "after_break": {"mu": 0.3}}
        if name == "czm-fatigue":
            d.update({"dD_f": 2.0e-3, "p_f": 0.0, "fatigue_mode": "magnitude"})
    d.update(kw)
    return d


def _body(name, model, rect, spacing, velocity):
    b = {"name": name, "group": name, "model": model, "rectangle": list(rect), "node_spacing": spacing,
         "velocity": list(velocity), "material": "rock" if model == "rigid" else "solid"}
    if model == "fem":
        b["element"] = "P1"
    return b


def pair_case(lo_model, hi_model, law_name, v_hi=(0.0, 0.0), v_lo=(0.0, 0.0), width_lo=4.0,
              width_hi=3.0, height=1.0, spacing=0.25, duration=1.0, dt="auto", dt_safety=0.1,
              period=None, x0=0.0, **law_kw):
    """Two bodies touching along y = 0: ``lo`` = [x0 - w_lo/2, x0 + w_lo/2] x [-height, 0],
    ``hi`` = [x0 - w_hi/2, x0 + w_hi/2] x [0, height], initial velocities v_lo, v_hi (m/s).
    The hi body is the narrower one, so its bottom nodes are the node side of the pair."""
    lo = _body("lo", lo_model, [x0 - width_lo / 2, -height, x0 + width_lo / 2, 0.0], spacing, v_lo)
    hi = _body("hi", hi_model, [x0 - width_hi / 2, 0.0, x0 + width_hi / 2, height], spacing * 0.8, v_hi)
    run = {"duration": duration, "dt": dt, "dt_safety": dt_safety, "output_interval": duration}
    if period:
        run["periodic_x"] = period
    return {"run": run, "materials": copy.deepcopy(MATERIALS), "bodies": [lo, hi],
            "contacts": [law(law_name, **law_kw)]}


def _rot(p, c, s):
    return [c * p[0] - s * p[1], s * p[0] + c * p[1]]


def rotate_case(case, angle, mesh_dir=None):
    """The case rotated rigidly by ``angle`` (rad) about the origin: rectangles become
    polygons (rigid, meshfree) or rotated copies of their structured mesh written to
    ``mesh_dir`` (fem), velocities rotate."""
    case = copy.deepcopy(case)
    c, s = np.cos(angle), np.sin(angle)
    for b in case["bodies"]:
        x0, y0, x1, y1 = b.pop("rectangle")
        if b["model"] == "fem":
            import meshio

            from hybrid.fem.meshing import rectangle_mesh

            pts, cells = rectangle_mesh([x0, y0, x1, y1], b["node_spacing"], "triangle")
            rp = np.column_stack([c * pts[:, 0] - s * pts[:, 1], s * pts[:, 0] + c * pts[:, 1]])
            path = f"{mesh_dir}/{b['name']}.vtu"
            meshio.write(path, meshio.Mesh(np.column_stack([rp, np.zeros(len(rp))]), [("triangle", cells)]))
            b["mesh"] = path
        else:
            b["polygon"] = [_rot(p, c, s) for p in ([x0, y0], [x1, y0], [x1, y1], [x0, y1])]
        b["velocity"] = _rot(b.get("velocity", [0.0, 0.0]), c, s)
    return case


def rigid_line_case(L=10.0, spacing=1.0, law_name="czm", loads=(), fixed_lo=True, duration=1.0,
                    dt=1e-4, damping=0.0, **law_kw):
    """The issue's bond line: a rigid block of width L bonded on a wider fixed rigid block."""
    p = {"k0": 1e6, "p_lim": 800.0, "delta_res": 0.002, "p_res": 0.0, "bond_gap": 0.01}
    p.update(law_kw)
    ct = {"between": ["g", "g"], "law": law_name, **p, "after_break": {"mu": 0.3}}
    mats = {"rock": {"model": "rigid", "density": 2700.0, "damping": damping}}
    return {"run": {"duration": duration, "dt": dt, "output_interval": duration},
            "materials": mats,
            "bodies": [
                {"name": "low", "group": "g", "model": "rigid", "material": "rock",
                 "rectangle": [-0.5 * L, -L, 1.5 * L, 0.0], "node_spacing": spacing, "fixed": fixed_lo},
                {"name": "up", "group": "g", "model": "rigid", "material": "rock",
                 "rectangle": [0.0, 0.0, L, L], "node_spacing": spacing}],
            "contacts": [ct], "loads": list(loads)}


# ----------------------------------------------------------------------------------------
def body_sums(scene):
    """(n_bodies, 2) float, N/m: sum of the interface's boundary forces per body."""
    iface = scene.model.interface
    f = scene.state.iface["f"]
    nb = len(iface.body_group)
    return np.column_stack([np.bincount(iface.pt_body, weights=f[:, d], minlength=nb) for d in range(2)])


def _cross(r, f):
    return r[..., 0] * f[..., 1] - r[..., 1] * f[..., 0]


def pair_moment(scene, about):
    """Total moment (N/m·µm) about the point ``about`` of all interface forces, with the
    positions unwrapped to the image nearest ``about`` in a periodic scene."""
    iface = scene.model.interface
    x = scene.state.iface["x"].copy()
    P = iface.period
    r = x - np.asarray(about, float)
    if P > 0:
        r[:, 0] -= P * np.floor(r[:, 0] / P + 0.5)
    return float(np.sum(_cross(r, scene.state.iface["f"])))


def bond_gaps(scene):
    """Signed gap (µm) and unit tangent of every bond's node on its segment, from the
    positions (computed here, apart from the kernel)."""
    iface = scene.model.interface
    st = scene.state.iface
    x = st["x"]
    a = iface.seg[st["bond_seg"], 0]
    b = iface.seg[st["bond_seg"], 1]
    d = x[b] - x[a]
    r = x[st["bond_pt"]] - x[a]
    P = iface.period
    if P > 0:
        d[:, 0] -= P * np.floor(d[:, 0] / P + 0.5)
        r[:, 0] -= P * np.floor(r[:, 0] / P + 0.5)
    t = d / np.linalg.norm(d, axis=1)[:, None]
    return _cross(t, r) * -1.0, t  # gap > 0: the node lies on the right of a -> b (outside)


def contact_gaps(scene):
    """Gap (µm) and tangential force (N/m) of every active Mohr-Coulomb group."""
    st = scene.state.iface
    m = (st["grp_seg"] >= 0) & (st["grp_fn"] != 0.0)
    return st["grp_gap"][m], st["grp_ft"][m], st["grp_fn"][m]


class InterfaceWork:
    """Work done on the interface by the bodies, summed by the trapezoidal rule over steps:
    W = -sum 0.5 (f_i + f_{i+1}) . (x_{i+1} - x_i), all boundary points; compared with the
    change of the interface's stored energy plus its dissipation summed from the laws' own
    increments (damage, friction, damping)."""

    def __init__(self, scene):
        self.scene = scene
        st = scene.state.iface
        self.x = st["x"].copy()
        self.f = st["f"].copy()
        self.work = 0.0
        self.e0 = self.stored()
        self.d0 = self.dissipated()

    def stored(self):
        st = self.scene.state.iface
        e = float(st["energy"][0]) if "energy" in st else 0.0
        return e + (float(st["bond_energy"][0]) if "bond_energy" in st else 0.0)

    def dissipated(self):
        st = self.scene.state.iface
        d = float(st["diss"].sum()) if "diss" in st else 0.0
        return d + (float(st["bond_diss"][0]) if "bond_diss" in st else 0.0)

    def update(self):
        st = self.scene.state.iface
        dx = st["x"] - self.x
        P = self.scene.model.interface.period
        if P > 0:
            dx[:, 0] -= P * np.floor(dx[:, 0] / P + 0.5)
        self.work -= float(np.sum(0.5 * (self.f + st["f"]) * dx))
        self.x[:] = st["x"]
        self.f[:] = st["f"]

    def balance(self):
        """(work, stored change + dissipation, relative error against max |work|, stored, diss)."""
        ds = self.stored() - self.e0
        dd = self.dissipated() - self.d0
        rhs = ds + dd
        scale = max(abs(self.work), abs(ds), abs(dd), 1e-300)
        return self.work, rhs, (self.work - rhs) / scale, ds, dd


def run_steps(scene, n, dt=None, every=None, work=None):
    """Step ``n`` times, updating ``work`` (an InterfaceWork) and calling ``every(scene)``."""
    for _ in range(n):
        scene.step(1, dt)
        if work is not None:
            work.update()
        if every is not None:
            every(scene)


def ledger_error(scene):
    return energies(scene.model, scene.state)["error"]


build = hybrid.build_scene
