"""Scaling numbers of the paper's section 2.4: v_t / v_w at set-up, the inertia number I.

Definitions (docs/physics.md section 9; docs/case-format.md, "Extensions to v1"):

* **workpiece**: the first rigid body, in ``[[loads]]`` order, whose ``velocity`` or
  ``velocity_table`` load imposes an x-component that is not zero everywhere; ``v_t`` is
  that x-component (``velocity``) or its last row (``velocity_table``), and ``v_t(t)`` the
  imposed value at time t (sliding while it is not 0).
* **v_w** = sqrt(E / rho) of the matrix (the ``[wear] group``): the paper's Eq. 4 and
  Table 3 use E itself (5 m/s / sqrt(211000 MPa / 8900) = 1.03e-3; 50 m/s over E = 2110 MPa:
  0.103), not the plane-strain modulus nor the P-wave modulus.  With several materials, the
  smallest v_w (the largest ratio); a rigid matrix has no wave speed (NaN).
* **debris**: the ``[wear] debris`` group, else a group named ``"debris"``, else the one
  group of rigid bodies that has contact laws with both the matrix and the workpiece.
* **layer**: the debris bodies whose centre lies between the workpiece's surface (mean of
  its upper envelope) and the matrix surface (mean of the wear probe's h_w profile; the
  matrix is above the debris, as in the wear probe); ``h`` = their distance.
* **shear rate**: the layer is cut into ``max(2, floor(h / d))`` bins of equal height; in
  each non-empty bin the mass-weighted mean y and v_x of its bodies; gamma_dot is the
  least-squares slope of v_x against y over the bins (at least 2), in absolute value, 1/µs.
* ``I = gamma_dot d / sqrt(p / rho_d)``, d the median equivalent diameter 2 sqrt(A / pi) of
  the debris bodies, rho_d their density, p the workpiece's normal load (the y-components
  of its ``force`` / ``force_table`` loads; without one, the y contact force on it)
  divided by the period.  ``I_nominal`` uses ``|v_t(t)| / h``.  Both are NaN while the
  workpiece does not slide or the layer has fewer than two bins with bodies.

A `ScalingWarning` is emitted when v_t / v_w > 0.3 at set-up, and once per run when the
measured I leaves the dense-flow range 1e-3..1e-1 during sliding: above 1e-1 at any frame,
below 1e-3 once it has been inside (a layer set in motion from rest passes through small I
first; a run that never reaches the range shows it in ``hybrid info``).  The per-frame
numbers are computed when a frame is written to a result file.
"""

import math
import warnings

import numpy as np

from .tables import eval_table, table_arrays
from .units import DENSITY

__all__ = ["ScalingProbe", "ScalingWarning", "wave_speed", "inertia_number", "shear_rate",
           "find_workpiece", "find_debris", "read_scaling", "summary_lines", "DENSE_FLOW", "MAX_SPEED_RATIO"]

DENSE_FLOW = (1e-3, 1e-1)  # range of I of dense granular flow
MAX_SPEED_RATIO = 0.3  # v_t / v_w above which a warning is emitted
FRAME_KEYS = ("shear_rate", "inertia_number", "inertia_number_nominal", "layer_thickness",
              "pressure", "sliding_velocity")


class ScalingWarning(UserWarning):
    """A scaling number of the paper's section 2.4 is outside its range."""


def wave_speed(E, density):
    """Bulk wave speed sqrt(E / rho), m/s, from E in MPa and rho in kg/m^3."""
    return math.sqrt(E * 1e6 / density)


def inertia_number(rate, d, p, density):
    """I = gamma_dot d / sqrt(p / rho).

    Parameters
    ----------
    rate : float, 1/µs (shear rate)
    d : float, µm (grain diameter)
    p : float, MPa (pressure)
    density : float, kg/m^3

    gamma_dot d is in µm/µs = m/s, sqrt(p / rho) in m/s.
    """
    if not (p > 0 and np.isfinite(rate)):
        return float("nan")
    return float(rate * d / math.sqrt(p * 1e6 / density))


def shear_rate(y, vx, lo, hi, n_bins, weight=None):
    """Least-squares slope of v_x against y over bins of a layer, 1/µs.

    Parameters
    ----------
    y : (n,) float, µm, body centres
    vx : (n,) float, m/s
    lo, hi : float, µm, the layer (bodies outside are ignored)
    n_bins : int, bins of equal height between lo and hi
    weight : (n,) float, optional, body masses for the bin means (default equal)

    Returns
    -------
    float
        The slope d v_x / d y (signed), NaN with fewer than two non-empty bins.
    """
    y = np.asarray(y, float)
    vx = np.asarray(vx, float)
    w = np.ones_like(y) if weight is None else np.asarray(weight, float)
    inside = (y > lo) & (y < hi)
    if not hi > lo or inside.sum() < 2:
        return float("nan")
    k = np.minimum(((y[inside] - lo) / (hi - lo) * n_bins).astype(np.int64), n_bins - 1)
    wb = np.bincount(k, weights=w[inside], minlength=n_bins)
    full = wb > 0
    if full.sum() < 2:
        return float("nan")
    yb = np.bincount(k, weights=(w * y)[inside], minlength=n_bins)[full] / wb[full]
    vb = np.bincount(k, weights=(w * vx)[inside], minlength=n_bins)[full] / wb[full]
    yc = yb - yb.mean()
    return float(np.sum(yc * (vb - vb.mean())) / np.sum(yc * yc))


