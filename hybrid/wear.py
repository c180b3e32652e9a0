"""The wear probe of the paper (section 3.1): damage and wear levels, roughness, ejection.

``h_w``: mean depth (over x) of the current surface of the matrix facing the debris,
counting every grain still in the system; ``h_d``: the same ignoring the grains that reached
D = 1 (all their bonds broken).  Depths are measured from the mean of the initial profile
into the matrix (both start at 0).  Where no grain covers an x, the surface is that of the
bodies the grains are bonded to (the base).  A grain whose bonds are all broken is ejected
once it has moved ``eject_distance`` from where it was when its last bond broke: it leaves
the contact detection, and its kinetic and elastic energy go to the ledger's ``removed``.
"""

import numpy as np

from .roughness import moments

__all__ = ["WearProbe", "profile_from_segments"]

CHECK_EVERY = 50  # steps between ejection checks


def profile_from_segments(a, b, period, step):
    """Lower envelope z(x) = -min y of segments a->b, periodic in x, sampled every <= step.

    Parameters
    ----------
    a, b : (s, 2) float, µm, end points (b already minimum-imaged relative to a)
    period : float, µm
    step : float, µm

    Returns
    -------
    x, z : (m,) float, µm, samples at the bin centres (k + 1/2) period / m; z is NaN where
        no segment covers x
    """
    m = int(np.ceil(period / step - 1e-12))
    dx = period / m
    # samples at bin centres: grain boundaries at round x (and their micro-gaps) fall between
    x = (np.arange(m) + 0.5) * dx
    lo = np.minimum(a[:, 0], b[:, 0])
    hi = np.maximum(a[:, 0], b[:, 0])
    k0 = np.ceil(lo / dx - 0.5 - 1e-12).astype(np.int64)
    k1 = np.floor(hi / dx - 0.5 + 1e-12).astype(np.int64)
    cnt = np.maximum(k1 - k0 + 1, 0)
    cnt[hi - lo <= 0] = 0
    edge = np.repeat(np.arange(len(a)), cnt)
    first = np.repeat(np.cumsum(cnt) - cnt, cnt)
    k = k0[edge] + (np.arange(cnt.sum()) - first)
    xs = np.clip((k + 0.5) * dx, lo[edge], hi[edge])
    t = (xs - a[edge, 0]) / (b[edge, 0] - a[edge, 0])
    y = a[edge, 1] + t * (b[edge, 1] - a[edge, 1])
    env = np.full(m, np.inf)
    np.minimum.at(env, np.mod(k, m), y)
    z = -env
    z[~np.isfinite(z)] = np.nan
    return x, z


def _points(model, state):
    x = state.iface.get("x")
    return x if x is not None else model.interface.boundary_positions(state.comp)


