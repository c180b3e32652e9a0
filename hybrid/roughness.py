"""Surface profile of a set of polygons and its roughness moments.

The wear probe's use is docs/physics.md section 9; the initial roughness of a generated
sample, docs/generators.md.

The matrix lies above the debris, so the surface facing the debris is the *lower* envelope
of the grains: at each x, ``z(x) = -min y`` over every material point of every polygon
above that x (z points out of the matrix, toward the debris: protruding grains are peaks).
``side="top"`` gives the upper envelope ``z = max y`` of a body lying below its surface.
"""

import numpy as np

__all__ = ["envelope", "profile", "moments"]


def envelope(a, b, period, step, side="bottom", centred=False):
    """Envelope of the segments ``a -> b``, periodic in x, sampled every ``step`` or less.

    Parameters
    ----------
    a, b : (s, 2) float, µm
        End points of the segments; x may lie outside ``[0, period)`` (folded modulo the
        period), a segment is not cut at the period (``b`` minimum-imaged relative to ``a``).
    period : float, µm
    step : float, µm
        Largest sampling step.
    side : {"bottom", "top"}
        ``"bottom"``: ``z = -min y`` (lower envelope, outward for a body above its surface);
        ``"top"``: ``z = max y`` (upper envelope).
    centred : bool
        Samples at ``k dx`` (False) or at the bin centres ``(k + 1/2) dx`` (True), with
        ``dx = period / m``, ``m = ceil(period / step)``.

    Returns
    -------
    x : (m,) float, µm
    z : (m,) float, µm, NaN where no segment covers x (vertical segments cover nothing:
        their end points belong to the neighbouring segments)
    """
    if side not in ("bottom", "top"):
        raise ValueError(f"side must be 'bottom' or 'top', not {side!r}")
    L = float(period)
    m = int(np.ceil(L / step - 1e-12))
    dx = L / m
    s = 0.5 if centred else 0.0
    x = (np.arange(m) + s) * dx
    lo = np.minimum(a[:, 0], b[:, 0])
    hi = np.maximum(a[:, 0], b[:, 0])
    k0 = np.ceil(lo / dx - s - 1e-12).astype(np.int64)
    k1 = np.floor(hi / dx - s + 1e-12).astype(np.int64)
    cnt = np.maximum(k1 - k0 + 1, 0)
    cnt[hi - lo <= 0] = 0
    edge = np.repeat(np.arange(len(a)), cnt)
    first = np.repeat(np.cumsum(cnt) - cnt, cnt)
    k = k0[edge] + (np.arange(cnt.sum()) - first)
    xs = np.clip((k + s) * dx, lo[edge], hi[edge])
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
    z[~np.isfinite(z)] = np.nan
    return x, z


def profile(polygons, x_period, step, side="bottom"):
    """Periodic surface profile of ``polygons``: :func:`envelope` of their edges, from x = 0.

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
    a = np.concatenate([np.asarray(p, float) for p in polygons])
    b = np.concatenate([np.roll(np.asarray(p, float), -1, axis=0) for p in polygons])
    x, z = envelope(a, b, x_period, step, side)
    hole = np.isnan(z)
    if hole.any():
        raise ValueError(f"{int(np.sum(hole))} sample(s) of x are covered by no polygon")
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
