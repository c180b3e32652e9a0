"""Power-law fits of a sweep's steady wear rate, rate = a x^b (paper Fig. 19).

Least squares on ``ln rate = ln a + b ln x`` over the points with a positive steady rate;
R^2 of that regression, and the 95 % confidence interval of the exponent from Student's t
with n - 2 degrees of freedom.  Points without a rate (failed, no wear, no steady phase)
are left out, each with its reason.
"""

import math
import os

__all__ = ["fit_power_law", "fit_summary", "read_summary_csv", "plot_fits", "write_fits", "PAPER", "RATE"]

#: the steady-rate column of a sweep's summary.csv
RATE = "steady_rate_um_per_us"
#: the paper's fits (Fig. 19): x column -> (prefactor, exponent, what), rate in µm/µs
PAPER = {"p_lim": (93.57, -1.066, "p_lim in MPa"), "dD_f": (2.099, 0.4363, "dD_f in 1/MPa")}


def fit_power_law(x, y, level=0.95):
    """Fit ``y = a x^b`` by least squares in log-log.

    Parameters
    ----------
    x, y : (n,) float, positive
    level : float, confidence level of the exponent's interval

    Returns
    -------
    dict: ``n``, ``prefactor`` a, ``exponent`` b, ``r2`` (of the log-log regression),
    ``exponent_se``, ``exponent_ci`` (low, high) (NaN for n < 3: no degrees of freedom
    left), ``prefactor_ci`` (low, high) likewise.

    Raises
    ------
    ValueError
        Fewer than 2 points, a non-positive value, or all x equal.
    """
    import numpy as np
    from scipy import stats

    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if len(x) != len(y) or len(x) < 2:
        raise ValueError(f"a power-law fit needs at least 2 points, got {len(x)}")
    if np.any(~(x > 0)) or np.any(~(y > 0)) or not np.all(np.isfinite(x * y)):
        raise ValueError("a power-law fit needs finite, positive x and y")
    lx, ly = np.log(x), np.log(y)
    sxx = float(np.sum((lx - lx.mean()) ** 2))
    if sxx == 0:
        raise ValueError("a power-law fit needs at least two different x")
    n = len(x)
    b = float(np.sum((lx - lx.mean()) * (ly - ly.mean())) / sxx)
    c = float(ly.mean() - b * lx.mean())
    res = ly - (c + b * lx)
    sst = float(np.sum((ly - ly.mean()) ** 2))
    sse = float(np.sum(res ** 2))
    r2 = 1.0 - sse / sst if sst > 0 else 1.0
    nan = math.nan
    out = {"n": n, "prefactor": math.exp(c), "exponent": b, "r2": r2, "exponent_se": nan,
           "exponent_ci": (nan, nan), "prefactor_ci": (nan, nan)}
    if n >= 3:
        s2 = sse / (n - 2)
        se_b = math.sqrt(s2 / sxx)
        se_c = math.sqrt(s2 * (1.0 / n + lx.mean() ** 2 / sxx))
        q = float(stats.t.ppf(0.5 + level / 2, n - 2))
        out["exponent_se"] = se_b
        out["exponent_ci"] = (b - q * se_b, b + q * se_b)
        out["prefactor_ci"] = (math.exp(c - q * se_c), math.exp(c + q * se_c))
    return out


def read_summary_csv(path):
    """The rows of a sweep's summary.csv (dicts of str) and its parameter columns."""
    import csv

    if not os.path.isfile(path):
        raise FileNotFoundError(path)
    with open(path, newline="") as fh:
        r = csv.DictReader(fh)
        rows = list(r)
        cols = r.fieldnames or []
    if "name" not in cols or "status" not in cols or RATE not in cols:
        from ..errors import CaseError

        raise CaseError(f"not a sweep summary (needs the columns name, status, {RATE})", path)
    params = cols[1:cols.index("status")]
    return rows, params


def _float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def fit_summary(path, x=None):
    """Fit one summary.csv's steady rate against its parameter column ``x``.

    Parameters
    ----------
    path : str, summary.csv of `hybrid.sweep.run_sweep`
    x : str, optional, the parameter column (default: the first one)

    Returns
    -------
    dict: ``summary``, ``x``, ``points`` (list of (name, x, rate) used), ``left_out`` (list
    of (name, x, reason)), ``fit`` (`fit_power_law`'s dict, or None with ``message``), and
    ``paper`` ((a, b) or None).
    """
    from ..errors import CaseError

    rows, params = read_summary_csv(path)
    if x is None:
        if not params:
            raise CaseError("no parameter column to fit against", path)
        x = params[0]
    if x not in params:
        raise CaseError(f"no parameter column {x!r} (columns: {', '.join(params) or 'none'})", path, None, "--x", x)
    used, left = [], []
    for r in rows:
        xv, rate = _float(r[x]), _float(r[RATE])
        if r["status"] == "failed":
            left.append((r["name"], xv, f"failed: {r.get('error') or 'no error text'}"))
        elif r["status"] not in ("done", "skipped"):
            left.append((r["name"], xv, "missing: not run" if r["status"] == "missing"
                         else f"{r['status']}: not run to its end"))
        elif not math.isfinite(rate):
            left.append((r["name"], xv, f"{r.get('wear_status') or 'no rate'}: {r.get('wear_note') or ''}".rstrip(": ")))
        elif rate <= 0:
            left.append((r["name"], xv, f"steady rate {rate:.3g} um/us <= 0: not on a power law"))
        elif not xv > 0:
            left.append((r["name"], xv, f"{x} = {r[x]} is not positive"))
        else:
            used.append((r["name"], xv, rate))
    out = {"summary": path, "x": x, "points": used, "left_out": left, "fit": None, "message": "",
           "paper": PAPER[x][:2] if x in PAPER else None}
    if len({p[1] for p in used}) < 2:
        out["message"] = (f"no fit: {len(used)} point(s) with a steady wear rate "
                          f"(at least 2 different {x} are needed)")
    else:
        out["fit"] = fit_power_law([p[1] for p in used], [p[2] for p in used])
        if len(used) < 3:
            out["message"] = "2 points: the line through them, no R^2 or interval (n - 2 = 0)"
    return out


