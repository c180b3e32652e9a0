"""``hybrid report``: figures, GIF and summary of small result files; notes, not tracebacks."""

import json
import os
import subprocess
import sys

import h5py
import pytest
from PIL import Image

import hybrid
from tests.io.cases import deformable_case

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _hybrid(*args):
    return subprocess.run([sys.executable, "-m", "hybrid.cli", *args], cwd=ROOT, capture_output=True, text=True)


@pytest.fixture(scope="module")
def wear_result(tmp_path_factory):
    """Deformable base and grains with damage and von Mises saved, and the wear probe on."""
    path = tmp_path_factory.mktemp("report") / "w.h5"
    case = deformable_case("P1")
    case["wear"] = {"group": "grains"}
    hybrid.run(case, out=path)
    return path


def test_report_writes_every_figure(wear_result, tmp_path):
    out = tmp_path / "fig"
    r = _hybrid("report", str(wear_result), "-o", str(out), "--times", "0,0.01,0.02", "--movie", "--every", "4")
    assert r.returncode == 0, r.stderr
    for name in ("wear.png", "roughness.png", "energy.png", "damage.png", "von_mises.png"):
        assert (out / name).stat().st_size > 10000, name
    with h5py.File(wear_result, "r") as f:
        n_frames = f["time"].shape[0]
    gif = Image.open(out / "damage.gif")
    assert gif.n_frames == len(range(0, n_frames, 4))
    s = json.loads((out / "summary.json").read_text())
    assert set(s) >= {"steady_rate_um_per_us", "run_in_us", "steady_us", "plateau_us", "notes"}
    assert f"steady wear rate dh_w/dt = {s['steady_rate_um_per_us']:.6g} um/us" in r.stdout


def test_report_skips_what_the_file_lacks(tmp_path):
    path = tmp_path / "bare.h5"
    hybrid.run(deformable_case("Q1", duration=0.004, fields=["displacement"]), out=path)
    out = tmp_path / "fig"
    r = _hybrid("report", str(path), "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    assert "no /wear" in r.stdout and "no deformable group saved damage" in r.stdout
    assert "no deformable group saved von_mises" in r.stdout
    assert (out / "energy.png").exists()
    assert not (out / "wear.png").exists() and not (out / "damage.png").exists()


def test_report_bad_input_one_line(tmp_path, wear_result):
    for args in (("report", str(tmp_path / "none.h5"), "-o", str(tmp_path / "a")),
                 ("report", str(wear_result), "-o", str(tmp_path / "b"), "--times", "5.0")):
        r = _hybrid(*args)
        assert r.returncode == 2, r.stderr
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert "outside the run" in r.stderr
