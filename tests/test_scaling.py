"""Scaling numbers of the paper's section 2.4 (hybrid/scaling.py): v_t / v_w, the inertia number."""

import math
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

import hybrid
from hybrid.scaling import (ScalingProbe, ScalingWarning, find_debris, find_workpiece, inertia_number,
                            read_scaling, shear_rate, wave_speed)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_scaling_shear_rate_of_a_couette_profile_is_exact():
    rng = np.random.default_rng(3)
    y = rng.uniform(0.0, 50.0, 400)
    vx = 3.0 + 0.8 * (y - 20.0)  # m/s: a linear (Couette) profile, slope 0.8 /us
    w = rng.uniform(0.5, 2.0, 400)
    # bodies outside the layer do not count
    y_all = np.concatenate([y, [-5.0, 60.0]])
    vx_all = np.concatenate([vx, [1e3, -1e3]])
    for n_bins in (2, 5, 17):
        assert shear_rate(y_all, vx_all, 0.0, 50.0, n_bins) == pytest.approx(0.8, rel=1e-12)
        assert shear_rate(y_all, vx_all, 0.0, 50.0, n_bins, np.concatenate([w, [1.0, 1.0]])) == \
            pytest.approx(0.8, rel=1e-12)
    # a profile with a plug and a band: the fit over bins, not over bodies
    assert shear_rate([1.0, 2.0, 9.0], [0.0, 0.0, 8.0], 0.0, 10.0, 2) == pytest.approx(8.0 / 7.5)
    assert math.isnan(shear_rate([1.0, 2.0], [0.0, 5.0], 0.0, 10.0, 2))  # one bin holds both


def test_scaling_table3_numbers():
    """Table 3: v_t / v_w ~1e-3 (real) and ~1e-1 (numerical) with v_w = sqrt(E / rho); the
    nominal I = (v_t / h) d / sqrt(p / rho_d) is the same for both (0.028 with d = 10 um,
    h = 50 um), half the table's real 0.056 (d / h = 0.4 gives it)."""
    real = 5.0 / wave_speed(211000.0, 8900.0)
    num = 50.0 / wave_speed(2110.0, 8900.0)
    assert wave_speed(2110.0, 8900.0) == pytest.approx(486.9, abs=0.1)
    assert real == pytest.approx(1.027e-3, rel=1e-3) and num == pytest.approx(0.1027, rel=1e-3)
    i_real = inertia_number(5.0 / 50.0, 10.0, 3.4, 2700.0)
    i_num = inertia_number(50.0 / 50.0, 10.0, 3.4, 27.0)
    assert i_real == pytest.approx(i_num, rel=1e-12)
    assert i_num == pytest.approx(10.0 / math.sqrt(3.4e6 / 27.0), rel=1e-12)
    assert i_num == pytest.approx(0.02818, abs=1e-5)
    assert inertia_number(50.0 / 25.0, 10.0, 3.4, 27.0) == pytest.approx(0.0564, abs=1e-4)
    assert math.isnan(inertia_number(1.0, 10.0, 0.0, 27.0))


# A matrix of four meshfree 2 x 2 um grains (E = 2110 MPa, the paper's scaled modulus) under a
# fixed base, over a layer of rigid 1 x 1 um debris, over a rigid workpiece (top at y = 0)
# sliding at v_t and pressed at 3.4 MPa.
L = 8.0
DEBRIS_Y = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]


