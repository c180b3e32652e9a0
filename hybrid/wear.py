"""The wear probe of the paper (section 3.1): damage and wear levels, roughness, ejection.

Definitions (docs/physics.md section 9; docs/case-format.md, ``[wear]``):

* The matrix is the ``[wear] group``; it lies above the debris, so its surface is the
  *lower* envelope of its grains' boundary segments, ``z(x) = -min y``, sampled at the bin
  centres ``(k + 1/2) L / m`` with a step of at most half the median boundary segment.
* A grain is **damaged** (D = 1 in the paper's h_d) when every cohesive bond it takes part
  in is broken: ``broken == bonds`` (``Interface.bond_counts``).  A grain with no bond at
  all (placed beyond ``bond_gap``, or in a scene without cohesive law) is damaged from the
  start: nothing holds it.  A cluster of grains still bonded to each other but to nothing
  else is not damaged (the definition is per grain, as in the paper).
* A damaged grain is **ejected** once its centre (the mean of its boundary points) is
  ``eject_distance`` away (µm, or ``"half-size"``: its equivalent radius sqrt(A / pi) at
  t = 0) from where it was when it was first found damaged.  The test runs every
  ``CHECK_EVERY`` steps, so the recorded start point and the ejection lag by at most
  ``CHECK_EVERY`` steps each: the distance travelled at ejection exceeds ``eject_distance``
  by at most ``2 |v| CHECK_EVERY dt`` (|v| the grain's speed), see docs/physics.md.
* An ejected grain is frozen (velocity 0, never moved again) and leaves the contact
  detection; the ledger's ``removed`` receives its kinetic energy and the stored normal
  energy of the contacts it leaves (their tangential springs are released as friction,
  as for any pair leaving the neighbour lists).  A meshfree grain's strain energy stays,
  constant, in ``elastic``.
* ``h_w``: ``z0 - mean_x z_w(x)``, z_w the surface of every grain not ejected; ``h_d``:
  ``z0 - mean_x z_d(x)``, z_d the surface of the grains neither ejected nor damaged; z0 is
  the mean of z_w at t = 0, so both start at 0 and grow into the matrix.  Where no counted
  grain covers an x, the surface is that of the bodies the grains are bonded to (the base,
  lower envelope), and where these do not cover x either, the back of the matrix at t = 0
  (``-max y`` of the group's boundary).  Since the damaged-free grains are a subset of the
  grains counted in h_w, ``z_d <= z_w`` at every sample and ``h_d >= h_w`` (see
  `check_levels`), as long as no grain lies behind the base's surface.
* Roughness Ra, Rq, Rsk, Rku: moments of z_w about its mean (`hybrid.roughness.moments`).
"""

import numpy as np

from .geometry import min_image
from .roughness import envelope, moments

__all__ = ["WearProbe", "check_levels", "CHECK_EVERY"]

CHECK_EVERY = 50  # steps between ejection checks


def _points(model, state):
    x = state.iface.get("x")
    return x if x is not None else model.interface.boundary_positions(state.comp)