class WearProbe:
    """Measures the ``/wear`` datasets of a run and ejects detached grains."""

    def __init__(self, model, state):
        case = model.case
        self.group = model.group_names.index(case.wear["group"])
        self.eject = case.wear.get("eject_distance", 1.15)
        iface = model.interface
        self.period = iface.period or None
        bg = iface.body_group
        self.grains = np.flatnonzero(bg == self.group)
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
            d[:, 0] -= self.period * np.floor(d[:, 0] / self.period + 0.5)
        area = 0.5 * np.bincount(seg_body, weights=a[:, 0] * d[:, 1] - a[:, 1] * d[:, 0],
                                 minlength=len(bg))
        self.radius = np.sqrt(np.abs(area) / np.pi)
        spacing = np.median(np.linalg.norm(np.diff(_points(model, state)[iface.seg], axis=1)[:, 0], axis=1)) \
            if len(iface.seg) else 1.0
        self.step = 0.5 * spacing
        w = state.wear  # the probe's memory lives in the state (checkpoints carry it)
        self.w = w
        if "removed" not in w:
            w["removed"] = np.zeros(len(bg), bool)
            w["broke_at"] = np.full((len(bg), 2), np.nan)
            w["z0"] = np.zeros(1)
            z = self._profile(model, state, ignore_damaged=False)
            w["z0"][0] = float(np.nanmean(z)) if np.any(np.isfinite(z)) else 0.0

    @property
    def removed(self):
        return self.w["removed"]

    @property
    def broke_at(self):
        return self.w["broke_at"]

    @property
    def z0(self):
        return float(self.w["z0"][0])

    def _centres(self, model, state):
        c = np.zeros((len(model.interface.body_group), 2))
        x = _points(model, state)
        b = model.interface.pt_body
        n = np.bincount(b, minlength=len(c)).astype(float)
        for d in range(2):
            c[:, d] = np.bincount(b, weights=x[:, d], minlength=len(c)) / np.maximum(n, 1)
        return c

    def _profile(self, model, state, ignore_damaged):
        iface = model.interface
        if self.period is None or not len(iface.seg):
            return np.array([np.nan])
        keep = self.seg_grain & ~self.removed[self.seg_body]
        if ignore_damaged:
            n, br = iface.bond_counts(state.iface)
            damaged = (n > 0) & (br == n)
            keep &= ~damaged[self.seg_body]
        x = _points(model, state)
        a = x[iface.seg[keep, 0]]
        d = x[iface.seg[keep, 1]] - a
        d[:, 0] -= self.period * np.floor(d[:, 0] / self.period + 0.5)
        _, z = profile_from_segments(a, a + d, self.period, self.step)
        if np.any(~np.isfinite(z)) and np.any(self.seg_partner):
            pa = x[iface.seg[self.seg_partner, 0]]
            pd = x[iface.seg[self.seg_partner, 1]] - pa
            pd[:, 0] -= self.period * np.floor(pd[:, 0] / self.period + 0.5)
            _, zb = profile_from_segments(pa, pa + pd, self.period, self.step)
            z = np.where(np.isfinite(z), z, zb)
        return z

    def measure(self, model, state):
        """The ``/wear`` values of this frame (µm, dimensionless moments, ejected count)."""
        z = self._profile(model, state, ignore_damaged=False)
        zd = self._profile(model, state, ignore_damaged=True)
        mom = moments(z[np.isfinite(z)]) if np.sum(np.isfinite(z)) > 2 else \
            {"Ra": np.nan, "Rq": np.nan, "Rsk": np.nan, "Rku": np.nan}
        return {"h_w": self.z0 - float(np.nanmean(z)), "h_d": self.z0 - float(np.nanmean(zd)),
                "Ra": mom["Ra"], "Rq": mom["Rq"], "Rsk": mom["Rsk"], "Rku": mom["Rku"],
                "ejected": float(self.removed.sum())}

    def after_step(self, model, state):
        """Record where grains lose their last bond; eject those that moved far enough."""
        if state.step % CHECK_EVERY or not model.interface.has_bonds:
            return
        n, br = model.interface.bond_counts(state.iface)
        free = (n > 0) & (br == n) & ~self.removed
        free[np.setdiff1d(np.arange(len(free)), self.grains)] = False
        if not np.any(free):
            return
        c = self._centres(model, state)
        new = free & np.isnan(self.broke_at[:, 0])
        self.broke_at[new] = c[new]
        d = c - self.broke_at
        if self.period:
            d[:, 0] -= self.period * np.floor(d[:, 0] / self.period + 0.5)
        limit = self.radius if self.eject == "half-size" else self.eject
        go = free & (np.hypot(d[:, 0], d[:, 1]) >= limit)
        if np.any(go):
            self._eject(model, state, np.flatnonzero(go))

    def _eject(self, model, state, bodies):
        done = []
        for ci, comp in enumerate(model.components):
            if not hasattr(comp, "deactivate"):
                continue
            mine = bodies[np.isin(bodies, comp.body_index)]
            if len(mine):
                state.ledger["removed"] += comp.deactivate(state.comp[ci], mine)
                done.append(mine)
        if done:
            gone = np.concatenate(done)
            self.removed[gone] = True
            model.interface.deactivate_bodies(state.iface, gone)
