"""hybrid study substrates: the ploughing scene of every base model, the stress and damage
measures, and one tiny end-to-end point through hybrid.sweep."""

import math

import numpy as np
import pytest

import hybrid
from hybrid.geometry import polygon_area
from hybrid.study import _substrates_analysis as an
from hybrid.study._substrates_scene import (MODELS, REFERENCE, SLAB, period_and_layers,
                                            plough_case, voronoi_slab)


def _layer(case):
    return [b for b in case.bodies if b["group"] == "grains"]


def test_plough_case_every_base_model_loads():
    cases = {m: hybrid.load_case(plough_case(m, passes=2)) for m in MODELS}
    L, _, (y1, y2) = period_and_layers()
    for m, c in cases.items():
        assert math.isclose(c.run["duration"], 0.07 + 2 * L / 50.0)
        base = next(b for b in c.bodies if b["name"] == "base")
        # the layer is the same bodies in every model (same nodes in /nodes/grains)
        assert _layer(c) == _layer(cases["fem-P1"])
        if m.startswith("fem-"):
            assert base["model"] == "fem" and base["element"] == m.split("-")[1]
        elif m == "meshfree":
            assert base["model"] == "meshfree"
            assert any(ld["body"] == "base" and ld["kind"] == "fix" for ld in c.loads)
        else:
            assert base["model"] == "rigid" and base["fixed"]
            assert not any(ld["body"] == "base" for ld in c.loads)
    spacing = {m: next(b for b in c.bodies if b["name"] == "base")["node_spacing"] for m, c in cases.items()}
    assert spacing["fem-P2-fine"] == spacing["fem-Q1-fine"] == 0.1 and spacing["fem-P2-h4"] == 0.05
    assert spacing["fem-P1"] == spacing["meshfree"] == spacing["fem-P1-s0.5"] == 0.2
    assert {m for m, c in cases.items() if c.run["dt_safety"] != 0.6} == {"fem-P1-s0.5"}
    thick = cases["thick-matrix"]
    deep = [b for b in thick.bodies if b["group"] == "deep"]
    area = sum(abs(polygon_area(np.array(b["shape"]["vertices"]))) for b in deep)
    assert deep and area == pytest.approx(L * (y2 - y1))
    pairs = {tuple(sorted(c["between"])) for c in thick.contacts if c["law"] == "czm-fatigue"}
    assert {("deep", "grains"), ("deep", "deep"), ("base", "deep")} <= pairs
    lid = next(b for b in thick.bodies if b["name"] == "base")
    assert lid["shape"]["bounds"][1] == y2  # the fixed edge where the FEM base is fixed


def test_plough_case_refuses_bad_input():
    with pytest.raises(ValueError, match="unknown base model 'fem-P3'"):
        plough_case("fem-P3")
    with pytest.raises(ValueError, match="passes must be a positive integer"):
        plough_case("rigid", passes=0)


def test_voronoi_slab_tiles_the_layer_with_flat_faces():
    L, (y0, y1), _ = period_and_layers()
    polys = voronoi_slab(L, y0, y1, SLAB["mean"], SLAB["cv"], SLAB["seed"])
    assert sum(polygon_area(p) for p in polys) == pytest.approx(L * (y1 - y0), rel=1e-9)
    ys = np.concatenate([p[:, 1] for p in polys])
    assert ys.min() == pytest.approx(y0, abs=1e-9) and ys.max() == pytest.approx(y1, abs=1e-9)
    # the ploughed face is flat: every vertex below the mid-plane that touches it lies on y0
    on_face = sum(np.sum(np.abs(p[:, 1] - y0) < 1e-9) for p in polys)
    assert on_face >= 2 * 3
    assert all(polygon_area(p) > 0 for p in polys)  # counter-clockwise