class WearProbe:
    """Measures the ``/wear`` datasets of a run and ejects damaged grains (module docstring).

    Parameters
    ----------
    model : hybrid.model.Model
    state : hybrid.state.State
        At t = 0 for a new run (z0 and the back of the matrix are taken from it and kept in
        ``state.wear``, so that a checkpoint carries them).
    """

    def __init__(self, model, state):
        case = model.case
        self.group = model.group_names.index(case.wear["group"])
        self.eject = case.wear["eject_distance"]
        iface = model.interface
        self.period = iface.period or None
        bg = iface.body_group
        self.grains = np.flatnonzero(bg == self.group)
        self.is_grain = bg == self.group
        # fallback surface: bodies of groups bonded to the grains (the base)
        partners = set()
        for j in iface.czm_laws:
            ga, gb = (model.group_names.index(g) for g in case.contacts[j]["between"])
            if ga == self.group and gb != self.group:
                partners.add(gb)
            if gb == self.group and ga != self.group:
                partners.add(ga)
        self.partners = np.flatnonzero(np.isin(bg, list(partners)))
        seg_body = iface.pt_body[iface.seg[:, 0]]
        self.seg_grain = np.isin(seg_body, self.grains)
        self.seg_partner = np.isin(seg_body, self.partners)
        self.seg_body = seg_body
        # equivalent radius sqrt(A / pi) of every body, from its boundary at t = 0
        x = _points(model, state)
        a = x[iface.seg[:, 0]]
        d = x[iface.seg[:, 1]] - a
        if self.period:
            d[:, 0] = min_image(d[:, 0], self.period)
        area = 0.5 * np.bincount(seg_body, weights=a[:, 0] * d[:, 1] - a[:, 1] * d[:, 0],
                                 minlength=len(bg))
        w = state.wear  # the probe's memory lives in the state (checkpoints carry it)
        self.w = w
        if "radius" not in w:  # sizes of the t = 0 state (a resumed run reads them back)
            spacing = np.median(np.linalg.norm(d, axis=1)) if len(iface.seg) else 1.0
            w["radius"] = np.sqrt(np.abs(area) / np.pi)
            w["sample_step"] = np.array([0.5 * spacing])
        self.radius = w["radius"]
        self.step = float(w["sample_step"][0])
        if "removed" not in w:
            w["removed"] = np.zeros(len(bg), bool)
            w["broke_at"] = np.full((len(bg), 2), np.nan)
            w["z0"] = np.zeros(1)
            back = self._envelope(model, state, self.seg_grain, "top")
            w["z_back"] = -back if back is not None else np.array([np.nan])
            z = self.surface(model, state)
            w["z0"][0] = float(np.nanmean(z)) if np.any(np.isfinite(z)) else 0.0
            free = self.damaged(model, state)  # grains with no bond: damaged from t = 0
            w["broke_at"][free] = self._centres(model, state)[free]

    @property
    def removed(self):
        """(n_bodies,) bool: ejected bodies."""
        return self.w["removed"]

    @property
    def broke_at(self):
        """(n_bodies, 2) float, µm: centre of each grain when first found damaged (NaN)."""
        return self.w["broke_at"]

    @property
    def z0(self):
        """Mean of the initial surface profile, µm (the origin of h_w and h_d)."""
        return float(self.w["z0"][0])

    def damaged(self, model, state):
        """(n_bodies,) bool: grains of the group whose bonds are all broken (or that have
        none), ejected or not."""
        n, br = model.interface.bond_counts(state.iface)
        return self.is_grain & (br == n)

    def _centres(self, model, state):
        c = np.zeros((len(model.interface.body_group), 2))
        x = _points(model, state)
        b = model.interface.pt_body
        n = np.bincount(b, minlength=len(c)).astype(float)
        for d in range(2):
            c[:, d] = np.bincount(b, weights=x[:, d], minlength=len(c)) / np.maximum(n, 1)
        return c

    def _envelope(self, model, state, keep, side="bottom"):
        iface = model.interface
        if self.period is None or not len(iface.seg):
            return None
        x = _points(model, state)
        a = x[iface.seg[keep, 0]]
        d = x[iface.seg[keep, 1]] - a
        d[:, 0] = min_image(d[:, 0], self.period)
        return envelope(a, a + d, self.period, self.step, side, centred=True)[1]

    def surface(self, model, state, ignore_damaged=False):
        """Surface profile z(x) (µm, outward: toward the debris) at the sample points.

        ``ignore_damaged=False``: of every grain not ejected (h_w, roughness); ``True``: of
        the grains neither ejected nor damaged (h_d).  Holes are filled by the base, then by
        the back of the matrix at t = 0.  Returns ``[nan]`` for a scene not periodic in x.
        """
        keep = self.seg_grain & ~self.removed[self.seg_body]
        if ignore_damaged:
            keep &= ~self.damaged(model, state)[self.seg_body]
        z = self._envelope(model, state, keep)
        if z is None:
            return np.array([np.nan])
        if np.any(~np.isfinite(z)) and np.any(self.seg_partner):
            z = np.where(np.isfinite(z), z, self._envelope(model, state, self.seg_partner))
        zb = self.w.get("z_back")
        if zb is not None and len(zb) == len(z):
            z = np.where(np.isfinite(z), z, zb)
        return z

    def measure(self, model, state):
        """The ``/wear`` values of this frame (µm, dimensionless moments, ejected count)."""
        z = self.surface(model, state)
        zd = self.surface(model, state, ignore_damaged=True)
        mom = moments(z[np.isfinite(z)]) if np.sum(np.isfinite(z)) > 2 else \
            {"Ra": np.nan, "Rq": np.nan, "Rsk": np.nan, "Rku": np.nan}
        return {"h_w": self.z0 - _nanmean(z), "h_d": self.z0 - _nanmean(zd),
                "Ra": mom["Ra"], "Rq": mom["Rq"], "Rsk": mom["Rsk"], "Rku": mom["Rku"],
                "ejected": float(self.removed.sum())}

    def after_step(self, model, state):
        """Record where grains are first found damaged; eject those that moved far enough."""
        if state.step % CHECK_EVERY or not len(self.grains):
            return
        free = self.damaged(model, state) & ~self.removed
        if not np.any(free):
            return
        c = self._centres(model, state)
        new = free & np.isnan(self.broke_at[:, 0])
        self.broke_at[new] = c[new]
        d = c - self.broke_at
        if self.period:
            d[:, 0] = min_image(d[:, 0], self.period)
        limit = self.radius if self.eject == "half-size" else self.eject
        go = free & (np.hypot(d[:, 0], d[:, 1]) >= limit)
        if np.any(go):
            self._eject(model, state, np.flatnonzero(go))

    def _eject(self, model, state, bodies):
        done = []
        for ci, comp in enumerate(model.components):
            mine = bodies[np.isin(bodies, comp.body_index)]
            if len(mine):
                state.ledger["removed"] += comp.deactivate(state.comp[ci], mine)
                done.append(mine)
        if done:
            gone = np.concatenate(done)
            self.removed[gone] = True
            state.ledger["removed"] += model.interface.deactivate_bodies(state.iface, gone)
            if model.dt_contact_reach is not None and model.dt_mode == "auto":
                # the rebuild may list pairs the last estimate did not see: estimate again
                from .integrate import _choose_dt

                _choose_dt(model, state)


