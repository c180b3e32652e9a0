"""``hybrid export``: the XDMF time series read back with meshio's TimeSeriesReader."""

import os
import subprocess
import sys

import h5py
import meshio
import numpy as np
import pytest

import hybrid
from tests.io.cases import deformable_case

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LEAVE = 12  # the frame from which grain g1 counts as ejected


def _hybrid(*args):
    return subprocess.run([sys.executable, "-m", "hybrid.cli", *args], cwd=ROOT, capture_output=True, text=True)


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    """A P2 base (periodic) with two meshfree grains and a rigid debris; grain g1 is marked
    ejected (``active`` false) from frame LEAVE on, as the wear probe would."""
    path = tmp_path_factory.mktemp("export") / "run.h5"
    hybrid.run(deformable_case("P2"), out=path)
    with h5py.File(path, "r+") as f:
        g1 = f["nodes/grains/body"][:] == 1
        act = f["nodes/grains/active"][:]
        act[LEAVE:, g1] = False
        f["nodes/grains/active"][...] = act
    return path


def test_export_reads_back_with_meshio(result, tmp_path):
    out = tmp_path / "scene.xdmf"
    r = _hybrid("export", str(result), "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "scene.xdmf.h5").exists()
    with h5py.File(result, "r") as f:
        Xb = f["nodes/base/reference_position"][:]
        Xg = f["nodes/grains/reference_position"][:]
        ug = f["nodes/grains/displacement"][:]
        ub = f["nodes/base/displacement"][:]
        vm = f["nodes/grains/von_mises"][:]
        body = f["nodes/grains/body"][:]
        F = f["time"].shape[0]
        t = f["time"][:]
        pos, ang = f["bodies/debris/position"][:], f["bodies/debris/angle"][:]
        vel, om = f["bodies/debris/velocity"][:], f["bodies/debris/angular_velocity"][:]
        v = f["bodies/debris/vertices"][:]
    seam = np.count_nonzero(Xb[:, 0] == 0.0)  # left-edge nodes, again at x = 8 for the seam cells
    nb = len(Xb) + seam
    with meshio.xdmf.TimeSeriesReader(out) as rd:
        points, cells = rd.read_points_cells()
        assert rd.num_steps == F
        assert len(points) == nb + len(Xg) + len(v)
        tri = next(c.data for c in cells if c.type == "triangle")
        assert np.ptp(points[tri][..., 0], axis=1).max() < 4.0  # seam cells drawn whole (not 7.75 wide)
        assert np.allclose(points[:len(Xb), :2], Xb) and np.allclose(points[nb:nb + len(Xg), :2], Xg)
        for k in (0, LEAVE - 1, LEAVE, F - 1):
            tk, pd, cd = rd.read_data(k)
            assert tk == pytest.approx(t[k])
            d = pd["displacement"]
            assert np.allclose(d[:len(Xb), :2], ub[k]) and np.allclose(d[nb:nb + len(Xg), :2], ug[k])
            assert np.allclose(pd["von_mises"][nb:nb + len(Xg)], vm[k])
            assert np.all(np.isnan(pd["von_mises"][nb + len(Xg):]))  # rigid: no stress
            R = np.array([[np.cos(ang[k]), -np.sin(ang[k])], [np.sin(ang[k]), np.cos(ang[k])]])
            r = v @ R.T
            assert np.allclose(points[nb + len(Xg):, :2] + d[nb + len(Xg):, :2], r + pos[k])
            assert np.allclose(pd["velocity"][nb + len(Xg):, :2],
                               vel[k] + om[k] * np.column_stack([-r[:, 1], r[:, 0]]))
            act = cd["active"][0]
            grp = cd["group"][0]
            body_cell = cd["body"][0]
            g1_cells = body_cell == body_cell[grp == 1].max()
            assert g1_cells.sum() > 0 and np.all(grp[g1_cells] == 1)
            gone = k >= LEAVE
            assert np.all(act[g1_cells] == (0.0 if gone else 1.0))  # the ejected grain is flagged
            assert np.all(act[~g1_cells] == 1.0)
            assert np.all(pd["active"][nb:nb + len(Xg)][body == 1] == (0.0 if gone else 1.0))


def test_export_refuses_bad_input_in_one_line(result, tmp_path):
    r = _hybrid("export", str(tmp_path / "missing.h5"))
    assert r.returncode == 2 and "Traceback" not in r.stderr and "missing.h5" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    text = tmp_path / "notes.h5"
    text.write_text("not a result")
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = 1.0
    for bad in (text, other):
        r = _hybrid("export", str(bad))
        assert r.returncode == 2 and "Traceback" not in r.stderr and "not a result file" in r.stderr
    # an export whose data file would be the result file itself
    own = tmp_path / "a.xdmf.h5"
    own.write_bytes(open(result, "rb").read())
    r = _hybrid("export", str(own), "-o", str(tmp_path / "a.xdmf"))
    assert r.returncode == 2 and "overwrite its own result file" in r.stderr
    with h5py.File(own, "r") as f:
        assert "time" in f  # untouched
