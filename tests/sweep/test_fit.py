"""Power-law fits: recovery of a known law, the coverage of the exponent's interval, the
points a summary leaves out and why, fit.csv and the figure."""

import csv
import math

import numpy as np
import pytest

from hybrid.errors import CaseError
from hybrid.sweep.fit import fit_power_law, fit_summary, plot_fits, write_fits


def test_fit_recovers_an_exact_power_law():
    x = np.array([50.0, 100.0, 200.0, 400.0, 800.0])
    f = fit_power_law(x, 93.57 * x ** -1.066)
    assert f["exponent"] == pytest.approx(-1.066, rel=1e-12)
    assert f["prefactor"] == pytest.approx(93.57, rel=1e-10)
    assert f["r2"] == pytest.approx(1.0, abs=1e-12)
    lo, hi = f["exponent_ci"]
    assert lo <= -1.066 <= hi and hi - lo < 1e-10


def test_fit_interval_covers_the_exponent_at_its_level():
    """With log-normal noise the 95 % interval holds the true exponent in about 95 % of
    400 samples (binomial: 95 +- 2.2 % at two standard deviations)."""
    rng = np.random.default_rng(7)
    x = np.array([1e-4, 1e-3, 1e-2, 0.05, 0.1, 0.5])
    hits, widths = 0, []
    for _ in range(400):
        y = 2.099 * x ** 0.4363 * np.exp(rng.normal(0.0, 0.3, len(x)))
        f = fit_power_law(x, y)
        lo, hi = f["exponent_ci"]
        hits += lo <= 0.4363 <= hi
        widths.append(hi - lo)
    assert 0.928 <= hits / 400 <= 0.972
    # the t quantile with 4 degrees of freedom (2.776), not the normal one (1.96)
    f = fit_power_law(x, 2.099 * x ** 0.4363 * np.exp(np.array([0.1, -0.2, 0.05, 0.3, -0.1, 0.0])))
    assert (f["exponent_ci"][1] - f["exponent"]) / f["exponent_se"] == pytest.approx(2.7764451, rel=1e-6)


def test_fit_refuses_what_is_not_a_power_law():
    with pytest.raises(ValueError, match="at least 2 points"):
        fit_power_law([1.0], [2.0])
    with pytest.raises(ValueError, match="positive"):
        fit_power_law([1.0, 2.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="two different x"):
        fit_power_law([2.0, 2.0], [1.0, 3.0])
    f = fit_power_law([1.0, 10.0], [1.0, 100.0])  # two points: the line, no interval
    assert f["exponent"] == pytest.approx(2.0) and math.isnan(f["exponent_ci"][0])


def _summary(path, rows, label="p_lim"):
    cols = ["name", label, "status", "error", "steady_rate_um_per_us", "wear_status", "wear_note"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        w.writerows(rows)
    return str(path)


def test_fit_summary_leaves_out_points_without_a_rate(tmp_path):
    x = [50.0, 100.0, 200.0, 400.0]
    rows = [[f"p_lim-{v:g}", v, "done", "", 93.57 * v ** -1.066, "steady", ""] for v in x]
    rows += [["p_lim-800", 800.0, "done", "", "nan", "no wear", "no grain ejected"],
             ["p_lim-25", 25.0, "failed", "InstabilityError: unstable", "", "", ""],
             ["p_lim-12", 12.0, "missing", "", "", "", ""]]
    path = _summary(tmp_path / "summary.csv", rows)
    f = fit_summary(path)
    assert f["x"] == "p_lim" and [p[0] for p in f["points"]] == ["p_lim-50", "p_lim-100", "p_lim-200", "p_lim-400"]
    assert f["fit"]["exponent"] == pytest.approx(-1.066, rel=1e-10) and f["paper"] == (93.57, -1.066)
    assert [(n, r) for n, _, r in f["left_out"]] == [
        ("p_lim-800", "no wear: no grain ejected"), ("p_lim-25", "failed: InstabilityError: unstable"),
        ("p_lim-12", "missing: not run")]
    out = write_fits([f], tmp_path / "fit.csv")
    with open(out, newline="") as fh:
        row = next(csv.DictReader(fh))
    assert float(row["exponent"]) == pytest.approx(-1.066) and row["n_points"] == "4"
    assert "p_lim-800 (no wear: no grain ejected)" in row["left_out"]
    png = plot_fits([f, fit_summary(_summary(tmp_path / "s2.csv", rows[4:]))], tmp_path / "fit.png")
    from PIL import Image

    assert Image.open(png).size[0] > 1000
    with pytest.raises(CaseError, match="no parameter column 'dD_f'"):
        fit_summary(path, "dD_f")
    assert fit_summary(_summary(tmp_path / "s3.csv", rows[4:]))["message"].startswith("no fit: 0 point(s)")