def _nanmean(z):
    return float(np.nanmean(z)) if np.any(np.isfinite(z)) else float("nan")


def check_levels(path, tol=1e-9):
    """Assert ``h_d >= h_w`` at every frame of a result file (``tol`` µm of round-off).

    Both levels are means over the same samples of ``z0 - z``, and the surface of the
    undamaged grains lies behind (``z_d <= z_w``) that of all grains at every sample, so
    a violation means a probe error (or a grain pushed behind the base's surface).  Does
    nothing for a file without ``/wear``.

    Raises
    ------
    AssertionError
        Naming the first frame where ``h_d < h_w - tol``, its time and both values.
    """
    import h5py

    with h5py.File(path, "r", swmr=True) as f:
        if "wear" not in f:
            return
        t = f["time"][:]
        h_w = f["wear/h_w"][:]
        h_d = f["wear/h_d"][:]
    bad = np.flatnonzero(h_d < h_w - tol * np.maximum(1.0, np.abs(h_w)))
    if len(bad):
        k = int(bad[0])
        raise AssertionError(f"{path}: h_d < h_w at frame {k} (t = {t[k]:.6g} us): "
                             f"h_d = {h_d[k]:.9g} um, h_w = {h_w[k]:.9g} um "
                             f"({len(bad)} frame(s) in all)")