def test_case_file_holds_the_generated_layer():
    """cases/plough.toml is what write_plough_case writes (regenerate it after a change)."""
    L, (y0, y1), _ = period_and_layers()
    polys = voronoi_slab(L, y0, y1, SLAB["mean"], SLAB["cv"], SLAB["seed"])
    layer = _layer(hybrid.load_case(plough_case("fem-P1")))
    assert len(layer) == len(polys)
    for b, p in zip(layer, polys):
        np.testing.assert_allclose(np.array(b["shape"]["vertices"]), p, atol=1e-6)


def _profiles(lat, dep):
    return {"x": np.arange(len(lat)), "lateral": np.array(lat, float), "y": np.arange(len(dep)),
            "depth": np.array(dep, float), "frames": 1}


def test_profile_error_is_relative_l2_over_shared_bins():
    ref = _profiles([-10.0, -20.0, np.nan, -5.0], [-8.0, -4.0])
    assert an.profile_error(ref, ref)["stress_error"] == 0.0
    scaled = _profiles([-11.0, -22.0, 3.0, -5.5], [-8.8, -4.4])  # 10 % everywhere; bin 2 not shared
    e = an.profile_error(scaled, ref)
    assert e["stress_error"] == pytest.approx(0.1) and e["lateral_error"] == pytest.approx(0.1)
    assert e["depth_error"] == pytest.approx(0.1)
    off = _profiles([-10.0, -20.0, np.nan, -5.0], [-8.0, 0.0])  # depth bin 1 off by 4 MPa
    e = an.profile_error(off, ref)
    assert e["lateral_error"] == 0.0
    assert e["depth_error"] == pytest.approx(4.0 / math.hypot(8.0, 4.0))
    assert e["stress_error"] == pytest.approx(4.0 / math.sqrt(100 + 400 + 25 + 64 + 16))
    empty = _profiles([np.nan] * 4, [np.nan] * 2)
    assert math.isnan(an.profile_error(empty, ref)["stress_error"])


def test_binned_mean_per_bin():
    m = an._binned(np.array([0.1, 0.2, 1.5, 5.0]), np.array([1.0, 3.0, 7.0, 9.0]),
                   np.array([0.0, 1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(m[:2], [2.0, 7.0])
    assert math.isnan(m[2])


def test_one_tiny_point_end_to_end(tmp_path):
    """The rigid-base scene to 0.08 µs (full speed from 0.07) through run_points, measured and
    compared with itself standing in for the reference: zero errors, CSV and figures."""
    from hybrid.study.substrates import COLUMNS, analyse
    from hybrid.sweep import run_points

    t = plough_case("rigid", passes=1)
    t["run"]["duration"] = 0.08
    rows = run_points([("rigid", t)], str(tmp_path), workers=0, progress=False)
    assert rows[0]["status"] == "done", rows[0]["error"]
    case = hybrid.load_case(t)
    bonded = an.bonded_nodes(case)
    assert 0 < bonded.sum() < bonded.size  # the layer's faces and junctions, not its inside
    prof = an.stress_profiles(rows[0]["result"])
    assert prof["frames"] >= 2
    # the indenter presses the layer: compressive sigma_yy right under it, none far away
    under = prof["lateral"][np.abs(prof["x"]) < 0.5]
    assert np.nanmean(under) < -1.0
    dmg = an.damage_summary(rows[0]["result"], bonded)
    assert 0.0 <= dmg["mean_D"] <= 1.0 and dmg["hist"].sum() == bonded.sum()
    runs = [rows[0], {**rows[0], "name": REFERENCE}]
    out = analyse(runs, {"rigid": t, REFERENCE: t}, str(tmp_path))
    assert out[0]["stress_error"] == 0.0 and out[0]["damage_node_error"] == 0.0
    text = (tmp_path / "substrates.csv").read_text().splitlines()
    assert text[0].split(",") == list(COLUMNS) and len(text) == 3
    for png in ("work_precision.png", "stress_profiles.png", "damage.png"):
        assert (tmp_path / png).stat().st_size > 10_000
    assert case.run["duration"] == 0.08
