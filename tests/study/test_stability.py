"""``hybrid study stability``: the grid's cases, the pass criteria, the penetration measure,
the bisection's logic and one real point of the stability cell end to end."""

import csv
import math
import os

import numpy as np
import pytest

import hybrid
from hybrid.study import _stability_grid as grid
from hybrid.study import stability
from hybrid.study._stability_metrics import (ENERGY_TOL, PENETRATION_TOL, classify, file_finite,
                                             frame_penetration, frame_points)


def _values(p):
    return {k: p[k] for k in grid.BASE}


@pytest.mark.parametrize("design", ["full", "quick"])
def test_stability_grid_points_load(design):
    """Every point of the grid, extremes and corners included, is a valid case that carries
    its values (contact stiffness, E, the workpiece's load and speed, node spacing)."""
    base = grid.read_base()
    pts = grid.grid_points(design)
    assert len({p["name"] for p in pts}) == len(pts)
    for p in pts:
        case = hybrid.load_case(grid.point_case(_values(p), base))
        for c in case.contacts:
            if c["law"] == "mohr-coulomb":
                assert c["k_n"] == c["k_t"] == p["k0"]
            else:
                assert c["k0"] == p["k0"] and c["p_lim"] / c["k0"] < c["delta_res"]
        assert {m["E"] for m in case.materials.values() if m["model"] != "rigid"} == {p["E"]}
        assert {b["node_spacing"] for b in case.bodies} | {g["node_spacing"] for g in case.generators} == {p["h"]}
        wp = [ld for ld in case.loads if ld["body"] == "workpiece"]
        force = next(ld for ld in wp if ld["kind"] == "force_table")["value"]
        vel = next(ld for ld in wp if ld["kind"] == "velocity_table")["value"]
        assert force[-1][2] == pytest.approx(p["p_n"] * case.run["periodic_x"])
        assert vel[-1][1] == p["v_t"]
        assert case.materials["rock"]["density"] == p["rho_d"]
    extremes = {k: (min(v), max(v)) for k, v in grid.AXES[design].items()}
    for k, (lo, hi) in extremes.items():
        assert any(p[k] == lo for p in pts) and any(p[k] == hi for p in pts)


def test_stability_point_case_keeps_the_triangle_valid():
    """A k0 below p_lim / delta_res raises delta_res (twice the peak opening), a shorter run
    keeps the number of frames, a fixed step is written."""
    t = grid.point_case({"k0": 1e4}, duration=0.06, dt=1e-6)
    case = hybrid.load_case(t)
    for c in case.contacts:
        if c["law"] != "mohr-coulomb":
            assert c["delta_res"] == pytest.approx(2 * c["p_lim"] / 1e4)
    base = grid.read_base()["run"]
    assert case.run["duration"] == 0.06 and case.run["dt"] == 1e-6
    assert case.run["duration"] / case.run["output_interval"] == pytest.approx(base["duration"] / base["output_interval"])
    assert grid.point_label(dict(grid.BASE)) == "base"
    assert grid.point_label(dict(grid.BASE, k0=1e8, E=211000.0)) == "k0_1e8+E_2.11e5"


def _row(**kw):
    row = {"status": "done", "completed": True, "finite": True, "balance_error": 1e-4,
           "penetration_over_h": 0.01, "error": None}
    row.update(kw)
    return row


def test_stability_classify_names_the_failing_criterion():
    assert classify(_row()) == (True, "")
    ok, why = classify(_row(status="failed", completed=False, error="InstabilityError: energy balance error"))
    assert not ok and why.startswith("run: InstabilityError")
    assert classify(_row(completed=False))[1].startswith("run:")
    assert classify(_row(finite=False))[1].startswith("finite:")
    ok, why = classify(_row(balance_error=2 * ENERGY_TOL))
    assert not ok and why.startswith("energy:")
    assert classify(_row(balance_error=-2 * ENERGY_TOL))[1].startswith("energy:")
    assert classify(_row(balance_error=math.nan))[1].startswith("energy:")
    ok, why = classify(_row(penetration_over_h=1.5 * PENETRATION_TOL))
    assert not ok and why.startswith("penetration:")
    assert classify(_row(penetration_over_h=math.nan))[1].startswith("penetration:")
    # the first failing criterion is the one named
    assert classify(_row(finite=False, balance_error=1.0))[1].startswith("finite:")
    assert classify(_row(balance_error=1.0, penetration_over_h=9.0))[1].startswith("energy:")


