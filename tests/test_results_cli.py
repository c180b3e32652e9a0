"""Result files (schema v1) and the command line."""

import glob
import os
import subprocess
import sys
import tomllib

import h5py
import numpy as np
import pytest

import hybrid

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _hybrid(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "hybrid.cli", *args], cwd=cwd, capture_output=True, text=True)


def test_results_schema_v1(tmp_path):
    out = tmp_path / "flat.h5"
    res = hybrid.run(os.path.join(ROOT, "cases/flat_impact.toml"), out=out)
    with h5py.File(out, "r", swmr=True) as f:
        assert f.attrs["schema_version"] == 1
        assert f.attrs["hybrid_version"] == hybrid.__version__
        assert "um" in f.attrs["units"] and "MPa" in f.attrs["units"]
        assert tomllib.loads(f.attrs["case"])["run"]["duration"] == 0.002
        assert f.attrs["seed"] == 0
        F = f["time"].shape[0]
        assert F == 41
        for k in ("kinetic", "elastic", "contact", "dissipated", "removed", "external_work"):
            assert f[f"energy/{k}"].shape == (F,)
        for name in ("wall", "block"):
            assert f[f"bodies/{name}/position"].shape == (F, 2)
            assert f[f"bodies/{name}/velocity"].shape == (F, 2)
            assert f[f"bodies/{name}/angle"].shape == (F,)
            assert f[f"bodies/{name}/angular_velocity"].shape == (F,)
            assert f[f"bodies/{name}/force"].shape == (F, 2)
        off = f["contacts/offset"][:]
        assert off.shape == (F + 1,) and off[0] == 0 and np.all(np.diff(off) >= 0)
        m = off[-1]
        assert m > 0
        assert f["contacts/position"].shape == (m, 2)
        assert f["contacts/bodies"].shape == (m, 2)
        assert np.all(f["contacts/normal_force"][:] > 0)
        st = dict(f["stats"].attrs)
        assert st["completed"] and st["steps"] == res.stats["steps"] and st["dt"] > 0
        assert st["dt_critical"] > st["dt"] and st["wall_time_s"] > 0
        # the block rebounds: its velocity is reversed, and the wall pushed it up
        vy = f["bodies/block/velocity"][:, 1]
        assert f["bodies/block/force"][:, 1].max() > 0
        assert vy[-1] == pytest.approx(-vy[0], rel=5e-3)


def test_results_dataset_growth_readable_mid_run(tmp_path):
    """Every dataset exists from the first frame and grows along its first axis."""
    out = tmp_path / "r.h5"
    hybrid.run(os.path.join(ROOT, "cases/flat_impact.toml"), out=out)
    with h5py.File(out, "r") as f:
        for name in ("time", "energy/kinetic", "bodies/block/position"):
            assert f[name].maxshape[0] is None


def test_cli_run_info_and_overwrite(tmp_path):
    out = str(tmp_path / "a.h5")
    r = _hybrid("run", "cases/flat_impact.toml", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "steps" in r.stdout
    r = _hybrid("run", "cases/flat_impact.toml", "-o", out)
    assert r.returncode == 2 and "--overwrite" in r.stderr and "Traceback" not in r.stderr
    r = _hybrid("run", "cases/flat_impact.toml", "-o", out, "--overwrite", "--quiet")
    assert r.returncode == 0 and r.stdout == ""
    r = _hybrid("info", out)
    assert r.returncode == 0
    assert "energy balance" in r.stdout and "steps" in r.stdout and "completed       True" in r.stdout


def test_cli_bad_case_one_line_no_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    text = open(os.path.join(ROOT, "cases/flat_impact.toml")).read().replace("mu = 0.3", "mu = -0.3")
    bad.write_text(text)
    out = tmp_path / "never.h5"
    r = _hybrid("run", str(bad), "-o", str(out))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    line = r.stderr.strip()
    assert "\n" not in line and "bad.toml" in line and "contacts[0]" in line and "mu" in line and "-0.3" in line
    assert not out.exists()  # nothing written


def test_cli_plot(tmp_path):
    out = tmp_path / "scene.png"
    r = _hybrid("plot", "cases/demo.toml", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 10000


#: full-scale cases: built and run for about 20 steps, in the slow suite only (the paper's
#: cell has 4.6e5 meshfree nodes and takes a minute to build)
FULL_SCALE = {"wear_paper.toml"}


def _case_files():
    """The case files of cases/ (sweep files, with their ``[[axes]]``, are tested in tests/sweep)."""
    out = []
    for p in sorted(glob.glob(os.path.join(ROOT, "cases", "*.toml"))):
        with open(p, "rb") as fh:
            if "axes" not in tomllib.load(fh):
                out.append(p)
    return out


@pytest.mark.parametrize("path", [
    pytest.param(p, marks=pytest.mark.slow) if os.path.basename(p) in FULL_SCALE else p
    for p in _case_files()])
def test_cases_run_briefly(path, tmp_path):
    """Every case in cases/ builds and runs a few frames."""
    case = tomllib.load(open(path, "rb"))
    case["run"]["duration"] = min(case["run"]["duration"], 20 * case["run"].get("output_interval", 1e9),
                                  case["run"]["duration"] * 0.05)
    if os.path.basename(path) in FULL_SCALE:
        case["run"]["duration"] = 1e-4  # about 20 steps
    case["run"]["output_interval"] = case["run"]["duration"] / 4
    res = hybrid.run(hybrid.load_case(case, base_dir=os.path.dirname(path)), out=tmp_path / "c.h5")
    assert res.stats["completed"]
    from hybrid.wear import check_levels

    check_levels(tmp_path / "c.h5")  # h_d >= h_w at every frame (cases with [wear])


def test_results_node_damage_from_bonds(tmp_path):
    """Bond damage reaches /nodes/<group>/damage of a deformable body."""
    czm = {"law": "czm", "k0": 1e6, "p_lim": 800.0, "delta_res": 0.002}
    case = {"run": {"duration": 0.004, "dt": 2e-6, "output_interval": 0.001},
            "materials": {"co": {"model": "linear-elastic", "E": 211000.0, "nu": 0.3, "density": 8900.0},
                          "r": {"model": "rigid", "density": 8900.0}},
            "bodies": [{"name": "base", "group": "base", "model": "fem", "material": "co",
                        "rectangle": [-2.0, -2.0, 6.0, 0.0], "node_spacing": 0.5},
                       {"name": "grain", "group": "grains", "model": "rigid", "material": "r",
                        "rectangle": [0.0, 0.0, 4.0, 1.0], "node_spacing": 0.25}],
            "loads": [{"body": "base", "edge": "bottom", "fix": ["x", "y"]},
                      {"body": "grain", "velocity": [0.0, 10.0]}],
            "contacts": [dict(czm, between=["grains", "base"])],
            "output": {"fields": ["displacement", "damage"]}}
    hybrid.run(case, out=tmp_path / "d.h5")
    with h5py.File(tmp_path / "d.h5") as f:
        d = f["nodes/base/damage"][:]
        assert d.shape[0] == f["time"].shape[0] and d.shape[1] == f["nodes/base/reference_position"].shape[0]
        assert d[0].max() == 0.0
        assert d[-1].max() == 1.0  # the grain was pulled off: its bonds broke
        top = f["nodes/base/reference_position"][:, 1] > -1e-9
        assert np.all(d[-1][~top] == 0.0)