def find_workpiece(model):
    """(body name, load index) of the sliding workpiece, or None (module docstring)."""
    rigid = model.component("rigid")
    if rigid is None:
        return None
    for k, ld in enumerate(model.case.loads):
        if ld["body"] not in rigid.body_names:
            continue
        if ld["kind"] == "velocity" and ld["value"][0] not in (None, 0.0):
            return ld["body"], k
        if ld["kind"] == "velocity_table" and ld["value"][0][1] is not None \
                and any(r[1] != 0.0 for r in ld["value"]):
            return ld["body"], k
    return None


def find_debris(model, workpiece):
    """The debris group (module docstring), or None."""
    case = model.case
    matrix = case.wear["group"]
    wp_group = model.bodies[model.body_names.index(workpiece)]["group"]
    given = case.wear.get("debris")
    if given is not None:
        return given
    groups = set(model.group_names) - {matrix, wp_group}
    if "debris" in groups:
        return "debris"
    pairs = [set(c["between"]) for c in case.contacts]
    found = [g for g in sorted(groups) if {g, matrix} in pairs and {g, wp_group} in pairs]
    return found[0] if len(found) == 1 else None


class ScalingProbe:
    """Set-up numbers and per-frame inertia numbers; writes ``/scaling`` (module docstring).

    Build with `ScalingProbe.build`, which returns None when the scene lacks a matrix
    (``[wear]``), a sliding workpiece or a group of rigid debris.
    """

    @classmethod
    def build(cls, model, state, wear):
        """The probe of a scene, or None.  Warns when v_t / v_w > `MAX_SPEED_RATIO`."""
        if wear is None or model.case.wear is None or not wear.period:
            return None
        wp = find_workpiece(model)
        if wp is None:
            return None
        debris = find_debris(model, wp[0])
        rigid = model.component("rigid")
        bodies = model.bodies
        members = [gi for gi, b in enumerate(bodies) if b["group"] == debris]
        lut = {int(g): k for k, g in enumerate(rigid.body_index)}
        if not members or any(g not in lut for g in members):
            return None
        self = cls()
        self.model = model
        self.wear = wear
        self.workpiece, self.load = wp
        self.debris = debris
        self.debris_local = np.array([lut[g] for g in members], np.int64)
        self.wp_local = lut[model.body_names.index(self.workpiece)]
        ld = model.case.loads[self.load]
        self.table = table_arrays(ld["value"]) if ld["kind"] == "velocity_table" else None
        self.v_t = float(ld["value"][-1][1] if self.table is not None else ld["value"][0])
        area = rigid.area[self.debris_local]
        mass = rigid.mass[self.debris_local, 0]
        self.debris_mass = mass
        self.d = float(np.median(2 * np.sqrt(area / np.pi)))
        self.d_mean = float(np.mean(2 * np.sqrt(area / np.pi)))
        self.rho_d = float(mass.sum() / area.sum() / DENSITY)
        self.force_loads = [k for k, l in enumerate(model.case.loads)
                            if l["body"] == self.workpiece and l["kind"] in ("force", "force_table")]
        iface = model.interface
        self.wp_seg = iface.pt_body[iface.seg[:, 0]] == model.body_names.index(self.workpiece)
        # the matrix's wave speed: the softest deformable material of the wear group
        mats = {b["material"] for b in bodies if b["group"] == model.case.wear["group"]}
        speeds = [(wave_speed(m["E"], m["density"]), m["E"], m["density"])
                  for m in (model.case.materials[n] for n in sorted(mats)) if m.get("E")]
        self.v_w, self.E, self.rho_m = min(speeds) if speeds else (float("nan"),) * 3
        self.ratio = abs(self.v_t) / self.v_w
        self.warned = False
        self.was_inside = False
        if self.ratio > MAX_SPEED_RATIO:
            warnings.warn(f"v_t / v_w = {self.ratio:.3g} exceeds {MAX_SPEED_RATIO:g} (v_t = {self.v_t:g} m/s, "
                          f"v_w = sqrt(E / rho) = {self.v_w:.4g} m/s): the sliding is not slow next to the "
                          "matrix's waves (paper section 2.4)", ScalingWarning, stacklevel=2)
        return self

    def setup_attrs(self):
        """The set-up numbers (the ``/scaling`` attributes)."""
        return {"workpiece": self.workpiece, "debris_group": self.debris, "v_t": self.v_t,
                "v_w": self.v_w, "v_t_over_v_w": self.ratio, "matrix_E": self.E,
                "matrix_density": self.rho_m, "debris_diameter": self.d,
                "debris_diameter_mean": self.d_mean, "debris_density": self.rho_d,
                "dense_flow_range": np.array(DENSE_FLOW)}

    def sliding_velocity(self, t):
        """Imposed x-velocity of the workpiece at time t, m/s."""
        if self.table is None:
            return self.v_t
        return float(eval_table(self.table, t)[0][0])

    def values(self, state, reactions):
        """The per-frame numbers (`FRAME_KEYS`) of this state."""
        model = self.model
        period = self.wear.period
        rigid = model.component("rigid")
        cs = state.comp[model.components.index(rigid)]
        z = self.wear.surface(model, state)
        y_matrix = -float(np.nanmean(z)) if np.any(np.isfinite(z)) else float("nan")
        top = self.wear._envelope(model, state, self.wp_seg, "top")
        y_wp = float(np.nanmean(top)) if top is not None and np.any(np.isfinite(top)) else float("nan")
        h = y_matrix - y_wp
        if self.force_loads:
            fy = float(sum(reactions[k][1] for k in self.force_loads))
        else:
            fy = float(cs["f_if"][self.wp_local, 1])
        p = abs(fy) / period
        v = self.sliding_velocity(state.t)
        out = dict.fromkeys(FRAME_KEYS, float("nan"))
        out.update(layer_thickness=h if h > 0 else float("nan"), pressure=p, sliding_velocity=v)
        if not h > 0:
            return out
        q, u = cs["q"][self.debris_local], cs["u"][self.debris_local]
        n_bins = max(2, int(h // self.d))
        rate = abs(shear_rate(q[:, 1], u[:, 0], y_wp, y_matrix, n_bins, self.debris_mass))
        out["shear_rate"] = rate
        if v != 0.0:
            out["inertia_number"] = inertia_number(rate, self.d, p, self.rho_d)
            out["inertia_number_nominal"] = inertia_number(abs(v) / h, self.d, p, self.rho_d)
            i = out["inertia_number"]
            inside = DENSE_FLOW[0] <= i <= DENSE_FLOW[1]
            self.was_inside |= inside
            # leaving the range: above it at any time, below it once the flow has been dense
            # (a layer set in motion from rest passes through small I first)
            if not self.warned and (i > DENSE_FLOW[1] or (self.was_inside and i < DENSE_FLOW[0])):
                self.warned = True
                warnings.warn(f"inertia number I = {i:.3g} at t = {state.t:.4g} us is outside the dense-flow "
                              f"range {DENSE_FLOW[0]:g}..{DENSE_FLOW[1]:g} (shear rate {rate:.3g} /us, "
                              f"d = {self.d:.3g} um, p = {p:.3g} MPa; warned once per run)",
                              ScalingWarning, stacklevel=2)
        return out

    # result file ----------------------------------------------------------------
    def create(self, f):
        """``/scaling`` attributes and empty (0,) datasets (before SWMR mode)."""
        g = f.create_group("scaling")
        for k, v in self.setup_attrs().items():
            g.attrs[k] = v
        for k in FRAME_KEYS:
            g.create_dataset(k, (0,), maxshape=(None,), dtype="f8", chunks=(256,))

    def frame(self, f, state, reactions):
        """Append this frame's numbers to ``/scaling``."""
        vals = self.values(state, reactions)
        for k in FRAME_KEYS:
            ds = f[f"scaling/{k}"]
            n = ds.shape[0]
            ds.resize(n + 1, axis=0)
            ds[n] = vals[k]


def read_scaling(path):
    """The ``/scaling`` numbers of a result file: attrs and per-frame arrays, or None."""
    import h5py

    with h5py.File(path, "r", swmr=True) as f:
        if "scaling" not in f:
            return None
        g = f["scaling"]
        out = {"attrs": dict(g.attrs)}
        for k in FRAME_KEYS:
            out[k] = g[k][:]
    return out


def summary_lines(path):
    """Lines for ``hybrid info``: the set-up numbers and the inertia numbers over the run."""
    r = read_scaling(path)
    if r is None:
        return []
    a = r["attrs"]
    v_w = f"{a['v_w']:.4g} m/s (E {a['matrix_E']:g} MPa, rho {a['matrix_density']:g} kg/m^3)" \
        if np.isfinite(a["v_w"]) else "undefined (rigid matrix)"
    lines = [f"scaling         v_t {a['v_t']:g} m/s ({a['workpiece']}), v_w = sqrt(E/rho) {v_w}, "
             f"v_t/v_w {a['v_t_over_v_w']:.3g}",
             f"debris          group {a['debris_group']}: d {a['debris_diameter']:.4g} um (median; mean "
             f"{a['debris_diameter_mean']:.4g}), rho_d {a['debris_density']:g} kg/m^3"]
    for key, name in (("inertia_number", "measured"), ("inertia_number_nominal", "nominal v_t/h")):
        v = r[key][np.isfinite(r[key])]
        if len(v):
            lines.append(f"inertia number  {name}: median {np.median(v):.3g}, range {v.min():.3g}..{v.max():.3g} "
                         f"over {len(v)} frames (dense flow {DENSE_FLOW[0]:g}..{DENSE_FLOW[1]:g})")
        else:
            lines.append(f"inertia number  {name}: not defined in any frame")
    return lines
