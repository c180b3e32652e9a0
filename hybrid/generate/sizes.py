"""Grain-size distributions of the generators: lognormal, bimodal, table, constant.

A size is the equivalent diameter ``d = sqrt(4 A / pi)`` of a grain of area ``A`` (µm).
A distribution is a normalized dict (see :func:`normalize_size`) and is sampled through its
quantile function, so that a generator can draw *stratified* sizes: ``N`` grains take the
quantiles at ``(k + 1/2) / N`` and their histogram matches the target to sampling accuracy.
"""

import math

import numpy as np
from scipy.optimize import brentq
from scipy.special import ndtr, ndtri

from hybrid.case.check import as_real, check_keys, get_choice, get_real, get_vec2

__all__ = ["normalize_size", "quantile", "cdf", "mean_size", "stratified_sizes"]

_KINDS = ("lognormal", "bimodal", "table", "constant")
_KEYS = {
    "lognormal": ("distribution", "mean", "median", "cv", "sigma"),
    "bimodal": ("distribution", "modes", "sigma", "weights", "median"),
    "table": ("distribution", "sizes", "passing"),
    "constant": ("distribution", "value"),
}


def normalize_size(spec, where, default_cv):
    """Validate a ``size`` table and return its normalized form.

    Parameters
    ----------
    spec : dict
        ``{distribution = "lognormal", mean = m | median = m, cv = c | sigma = s}``,
        ``{distribution = "bimodal", modes = [d1, d2], sigma = [s1, s2] | s,
        weights = [w1, w2] | median = m}``,
        ``{distribution = "table", sizes = [...], passing = [...]}`` (cumulative number
        fraction passing, increasing from 0 to 1), or ``{distribution = "constant", value = d}``.
    where : hybrid.case.check.Where
        The size table's place (``generators[i].size``): errors name it and the key.
    default_cv : float
        Coefficient of variation used when a lognormal gives neither cv nor sigma.

    Returns
    -------
    dict
        ``{"distribution": ..., parameters...}`` with every default filled in.
    """
    w = where
    what = 'size distribution table, e.g. { distribution = "lognormal", mean = 2.3 }'
    check_keys(w, spec, spec if isinstance(spec, dict) else (), what=what)
    kind = get_choice(w, spec, "distribution", _KINDS, "lognormal")
    check_keys(w, spec, _KEYS[kind])
    out = {"distribution": kind}
    if kind == "lognormal":
        if ("mean" in spec) == ("median" in spec):
            w.fail("a lognormal needs exactly one of mean or median",
                   *(("median", spec["median"]) if "median" in spec else ()))
        if "cv" in spec and "sigma" in spec:
            w.fail("give cv or sigma, not both", "sigma", spec["sigma"])
        if "sigma" in spec:
            s = get_real(w, spec, "sigma", ge=0.0)
        else:
            cv = get_real(w, spec, "cv", float(default_cv), ge=0.0)
            s = math.sqrt(math.log1p(cv * cv))  # (cv ** 2 raises OverflowError; cv * cv is inf)
        if "mean" in spec:
            mu = math.log(get_real(w, spec, "mean", gt=0.0)) - 0.5 * s * s
        else:
            mu = math.log(get_real(w, spec, "median", gt=0.0))
        out.update(mu=mu, sigma=s)
    elif kind == "constant":
        out.update(value=get_real(w, spec, "value", gt=0.0))
    elif kind == "bimodal":
        modes = list(get_vec2(w, spec, "modes", gt=0.0))
        if isinstance(spec.get("sigma"), (list, tuple)):
            sig = list(get_vec2(w, spec, "sigma", gt=0.0))
        else:
            sig = 2 * [get_real(w, spec, "sigma", 0.4, gt=0.0)]
        mus = [math.log(m) + s * s for m, s in zip(modes, sig)]  # mode of a lognormal: exp(mu - s^2)
        if "weights" in spec and "median" in spec:
            w.fail("give weights or median, not both", "median", spec["median"])
        if "median" in spec:
            med = get_real(w, spec, "median", gt=0.0)
            wt = _bimodal_weight_for_median(mus, sig, med)
            if wt is None:
                w.fail("no mixture of these two modes has this median", "median", med)
            weights = [wt, 1.0 - wt]
        else:
            weights = list(get_vec2(w, spec, "weights", (0.5, 0.5), ge=0.0))
            tot = sum(weights)
            if tot <= 0:
                w.fail("must not both be zero", "weights", spec["weights"])
            weights = [wt / tot for wt in weights]
        out.update(mu=mus, sigma=sig, weights=weights)
    else:  # table
        check_keys(w, spec, _KEYS[kind], required=("sizes", "passing"))
        sizes, passing = spec["sizes"], spec["passing"]
        ok = isinstance(sizes, (list, tuple)) and isinstance(passing, (list, tuple))
        if not ok or len(sizes) != len(passing) or len(sizes) < 2:
            w.fail("sizes and passing must be lists of the same length (at least 2)", "sizes",
                   sizes)
        s = np.array([as_real(w, "sizes", v, gt=0.0) for v in sizes])
        p = np.array([as_real(w, "passing", v, ge=0.0) for v in passing])
        if np.any(np.diff(s) <= 0) or np.any(np.diff(p) < 0) or p[0] != 0.0 or p[-1] != 1.0:
            w.fail("sizes must increase and passing must rise from 0 to 1", "passing",
                   list(passing))
        out.update(sizes=s.tolist(), passing=p.tolist())
    with np.errstate(all="ignore"):
        m2 = mean_size(out, 2)
    if not (math.isfinite(m2) and m2 > 0):
        w.fail("the mean grain area of this distribution is not a finite positive number "
               "(sizes or spread too large or too small)", value=spec)
    return out