def _layer(v_t=50.0, debris_group="debris", table=False, wear_debris=None):
    bodies = [{"name": "base", "group": "base", "model": "rigid", "material": "co",
               "rectangle": [0, 10, L, 12], "node_spacing": 0.5, "fixed": True}]
    for k in range(4):
        bodies.append({"name": f"g{k}", "group": "grains", "model": "meshfree", "material": "cob",
                       "rectangle": [2 * k, 8, 2 * k + 2, 10], "node_spacing": 0.5,
                       "options": {"gauss_points": 3}})
    for k, y in enumerate(DEBRIS_Y):
        x = 1.0 * k + 0.5
        bodies.append({"name": f"d{k}", "group": debris_group, "model": "rigid", "material": "rock",
                       "rectangle": [x - 0.5, y - 0.5, x + 0.5, y + 0.5], "node_spacing": 0.25,
                       "velocity": [10.0 + 5.0 * (y - 4.0), 0.0]})
    bodies.append({"name": "wp", "group": "workpiece", "model": "rigid", "material": "rock",
                   "rectangle": [0, -2, L, 0], "node_spacing": 0.25})
    slide = {"velocity_table": [[0.0, 0.0, "free"], [0.002, 0.0, "free"], [0.003, v_t, "free"]]} \
        if table else {"velocity": [v_t, "free"]}
    mc = {"law": "mohr-coulomb", "k_n": 1e6, "mu": 0.3}
    czm = {"law": "czm", "k0": 1e6, "p_lim": 800.0, "delta_res": 0.002}
    case = {"run": {"duration": 0.004, "periodic_x": L, "output_interval": 0.001},
            "materials": {"co": {"model": "rigid", "density": 8900.0},
                          "cob": {"model": "neo-hookean", "E": 2110.0, "nu": 0.3, "density": 8900.0},
                          "rock": {"model": "rigid", "density": 27.0}},
            "bodies": bodies,
            "loads": [dict(slide, body="wp"), {"body": "wp", "force": [0.0, 3.4 * L]}],
            "contacts": [dict(czm, between=["grains", "grains"]), dict(czm, between=["grains", "base"]),
                         dict(mc, between=[debris_group, "grains"]), dict(mc, between=[debris_group, debris_group]),
                         dict(mc, between=[debris_group, "workpiece"])],
            "wear": {"group": "grains"}}
    if wear_debris:
        case["wear"]["debris"] = wear_debris
    return case


def _probe(case):
    from hybrid.wear import WearProbe

    sc = hybrid.build_scene(case)
    probe = ScalingProbe.build(sc.model, sc.state, WearProbe(sc.model, sc.state))
    return sc, probe


def test_scaling_probe_setup_and_measured_shear_rate():
    from hybrid.runner import load_reactions

    sc, probe = _probe(_layer())
    assert (probe.workpiece, probe.debris) == ("wp", "debris")
    assert probe.v_t == 50.0 and probe.v_w == pytest.approx(wave_speed(2110.0, 8900.0))
    assert probe.ratio == pytest.approx(0.1027, rel=1e-3)
    d = 2.0 / math.sqrt(math.pi)  # a 1 x 1 um square's equivalent diameter
    assert probe.d == pytest.approx(d, rel=1e-12) and probe.rho_d == pytest.approx(27.0, rel=1e-12)
    v = probe.values(sc.state, load_reactions(sc.model, sc.state))
    assert v["layer_thickness"] == pytest.approx(8.0, abs=1e-12)  # matrix at y = 8, workpiece at 0
    assert v["pressure"] == pytest.approx(3.4, rel=1e-12)
    assert v["shear_rate"] == pytest.approx(5.0, rel=1e-12)  # the debris' Couette profile
    scale = math.sqrt(3.4e6 / 27.0)
    assert v["inertia_number"] == pytest.approx(5.0 * d / scale, rel=1e-12)
    assert v["inertia_number_nominal"] == pytest.approx(50.0 / 8.0 * d / scale, rel=1e-12)
    cs = sc.state.comp[sc.model.components.index(sc.model.component("rigid"))]
    u0 = cs["u"][probe.debris_local, 0].copy()
    with pytest.warns(ScalingWarning, match="inertia number I = 0.11"):
        cs["u"][probe.debris_local, 0] = 7.0 * u0  # 35 /us: I = 0.11, above the range
        probe.values(sc.state, load_reactions(sc.model, sc.state))


def test_scaling_warns_when_the_flow_leaves_the_dense_range_below():
    """Small I while the layer is set in motion is not warned about; once the flow has been
    dense, falling below 1e-3 is (once)."""
    import warnings

    from hybrid.runner import load_reactions

    sc, probe = _probe(_layer())
    cs = sc.state.comp[sc.model.components.index(sc.model.component("rigid"))]
    u0 = cs["u"][probe.debris_local, 0].copy()

    def inertia(factor):
        cs["u"][probe.debris_local, 0] = factor * u0
        return probe.values(sc.state, load_reactions(sc.model, sc.state))["inertia_number"]

    with warnings.catch_warnings():
        warnings.simplefilter("error", ScalingWarning)
        assert inertia(0.01) == pytest.approx(1.59e-4, rel=1e-2)  # not yet dense: silent
        assert 1e-3 < inertia(1.0) < 1e-1
    with pytest.warns(ScalingWarning, match="I = 0.000159 at t = 0 us is outside the dense-flow range"):
        inertia(0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScalingWarning)
        inertia(0.01)  # once per run


