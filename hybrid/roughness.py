"""Surface profile of a set of polygons and its roughness moments (PHYSICS.md section 6).

The matrix lies above the debris, so the surface facing the debris is the *lower* envelope
of the grains: at each x, ``z(x) = -min y`` over every material point of every polygon
above that x (z points out of the matrix, toward the debris: protruding grains are peaks).
``side="top"`` gives the upper envelope ``z = max y`` of a body lying below its surface.
"""

import numpy as np

__all__ = ["profile", "moments"]


def profile(polygons, x_period, step, side="bottom"):
    """Periodic surface profile of ``polygons``, sampled every ``step`` or less.

    Parameters
    ----------
    polygons : list of (n_k, 2) float arrays, µm
        Closed polygons (first vertex not repeated), any orientation; vertices may lie
        outside ``[0, x_period)``: x is folded modulo the period.
    x_period : float
        µm, the period in x.
    step : float
        µm, largest sampling step (use at most node_spacing / 2).
    side : {"bottom", "top"}
        ``"bottom"``: the surface faces -y (z = -lowest y); ``"top"``: it faces +y.

    Returns
    -------
    x : (m,) float, µm, ``m = ceil(x_period / step)`` equally spaced samples from 0
    z : (m,) float, µm, outward height of the surface

    Raises
    ------
    ValueError
        If some sample x is covered by no polygon (the surface has a hole).
    """
    if side not in ("bottom", "top"):
        raise ValueError(f"side must be 'bottom' or 'top', not {side!r}")
    L = float(x_period)
    m = int(np.ceil(L / step - 1e-12))
    dx = L / m
    x = np.arange(m) * dx
    a = np.concatenate([np.asarray(p, float) for p in polygons])
    b = np.concatenate([np.roll(np.asarray(p, float), -1, axis=0) for p in polygons])
    lo = np.minimum(a[:, 0], b[:, 0])
    hi = np.maximum(a[:, 0], b[:, 0])
    k0 = np.ceil(lo / dx - 1e-12).astype(np.int64)
    k1 = np.floor(hi / dx + 1e-12).astype(np.int64)
    cnt = np.maximum(k1 - k0 + 1, 0)
    cnt[hi - lo <= 0] = 0  # vertical edges: their end points belong to the neighbouring edges
    edge = np.repeat(np.arange(len(a)), cnt)
    first = np.repeat(np.cumsum(cnt) - cnt, cnt)
    k = k0[edge] + (np.arange(cnt.sum()) - first)
    xs = np.clip(k * dx, lo[edge], hi[edge])
    t = (xs - a[edge, 0]) / (b[edge, 0] - a[edge, 0])
    y = a[edge, 1] + t * (b[edge, 1] - a[edge, 1])
    idx = np.mod(k, m)
    if side == "bottom":
        env = np.full(m, np.inf)
        np.minimum.at(env, idx, y)
        z = -env
    else:
        env = np.full(m, -np.inf)
        np.maximum.at(env, idx, y)
        z = env
    if not np.all(np.isfinite(z)):
        raise ValueError(f"{int(np.sum(~np.isfinite(z)))} sample(s) of x are covered by no polygon")
    return x, z


def moments(z):
    """Roughness moments of a profile about its mean.

    Parameters
    ----------
    z : (m,) float, µm

    Returns
    -------
    dict
        ``Ra`` (µm, mean absolute deviation), ``Rq`` (µm, standard deviation),
        ``Rsk = m3 / Rq^3`` and ``Rku = m4 / Rq^4`` (dimensionless; NaN for a flat profile).
    """
    z = np.asarray(z, float)
    zc = z - z.mean()
    ra = float(np.mean(np.abs(zc)))
    m2 = float(np.mean(zc * zc))
    rq = float(np.sqrt(m2))
    if m2 <= (1e-14 * max(1.0, float(np.max(np.abs(z))))) ** 2:
        return {"Ra": ra, "Rq": rq, "Rsk": float("nan"), "Rku": float("nan")}
    return {"Ra": ra, "Rq": rq, "Rsk": float(np.mean(zc ** 3) / rq ** 3), "Rku": float(np.mean(zc ** 4) / m2 ** 2)}
