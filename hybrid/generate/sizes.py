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

__all__ = ["normalize_size", "quantile", "cdf", "mean_size", "stratified_sizes"]

_KINDS = ("lognormal", "bimodal", "table", "constant")


def _err(msg, where, key, value):
    from hybrid.errors import CaseError

    return CaseError(msg, file=where.get("file"), table=where.get("table"), key=key, value=value)


def _pos(spec, name, where, default=None, allow_zero=False):
    from hybrid.generate._keys import finite

    v = spec.get(name, default)
    if not finite(v):
        raise _err("must be a number", where, f"size.{name}", v)
    if v < 0 or (v == 0 and not allow_zero):
        raise _err("must be positive", where, f"size.{name}", v)
    return float(v)


def _lognormal_sigma(spec, where):
    if "cv" in spec and "sigma" in spec:
        raise _err("give cv or sigma, not both", where, "size.sigma", spec["sigma"])
    if "sigma" in spec:
        return _pos(spec, "sigma", where, allow_zero=True)
    cv = _pos(spec, "cv", where, allow_zero=True)
    return math.sqrt(math.log1p(cv * cv))  # (cv ** 2 raises OverflowError; cv * cv is inf)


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
    where : dict
        ``file`` and ``table`` for error messages.
    default_cv : float
        Coefficient of variation used when a lognormal gives neither cv nor sigma.

    Returns
    -------
    dict
        ``{"distribution": ..., parameters...}`` with every default filled in.
    """
    if not isinstance(spec, dict):
        raise _err("must be a table, e.g. { distribution = \"lognormal\", mean = 2.3 }", where, "size", spec)
    kind = spec.get("distribution", "lognormal")
    if kind not in _KINDS:
        raise _err(f"unknown distribution (expected one of {', '.join(_KINDS)})", where,
                   "size.distribution", kind)
    allowed = {
        "lognormal": {"distribution", "mean", "median", "cv", "sigma"},
        "bimodal": {"distribution", "modes", "sigma", "weights", "median"},
        "table": {"distribution", "sizes", "passing"},
        "constant": {"distribution", "value"},
    }[kind]
    for k in spec:
        if k not in allowed:
            raise _err(f"unknown key for a {kind} size distribution", where, f"size.{k}", spec[k])
    out = {"distribution": kind}
    if kind == "lognormal":
        if ("mean" in spec) == ("median" in spec):
            raise _err("a lognormal needs exactly one of mean or median", where, "size", spec)
        s = _lognormal_sigma({**{"cv": default_cv}, **spec} if "sigma" not in spec else spec, where)
        if "mean" in spec:
            mu = math.log(_pos(spec, "mean", where)) - 0.5 * s * s
        else:
            mu = math.log(_pos(spec, "median", where))
        out.update(mu=mu, sigma=s)
    elif kind == "constant":
        out.update(value=_pos(spec, "value", where))
    elif kind == "bimodal":
        modes = spec.get("modes")
        if not (isinstance(modes, (list, tuple)) and len(modes) == 2):
            raise _err("must be a list of two sizes (µm)", where, "size.modes", modes)
        modes = [_pos({"m": m}, "m", where) for m in modes]
        sig = spec.get("sigma", 0.4)
        sig = list(sig) if isinstance(sig, (list, tuple)) else [sig, sig]
        if len(sig) != 2:
            raise _err("must be one number or two", where, "size.sigma", spec.get("sigma"))
        sig = [_pos({"s": s}, "s", where) for s in sig]
        mus = [math.log(m) + s * s for m, s in zip(modes, sig)]  # mode of a lognormal: exp(mu - s^2)
        if "weights" in spec and "median" in spec:
            raise _err("give weights or median, not both", where, "size.median", spec["median"])
        if "median" in spec:
            med = _pos(spec, "median", where)
            w = _bimodal_weight_for_median(mus, sig, med)
            if w is None:
                raise _err("no mixture of these two modes has this median", where, "size.median", med)
            weights = [w, 1.0 - w]
        else:
            weights = spec.get("weights", [0.5, 0.5])
            if not (isinstance(weights, (list, tuple)) and len(weights) == 2):
                raise _err("must be two numbers", where, "size.weights", weights)
            weights = [_pos({"w": w}, "w", where, allow_zero=True) for w in weights]
            tot = sum(weights)
            if tot <= 0:
                raise _err("must not both be zero", where, "size.weights", weights)
            weights = [w / tot for w in weights]
        out.update(mu=mus, sigma=sig, weights=weights)
    else:  # table
        sizes, passing = spec.get("sizes"), spec.get("passing")
        ok = isinstance(sizes, (list, tuple)) and isinstance(passing, (list, tuple))
        if not ok or len(sizes) != len(passing) or len(sizes) < 2:
            raise _err("sizes and passing must be lists of the same length (at least 2)", where,
                       "size.sizes", sizes)
        s = np.array([_pos({"s": v}, "s", where) for v in sizes])
        p = np.array([_pos({"p": v}, "p", where, allow_zero=True) for v in passing])
        if np.any(np.diff(s) <= 0) or np.any(np.diff(p) < 0) or p[0] != 0.0 or p[-1] != 1.0:
            raise _err("sizes must increase and passing must rise from 0 to 1", where, "size.passing",
                       list(passing))
        out.update(sizes=s.tolist(), passing=p.tolist())
    with np.errstate(all="ignore"):
        m2 = mean_size(out, 2)
    if not (math.isfinite(m2) and m2 > 0):
        raise _err("the mean grain area of this distribution is not a finite positive number "
                   "(sizes or spread too large or too small)", where, "size", spec)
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
