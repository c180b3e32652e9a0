"""hybrid study coupled-error: the demo's cuts, the error metric on synthetic curves, and a
tiny end-to-end run through hybrid.sweep."""

import math

import numpy as np
import pytest

import hybrid
from hybrid.generate import expand
from hybrid.study import coupled_error as ce
from hybrid.study._error_metric import (demo_case, level_error, matrix_thickness,
                                        pairwise_scatter)


def _sample(tables):
    case = hybrid.load_case(tables)
    rng = np.random.default_rng(case.run["seed"])
    return [b for g in case.generators for b in expand(g, case.run, rng)]


def test_spacing_changes_the_discretisation_not_the_sample():
    """The generators' polygons (matrix and debris) do not depend on the matrix spacing, so
    the points differ by discretisation, not by sample; another seed is another sample."""
    a, b = _sample(demo_case(0.25, 0.6, 1.0)), _sample(demo_case(0.5, 0.6, 1.0))
    assert len(a) == len(b) > 0
    for p, q in zip(a, b):
        assert p["name"] == q["name"]
        np.testing.assert_array_equal(p["shape"]["vertices"], q["shape"]["vertices"])
    assert {p["node_spacing"] for p in b if p["group"] == "grains"} == {0.5}
    c = _sample(demo_case(0.25, 0.6, 1.0, seed=4))
    grains = lambda s: [np.array(p["shape"]["vertices"]) for p in s if p["group"] == "grains"]  # noqa: E731
    assert len(grains(c)) != len(grains(a)) or any(
        p.shape != q.shape or not np.allclose(p, q) for p, q in zip(grains(a), grains(c)))


def test_demo_case_sets_the_keys():
    t = demo_case(0.35, 0.45, 1.1, seed=5)
    c = hybrid.load_case(t)
    assert c.run["dt_safety"] == 0.45 and c.run["duration"] == 1.1 and c.run["seed"] == 5
    assert next(b for b in c.bodies if b["name"] == "base")["node_spacing"] == 0.35
    assert next(g for g in c.generators if g["group"] == "grains")["node_spacing"] == 0.35
    assert next(g for g in c.generators if g["group"] == "debris")["node_spacing"] == 0.25
    assert matrix_thickness(t) == 4.0


def test_level_error_rms_and_max_on_common_times():
    t_ref = np.linspace(0.0, 1.0, 51)
    t = np.linspace(0.0, 1.0, 21)  # another frame grid: interpolated on the reference's times
    e_rms, e_max = level_error(t, 2.0 * t + 0.2, t_ref, 2.0 * t_ref, (0.0, 1.0), 4.0)
    assert e_rms == pytest.approx(0.05) and e_max == pytest.approx(0.05)
    # a step of 1 µm on the second half of the window only
    h = np.where(t_ref >= 0.5, 1.0, 0.0)
    e_rms, e_max = level_error(t_ref, h, t_ref, 0 * t_ref, (0.0, 1.0), 2.0)
    n_on = np.sum(t_ref >= 0.5)
    assert e_rms == pytest.approx(math.sqrt(n_on / len(t_ref)) / 2.0) and e_max == pytest.approx(0.5)
    # only the window counts
    assert level_error(t_ref, h, t_ref, 0 * t_ref, (0.0, 0.4), 2.0) == (0.0, 0.0)
    # a run that stopped before the end of the window is not compared
    assert all(math.isnan(v) for v in level_error(t[:10], t[:10], t_ref, t_ref, (0.0, 1.0), 1.0))


def test_pairwise_scatter_every_pair():
    t = np.linspace(0.0, 1.0, 11)
    curves = [(t, 0 * t), (t, 0 * t + 1.0), (t, 0 * t + 3.0)]
    e = pairwise_scatter(curves, (0.0, 1.0), 1.0)
    np.testing.assert_allclose(np.sort(e), [1.0, 2.0, 3.0])
    assert len(pairwise_scatter(curves[:1], (0.0, 1.0), 1.0)) == 0


@pytest.mark.parametrize("cfg", [ce.FULL, ce.QUICK])
def test_plan_reference_first_and_seeds(cfg):
    pts = ce.plan(cfg)
    names = [p[0] for p in pts]
    assert len(set(names)) == len(names)
    assert names[0] == ce.reference_name(cfg)
    disc = [p for p in pts if p[1] == "discretisation"]
    assert len({p[2] for p in disc}) >= 3 and len({p[3] for p in disc}) >= 2
    seeds = {p[4] for p in pts if tuple(p[2:4]) == tuple(cfg["seed_point"])}
    assert seeds == set(cfg["seeds"]) and len(seeds) >= 3
    assert tuple(cfg["reference"]) == (min(p[2] for p in disc), min(p[3] for p in disc))


def test_more_dt_safety_values_at_the_reference_spacing():
    cfg = ce.with_dt_safety(ce.FULL, [0.8, 0.9, 0.5])
    assert cfg["grid"] == tuple(ce.FULL["grid"]) + ((0.25, 0.8), (0.25, 0.9))  # 0.5: already there
    assert cfg["reference"] == ce.FULL["reference"] and ce.plan(cfg)[0][0] == "h0.25_s0.5"
    assert {p[0] for p in ce.plan(cfg)} >= {"h0.25_s0.8", "h0.25_s0.9"}
    assert ce.with_dt_safety(ce.FULL, []) == ce.FULL
    for bad in (0.0, 1.2, -0.5):
        with pytest.raises(ValueError, match="dt_safety must be in"):
            ce.with_dt_safety(ce.FULL, [bad])


@pytest.mark.parametrize("bad", ["1.5", "0", "abc"])
def test_cli_refuses_a_bad_dt_safety_before_running(bad, tmp_path, capsys):
    import argparse

    p = argparse.ArgumentParser(prog="coupled-error")
    ce.add_arguments(p)
    with pytest.raises(SystemExit) as e:
        p.parse_args(["-o", str(tmp_path / "out"), "--dt-safety", bad])
    assert e.value.code == 2 and "--dt-safety" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    assert p.parse_args(["--dt-safety", "0.8", "0.9"]).dt_safety == [0.8, 0.9]


def test_tiny_study_end_to_end(tmp_path):
    """Two discretisation points and one other seed, 0.005 µs of the demo at 0.5 µm, through
    run_points in process: the reference's error is 0, the CSVs and figures are written."""
    cfg = {"duration": 0.005, "window": (0.0, 0.005), "grid": ((0.5, 0.6), (0.5, 0.5)),
           "reference": (0.5, 0.5), "seeds": (3, 4), "seed_point": (0.5, 0.6)}
    rows, scatter = ce.run_study(str(tmp_path), cfg, workers=0, progress=False)
    assert [r["status"] for r in rows] == ["done"] * 3, [r["error"] for r in rows]
    ref = next(r for r in rows if r["name"] == ce.reference_name(cfg))
    assert ref["rms_h_w"] == 0.0 and ref["rms_h_d"] == 0.0
    assert all(r["cpu_time_s"] > 0 and r["steps"] > 0 for r in rows)
    assert len(scatter["h_w"]) == 1 and scatter["points"] == ["h0.5_s0.6", "h0.5_s0.6_seed4"]
    lines = (tmp_path / "coupled_error.csv").read_text().splitlines()
    assert lines[0].split(",") == list(ce.COLUMNS) and len(lines) == 4
    assert (tmp_path / "seed_scatter.csv").read_text().startswith("level,points,pairs")
    for png in ("error_vs_time.png", "levels.png"):
        assert (tmp_path / png).stat().st_size > 10_000