def test_stability_penetration_of_an_imposed_motion(tmp_path):
    """A rigid square driven at 10 m/s into a fixed block: the measured depth is the
    imposed travel beyond the initial gap, v t - 0.05 µm, at every frame."""
    case = {"run": {"duration": 0.02, "dt": 2e-5, "output_interval": 0.002},
            "materials": {"r": {"model": "rigid", "density": 1000.0}},
            "bodies": [{"name": "block", "group": "a", "model": "rigid", "material": "r", "fixed": True,
                        "rectangle": [0.0, -1.0, 2.0, 0.0], "node_spacing": 0.25},
                       {"name": "square", "group": "b", "model": "rigid", "material": "r",
                        "rectangle": [0.5, 0.05, 1.5, 1.05], "node_spacing": 0.25}],
            "loads": [{"body": "square", "velocity": [0.0, -10.0]}],
            "contacts": [{"between": ["a", "b"], "law": "mohr-coulomb", "k_n": 1e2, "mu": 0.0}]}
    hybrid.run(case, out=tmp_path / "p.h5")
    pen = frame_penetration(tmp_path / "p.h5")
    expected = np.maximum(10.0 * pen["time"] - 0.05, 0.0)
    assert np.allclose(pen["depth"], expected, atol=1e-9)
    assert pen["h"] == 0.25 and pen["where"][-1] in ("square in block", "block in square")
    assert file_finite(tmp_path / "p.h5")


def test_stability_point_end_to_end(tmp_path):
    """One point of the stability cell (coarse, the first 0.05 µs: approach and contact)
    through run_points and the analysis; the depth measured on the last frame is the
    deepest Mohr-Coulomb penetration of the run's own contact state."""
    from hybrid.laws.mohr_coulomb import MC_HIST_PEN
    from hybrid.sweep import run_points

    tables = grid.point_case({"h": 0.5}, duration=0.05)
    os.makedirs(tmp_path / "points")
    res = hybrid.run(tables, out=tmp_path / "points" / "tiny.h5")
    rows = run_points([("tiny", tables)], tmp_path / "points", workers=0, progress=False)
    assert rows[0]["status"] == "skipped"  # the complete file is reused
    out = stability.analyse_row(rows[0], "base", dict(grid.BASE, h=0.5))
    assert out["passed"], out["criterion"]
    assert out["finite"] and 0 < out["balance_error"] < ENERGY_TOL
    assert out["steps"] == res.stats["steps"] and out["dt_critical_us"] == res.stats["dt_critical"]
    assert out["bound"] != ""
    deepest = float(res.scene.state.iface["grp_hist"][:, MC_HIST_PEN].max())
    assert deepest > 0.0
    pen = frame_penetration(tmp_path / "points" / "tiny.h5")
    assert pen["depth"][-1] == pytest.approx(deepest, rel=1e-9)
    *_, (t_last, x_last, active) = frame_points(tmp_path / "points" / "tiny.h5")
    assert t_last == pytest.approx(0.05) and active.all()
    # every boundary point (rigid, FEM and meshfree) is put back where the run had it
    assert np.allclose(x_last, res.scene.state.iface["x"], rtol=0.0, atol=1e-12)
    assert out["penetration_over_h"] == pytest.approx(pen["depth"].max() / 0.5)


