"""The three phases of a wear curve h_w(t) (paper Fig. 11): run-in, steady state, plateau.

Rule: the continuous piecewise-linear function with two breakpoints t1 < t2 that fits h_w(t)
best in least squares (breakpoints searched over at most ``MAX_CANDIDATES`` sample times,
every segment spanning at least ``MIN_SPAN`` of the run and three samples) has three
segments; the steepest is the core of the steady state, its slope s the reference rate.
The segments before it whose slopes are all below ``RATIO`` * s form the run-in (the wear
rate is negligible), the segments after it whose slopes are all below ``RATIO`` * s the
plateau (the rate falls again); the first segment that fails the test, and everything
between, belongs to the steady state.  The steady wear rate dh_w/dt is the slope of the
least-squares line over the steady span.  So a straight line gives one steady state and
neither run-in nor plateau; a run too short to reach the base gives a run-in and a steady
state and says "plateau not detected".  No wear at all (a total rise below 1e-9 µm, or a
steepest slope <= 0) detects nothing.
"""

import numpy as np

__all__ = ["detect_phases", "piecewise_fit", "RATIO", "MIN_SPAN", "MAX_CANDIDATES"]

RATIO = 0.3  # a side phase's rate is below this fraction of the steady rate
MIN_SPAN = 0.05  # every segment spans at least this fraction of the run
MAX_CANDIDATES = 120  # breakpoints are searched over at most this many sample times


def _design(t, bps):
    cols = [np.ones_like(t), t] + [np.maximum(t - b, 0.0) for b in bps]
    return np.column_stack(cols)


def _candidates(t, lo, hi):
    """Indices of sample times usable as breakpoints in (lo, hi), at most MAX_CANDIDATES."""
    span = t[-1] - t[0]
    k = np.flatnonzero((t - t[0] >= MIN_SPAN * span) & (t[-1] - t >= MIN_SPAN * span)
                       & (np.arange(len(t)) >= 2) & (np.arange(len(t)) <= len(t) - 3))
    k = k[(t[k] > lo) & (t[k] < hi)]
    if len(k) > MAX_CANDIDATES:
        k = k[np.unique(np.linspace(0, len(k) - 1, MAX_CANDIDATES).round().astype(int))]
    return k


def piecewise_fit(t, h, n_breaks):
    """Best continuous piecewise-linear least-squares fit with 0, 1 or 2 breakpoints.

    Parameters
    ----------
    t : (n,) float, µs, increasing
    h : (n,) float, µm
    n_breaks : {0, 1, 2}

    Returns
    -------
    breaks : list of float, µs
    slopes : list of float, µm/µs (n_breaks + 1 of them)
    sse : float, µm^2
    (``None`` when no breakpoint placement satisfies the span rules)
    """
    t = np.asarray(t, float)
    h = np.asarray(h, float)
    best = None
    if n_breaks == 0:
        pairs = [()]
    elif n_breaks == 1:
        pairs = [(t[i],) for i in _candidates(t, -np.inf, np.inf)]
    else:
        c = _candidates(t, -np.inf, np.inf)
        gap = MIN_SPAN * (t[-1] - t[0])
        pairs = [(t[i], t[j]) for a, i in enumerate(c) for j in c[a + 1:]
                 if t[j] - t[i] >= gap and np.count_nonzero((t > t[i]) & (t < t[j])) >= 2]
    for bps in pairs:
        A = _design(t, bps)
        coef, *_ = np.linalg.lstsq(A, h, rcond=None)
        sse = float(np.sum((A @ coef - h) ** 2))
        if best is None or sse < best[2] - 1e-15 * max(1.0, best[2]):
            best = (list(bps), list(np.cumsum(coef[1:])), sse)
    return best


def detect_phases(t, h):
    """Run-in, steady state and plateau of a wear curve (see the module docstring).

    Parameters
    ----------
    t : (n,) float, µs
    h : (n,) float, µm, h_w(t) (non-finite samples are dropped)

    Returns
    -------
    dict with
        ``run_in``, ``steady``, ``plateau`` : ``(t_start, t_end)`` µs or None (not detected);
        ``rate`` : float or None, µm/µs, the steady dh_w/dt (slope over the steady span);
        ``slopes`` : the three slopes of the two-breakpoint fit, µm/µs;
        ``notes`` : list of str, why a phase was not detected.
    """
    t = np.asarray(t, float)
    h = np.asarray(h, float)
    ok = np.isfinite(t) & np.isfinite(h)
    t, h = t[ok], h[ok]
    out = {"run_in": None, "steady": None, "plateau": None, "rate": None, "slopes": None, "notes": []}
    if len(t) < 9 or not t[-1] > t[0]:
        out["notes"].append(f"too few frames ({len(t)}) to detect phases")
        return out
    if np.ptp(h) < 1e-9 or h[-1] - h[0] < 1e-9:
        out["notes"].append("no wear: h_w does not rise")
        return out
    fit = piecewise_fit(t, h, 2)
    if fit is None:
        out["notes"].append(f"too few frames ({len(t)}) to detect phases")
        return out
    edges = [float(t[0])] + [float(b) for b in fit[0]] + [float(t[-1])]
    slopes = [float(v) for v in fit[1]]
    out["slopes"] = slopes
    j = int(np.argmax(slopes))
    s = slopes[j]
    if not s > 0:
        out["notes"].append("no wear: no segment of the fit rises")
        return out
    low = [v < RATIO * s for v in slopes]
    first = 0  # first steady segment
    while first < j and low[first]:
        first += 1
    last = len(slopes) - 1  # last steady segment
    while last > j and low[last]:
        last -= 1
    lo, hi = edges[first], edges[last + 1]
    if first > 0:
        out["run_in"] = (edges[0], lo)
    else:
        out["notes"].append(f"run-in not detected: the rate before the steady state is not below "
                            f"{RATIO:g} x its rate ({slopes[0]:.3g} vs {s:.3g} um/us)"
                            if j > 0 else "run-in not detected: the wear rate is highest from the start")
    if last < len(slopes) - 1:
        out["plateau"] = (hi, edges[-1])
    else:
        out["notes"].append(f"plateau not detected: the rate after the steady state is not below "
                            f"{RATIO:g} x its rate ({slopes[-1]:.3g} vs {s:.3g} um/us)"
                            if j < len(slopes) - 1 else "plateau not detected: the wear rate is highest at the end")
    m = (t >= lo - 1e-12) & (t <= hi + 1e-12)
    out["steady"] = (lo, hi)
    out["rate"] = float(np.polyfit(t[m], h[m], 1)[0])
    return out