def write_fits(fits, path):
    """fit.csv: one row per fit (x, n, prefactor, exponent and its 95 % interval, R^2, the
    paper's prefactor and exponent, the points left out)."""
    import csv

    cols = ["summary", "x", "n_points", "prefactor", "prefactor_ci_low", "prefactor_ci_high", "exponent",
            "exponent_ci_low", "exponent_ci_high", "r2", "paper_prefactor", "paper_exponent",
            "message", "left_out"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for f in fits:
            ft = f["fit"] or {}
            pa = f["paper"] or (None, None)
            nan = math.nan
            w.writerow([f["summary"], f["x"], len(f["points"]), ft.get("prefactor", nan),
                        *(ft.get("prefactor_ci", (nan, nan))), ft.get("exponent", nan),
                        *(ft.get("exponent_ci", (nan, nan))), ft.get("r2", nan),
                        "" if pa[0] is None else pa[0], "" if pa[1] is None else pa[1], f["message"],
                        "; ".join(f"{n} ({reason})" for n, _, reason in f["left_out"])])
    return path


def plot_fits(fits, path):
    """One log-log panel per fit, like the paper's Fig. 19: the points, the fitted line,
    the paper's line, and the points left out marked along the bottom axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, len(fits), figsize=(5.6 * len(fits), 4.6), squeeze=False)
    for ax, f in zip(axes[0], fits):
        x = f["x"]
        xs = [p[1] for p in f["points"]] + [p[1] for p in f["left_out"] if p[1] > 0]
        if f["paper"] is not None or xs:
            lo, hi = (min(xs), max(xs)) if xs else (1.0, 10.0)
            grid = np.geomspace(lo / 1.5, hi * 1.5, 50)
        if f["points"]:
            ax.loglog([p[1] for p in f["points"]], [p[2] for p in f["points"]], "o", color="tab:blue",
                      ms=7, label="this model (steady rate)", zorder=3)
        ft = f["fit"]
        if ft is not None:
            ci = ft["exponent_ci"]
            band = f" [{ci[0]:.3g}, {ci[1]:.3g}]" if math.isfinite(ci[0]) else ""
            r2 = f", R² {ft['r2']:.3f}" if ft["n"] >= 3 else ""
            ux = [p[1] for p in f["points"]]
            inside = np.geomspace(min(ux), max(ux), 20)
            ax.loglog(inside, ft["prefactor"] * inside ** ft["exponent"], "-", color="tab:blue",
                      label=f"fit {ft['prefactor']:.4g} {x}^{ft['exponent']:.3f}{band}{r2}")
            ax.loglog(grid, ft["prefactor"] * grid ** ft["exponent"], ":", color="tab:blue", lw=1,
                      label="fit extrapolated")
        if f["paper"] is not None:
            a, b = f["paper"]
            ax.loglog(grid, a * grid ** b, "--", color="tab:red", label=f"paper {a:g} {x}^{b:g}")
        if not f["points"] and f["paper"] is None:
            ax.set_xscale("log")
            ax.set_yscale("log")
        out = [p for p in f["left_out"] if p[1] > 0]
        if out:
            ax.plot([p[1] for p in out], [0.02] * len(out), "v", mfc="none", mec="tab:gray", ms=9,
                    transform=ax.get_xaxis_transform(), clip_on=False,
                    label=f"left out ({len(out)}): no steady rate (no wear, failed, unfinished)")
        ax.set_xlabel(f"{x} ({'MPa' if x == 'p_lim' else '1/MPa' if x == 'dD_f' else 'case units'})")
        ax.set_ylabel("steady wear rate dh_w/dt (µm/µs)")
        title = os.path.basename(os.path.dirname(os.path.abspath(f["summary"]))) or f["summary"]
        ax.set_title(f"{title}: {len(f['points'])} of {len(f['points']) + len(f['left_out'])} points fitted")
        if f["message"] and ft is None:
            ax.text(0.5, 0.5, f["message"].replace(" (", "\n("), transform=ax.transAxes, ha="center",
                    va="center", fontsize=9, color="0.3",
                    bbox={"boxstyle": "round", "facecolor": "white", "edgecolor": "0.7"})
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