def test_stability_bisection_brackets_the_threshold(tmp_path, monkeypatch):
    """With runs that pass below a threshold step, the bisection brackets it to 10 %."""
    import hybrid.sweep

    dtc, s_true = 1e-5, 2.7

    def fake_run_points(jobs, folder, **kw):
        rows = []
        for name, tables in jobs:
            ok = tables["run"]["dt"] <= s_true * dtc
            rows.append({"name": name, "status": "done" if ok else "failed", "completed": ok,
                         "error": None if ok else "InstabilityError: energy", "result": None,
                         "wall_time_s": 1.0, "cpu_time_s": 1.0, "balance_error": 1e-5 if ok else math.nan,
                         "steps": 10, "dt_mean_us": tables["run"]["dt"], "dt_critical_us": dtc})
        return rows

    monkeypatch.setattr(hybrid.sweep, "run_points", fake_run_points)
    monkeypatch.setattr(stability, "analyse_row", lambda r, role="", values=None: dict(
        r, passed=r["status"] == "done", criterion="", finite=True, penetration_over_h=0.0))
    g = [dict(grid.BASE, name="corner-x", role="corner:x", dt_critical_us=dtc, bound="bonds")]
    bis, runs = stability.run_bisection(str(tmp_path), ["x"], g)
    b = bis[0]
    assert b["s_stable"] <= s_true < b["s_unstable"] and b["s_unstable"] / b["s_stable"] <= 1.1
    assert b["ratio"] == b["s_stable"] and b["runs"] == len(runs) <= 10
    assert [r["s"] for r in runs][:3] == [1.0, 2.0, 4.0]


def test_stability_tables_and_figures(tmp_path):
    """grid.csv and the figures from synthetic rows (one failing point, one bisection)."""
    rows = []
    for p in grid.grid_points("quick"):
        r = {k: math.nan for k in stability.GRID_COLUMNS}
        r.update(p, status="done", passed=True, criterion="", balance_error=1e-4, penetration_over_h=0.01,
                 dt_mean_us=1e-5, dt_critical_us=2e-5)
        rows.append(r)
    rows[1].update(passed=False, criterion="energy: 0.2 > 0.01", balance_error=0.2)
    stability._write_csv(tmp_path / "grid.csv", rows, stability.GRID_COLUMNS)
    with open(tmp_path / "grid.csv") as f:
        back = list(csv.DictReader(f))
    assert len(back) == len(rows) and back[1]["passed"] == "False" and back[1]["criterion"].startswith("energy")
    from hybrid.study._stability_plot import plot_all

    bis = [{"corner": "stiff-fast", "s_stable": 1.9, "s_unstable": 2.1, "ratio": 1.9, "dt_critical_us": 2e-6}]
    runs = [{"corner": "stiff-fast", "s": s, "passed": s < 2, "balance_error": 1e-5 if s < 2 else math.nan}
            for s in (1.0, 2.0, 1.41, 1.68, 1.9)]
    paths = plot_all(str(tmp_path), rows, bis, runs, ENERGY_TOL, PENETRATION_TOL)
    assert [os.path.basename(p) for p in paths] == ["axes.png", "points.png", "bisection.png"]
    assert all(os.path.getsize(p) > 20000 for p in paths)


def test_stability_figures_when_every_run_failed(tmp_path):
    """A grid whose every point failed before its first frame (no step, no energy) still
    gives its figures, the step row saying there is none."""
    rows = []
    for p in grid.grid_points("quick"):
        r = {k: math.nan for k in stability.GRID_COLUMNS}
        r.update(p, status="failed", passed=False, criterion="run: build failed")
        rows.append(r)
    from hybrid.study._stability_plot import plot_all

    paths = plot_all(str(tmp_path), rows, [], [], ENERGY_TOL, PENETRATION_TOL)
    assert [os.path.basename(p) for p in paths] == ["axes.png", "points.png"]
    assert all(os.path.getsize(p) > 10000 for p in paths)


@pytest.mark.slow
def test_stability_quick_study(tmp_path):
    """``hybrid study stability --quick`` (3 CPU-minutes): the tables and figures are
    written, the estimate is safe at the bisected corner, and every grid point passes."""
    import argparse

    p = argparse.ArgumentParser()
    stability.add_arguments(p)
    args = p.parse_args(["--quick", "-o", str(tmp_path), "--workers", "0"])
    status = stability.main(args)
    for name in ("grid.csv", "bisection.csv", "bisection_runs.csv", "axes.png", "points.png", "bisection.png"):
        assert (tmp_path / name).is_file()
    with open(tmp_path / "bisection.csv") as f:
        b = list(csv.DictReader(f))
    assert len(b) == 1 and float(b[0]["ratio"]) >= 1.0
    with open(tmp_path / "grid.csv") as f:
        failed = [r["name"] + ": " + r["criterion"] for r in csv.DictReader(f) if r["passed"] != "True"]
    assert failed == [] and status == 0