def _bimodal_weight_for_median(mus, sig, med):
    """Weight of the first mode that puts the mixture's median at ``med``, or None."""
    def f(w):
        return w * ndtr((math.log(med) - mus[0]) / sig[0]) + (1 - w) * ndtr((math.log(med) - mus[1]) / sig[1]) - 0.5

    if f(0.0) * f(1.0) > 0:
        return None
    if f(0.0) == 0.0 or f(1.0) == 0.0:
        return 0.0 if f(0.0) == 0.0 else 1.0
    return brentq(f, 0.0, 1.0, xtol=1e-15, rtol=4 * np.finfo(float).eps)


def cdf(spec, d):
    """Cumulative number fraction of sizes below ``d`` (µm), vectorised."""
    d = np.asarray(d, dtype=float)
    kind = spec["distribution"]
    if kind == "lognormal":
        if spec["sigma"] == 0:
            return (d >= math.exp(spec["mu"])).astype(float)
        return ndtr((np.log(np.maximum(d, 1e-300)) - spec["mu"]) / spec["sigma"])
    if kind == "constant":
        return (d >= spec["value"]).astype(float)
    if kind == "bimodal":
        ld = np.log(np.maximum(d, 1e-300))
        return sum(w * ndtr((ld - m) / s) for w, m, s in zip(spec["weights"], spec["mu"], spec["sigma"]))
    return np.interp(np.log(np.maximum(d, 1e-300)), np.log(spec["sizes"]), spec["passing"])


def quantile(spec, p):
    """Inverse of :func:`cdf`: sizes (µm) at probabilities ``p`` in (0, 1), vectorised."""
    p = np.asarray(p, dtype=float)
    kind = spec["distribution"]
    if kind == "lognormal":
        return np.exp(spec["mu"] + spec["sigma"] * ndtri(p))
    if kind == "constant":
        return np.full(p.shape, spec["value"])
    if kind == "table":
        s, q = np.log(spec["sizes"]), np.asarray(spec["passing"])
        keep = np.concatenate([[True], np.diff(q) > 0])  # flat stretches of the table have no quantile
        return np.exp(np.interp(p, q[keep], s[keep]))
    lo = min(m - 8 * s for m, s in zip(spec["mu"], spec["sigma"]))
    hi = max(m + 8 * s for m, s in zip(spec["mu"], spec["sigma"]))
    grid = np.linspace(lo, hi, 4001)
    c = cdf(spec, np.exp(grid))
    keep = np.concatenate([[True], np.diff(c) > 0])
    return np.exp(np.interp(p, c[keep], grid[keep]))


def mean_size(spec, power=1):
    """Mean of ``d**power`` (µm^power) under the distribution (``power=2`` for mean areas)."""
    p = (np.arange(20000) + 0.5) / 20000
    return float(np.mean(quantile(spec, p) ** power))


def stratified_sizes(spec, n, rng):
    """``n`` sizes (µm) at the quantiles ``(k + u_k) / n``, ``u_k`` uniform, in random order.

    One draw per stratum keeps the sample's histogram within one grain per stratum of the
    target while staying random.
    """
    p = (np.arange(n) + rng.uniform(0.05, 0.95, n)) / n
    d = quantile(spec, p)
    return d[rng.permutation(n)]