def test_scaling_which_workpiece_and_debris():
    sc, probe = _probe(_layer(debris_group="rock_grains"))
    assert probe.debris == "rock_grains"  # the one group in contact with matrix and workpiece
    assert find_workpiece(sc.model) == ("wp", 0)
    case = _layer(debris_group="rock_grains", wear_debris="rock_grains")
    assert hybrid.load_case(case).wear["debris"] == "rock_grains"
    with pytest.raises(hybrid.errors.CaseError, match="debris"):
        hybrid.load_case(_layer(wear_debris="grains"))
    sc, probe = _probe(_layer(v_t=0.0))  # no sliding workpiece: no probe
    assert probe is None and find_workpiece(sc.model) is None
    case = _layer()
    case["contacts"][2]["between"] = ["workpiece", "grains"]
    for b in case["bodies"]:
        b["group"] = "sand" if b["group"] == "debris" else b["group"]
    case["contacts"] = [c for c in case["contacts"] if "debris" not in c["between"]]
    sc = hybrid.build_scene(case)
    assert find_debris(sc.model, "wp") is None  # "sand" touches neither matrix nor workpiece


def test_scaling_speed_ratio_warns_at_setup():
    with pytest.warns(ScalingWarning, match=r"v_t / v_w = 0.411 exceeds 0.3"):
        _probe(_layer(v_t=200.0))


@pytest.mark.filterwarnings("ignore::hybrid.scaling.ScalingWarning")
def test_scaling_written_per_frame_nan_before_sliding(tmp_path):
    """/scaling exists from the start and grows per frame; NaN while the workpiece does not
    slide (a compaction stage: v_x = 0 until 0.002 us)."""
    out = tmp_path / "s.h5"
    hybrid.run(_layer(table=True), out=out)
    r = read_scaling(out)
    with h5py.File(out) as f:
        t = f["time"][:]
        assert f["scaling/inertia_number"].maxshape == (None,)
    assert r["attrs"]["workpiece"] == "wp" and r["attrs"]["v_t"] == 50.0
    assert r["attrs"]["v_t_over_v_w"] == pytest.approx(0.1027, rel=1e-3)
    for k in ("shear_rate", "inertia_number", "inertia_number_nominal", "layer_thickness", "pressure"):
        assert r[k].shape == t.shape
    still = r["sliding_velocity"] == 0.0
    assert list(still) == list(t < 0.002 + 1e-9)
    assert np.all(np.isnan(r["inertia_number"][still])) and np.all(np.isnan(r["inertia_number_nominal"][still]))
    assert np.all(np.isfinite(r["inertia_number_nominal"][~still]))
    assert r["shear_rate"][0] == pytest.approx(5.0, rel=1e-12)  # the initial Couette profile
    info = subprocess.run([sys.executable, "-m", "hybrid.cli", "info", str(out)], cwd=ROOT,
                          capture_output=True, text=True)
    assert info.returncode == 0, info.stderr
    assert "v_t/v_w 0.103" in info.stdout and "inertia number  measured" in info.stdout


def test_scaling_cli_run_prints_the_warning(tmp_path):
    case = _layer(v_t=200.0)
    case["run"]["duration"] = 0.001
    path = tmp_path / "fast.toml"
    path.write_text(hybrid.load_case(case).text)
    r = subprocess.run([sys.executable, "-m", "hybrid.cli", "run", str(path), "-o", str(tmp_path / "f.h5"), "-q"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""
    lines = [x for x in r.stderr.splitlines() if x.startswith("hybrid: warning: ")]
    assert len(lines) == 1 and "v_t / v_w = 0.411 exceeds 0.3" in lines[0]
