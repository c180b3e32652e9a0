"""Long runs: checkpoints and --resume through the command line, crash safety (SIGKILL,
SIGTERM, SIGINT), the instability guard and its triggers."""

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

import hybrid
from hybrid.case.text import dumps
from hybrid.guard import InstabilityError, StabilityWarning
from hybrid.io.checkpoint import checkpoint_path, load_checkpoint, read_position
from tests.helpers import assert_same_results
from tests.helpers import result_frames as _frames
from tests.io.cases import deformable_case

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _hybrid(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "hybrid.cli", *args], cwd=cwd, capture_output=True, text=True)


def _every_kind(tmp_path, duration=0.03, name="case.toml", **run):
    """FEM base + two meshfree grains bonded to it and to each other + a rigid debris, with
    wear: the debris breaks bonds and the pulled grain is ejected (frame 23; with one Gauss
    point in the boundary triangles its neighbour went too), contacts are saved: every
    component, history and probe a checkpoint carries."""
    c = deformable_case(duration=duration)
    c["run"].update({"output_interval": 0.001, "checkpoint_interval": 0.004}, **run)
    c["wear"] = {"group": "grains", "eject_distance": 0.03}
    c["output"]["contacts"] = True
    path = tmp_path / name
    path.write_text(dumps(c))
    return str(path)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run of 0.03 us (its result file)."""
    d = tmp_path_factory.mktemp("ref")
    case = _every_kind(d)
    r = _hybrid("run", case, "-o", str(d / "ref.h5"), "-q")
    assert r.returncode == 0, r.stderr
    with h5py.File(d / "ref.h5", "r") as f:
        assert f["wear/ejected"][-1] == 1  # a grain ejected ...
        assert f["stats"].attrs["completed"]
    return d / "ref.h5"


def test_resume_from_the_cli_is_bit_for_bit(tmp_path, reference):
    """A run of T resumed to 2T (the duration changed on resume) is the run of 2T."""
    half = _every_kind(tmp_path, duration=0.015, name="half.toml")
    full = _every_kind(tmp_path, name="full.toml")
    out = str(tmp_path / "r.h5")
    r = _hybrid("run", half, "-o", out, "-q")
    assert r.returncode == 0, r.stderr
    with h5py.File(out, "r") as f:
        assert len(f["time"]) == 16 and f["stats"].attrs["completed"]
    pos = read_position(checkpoint_path(out))
    assert pos["frames"] == 16 and pos["t"] == pytest.approx(0.015)
    ck = load_checkpoint(checkpoint_path(out))
    assert np.any(ck.state.iface["bond_hist"][:, 0] > 0)  # ... and bonds damaged before the cut
    r = _hybrid("run", full, "-o", out, "-q", "--resume")
    assert r.returncode == 0, r.stderr
    assert_same_results(reference, out)  # the case text too: the resumed run's


def test_resume_refuses_a_changed_model_and_a_missing_checkpoint(tmp_path):
    case = _every_kind(tmp_path, duration=0.002)
    out = str(tmp_path / "r.h5")
    r = _hybrid("run", case, "-o", out, "--resume")
    assert r.returncode == 2 and "nothing to resume" in r.stderr and len(r.stderr.splitlines()) == 1
    assert not os.path.exists(out)
    assert _hybrid("run", case, "-o", out, "-q").returncode == 0
    changed = tmp_path / "changed.toml"
    changed.write_text(open(case).read().replace("E = 211000.0", "E = 200000.0", 1))
    r = _hybrid("run", str(changed), "-o", out, "--resume")
    assert r.returncode == 2 and "materials" in r.stderr and len(r.stderr.splitlines()) == 1
    with h5py.File(out, "r") as f:  # nothing lost
        assert f["stats"].attrs["completed"] and len(f["time"]) == 3
    r = _hybrid("run", case, "-o", out)
    assert r.returncode == 2 and "--resume" in r.stderr


def _start(case, out):
    return subprocess.Popen([sys.executable, "-m", "hybrid.cli", "run", case, "-o", out, "-q"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_frames(proc, out, k, timeout=120):
    t0 = time.time()
    while _frames(out) < k:
        assert proc.poll() is None, proc.stderr.read()
        assert time.time() - t0 < timeout
        time.sleep(0.02)


@pytest.mark.parametrize("at_frame", [2, 9, 17, 26])
def test_sigkill_leaves_a_plain_readable_file_and_a_valid_checkpoint(tmp_path, reference, at_frame):
    case = _every_kind(tmp_path)
    out = str(tmp_path / "k.h5")
    p = _start(case, out)
    _wait_frames(p, out, at_frame)
    p.kill()
    p.wait()
    with h5py.File(out, "r") as f:  # plain h5py: no SWMR, no "already open for write"
        n = len(f["time"])
        assert n >= at_frame and "stats" not in f
        for key in ("energy/kinetic", "wear/h_w", "loads/0/reaction", "bodies/debris/position"):
            assert len(f[key]) == n
        assert f["contacts/offset"].shape == (n + 1,)
    if _has("h5dump"):
        assert subprocess.run(["h5dump", "-H", out], capture_output=True).returncode == 0
    if at_frame >= 5:  # a checkpoint every 0.004 us = 4 frames
        pos = read_position(checkpoint_path(out))
        assert pos is not None and pos["frames"] <= n
        r = _hybrid("run", case, "-o", out, "-q", "--resume")
        assert r.returncode == 0, r.stderr
        assert_same_results(reference, out)


def _has(cmd):
    from shutil import which

    return which(cmd) is not None


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_and_sigint_checkpoint_and_say_how_to_resume(tmp_path, reference, sig):
    case = _every_kind(tmp_path)
    out = str(tmp_path / "s.h5")
    p = _start(case, out)
    _wait_frames(p, out, 7)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 128 + sig, err
    line = err.strip().splitlines()[-1]
    assert signal.Signals(sig).name in line and "--resume" in line and out in line
    with h5py.File(out, "r") as f:
        assert not f["stats"].attrs["completed"]
        n = len(f["time"])
    pos = read_position(checkpoint_path(out))
    assert pos["frames"] == n  # the checkpoint is the state at the stop
    r = _hybrid("run", case, "-o", out, "-q", "--resume")
    assert r.returncode == 0, r.stderr
    assert_same_results(reference, out)


# ---------------------------------------------------------------- instability guard
def _flat_impact(tmp_path, **run):
    text = open(os.path.join(ROOT, "cases/flat_impact.toml")).read()
    for k, v in run.items():
        text = text.replace("[run]\n", f"[run]\n{k} = {v}\n", 1) if f"\n{k} =" not in text else \
            "\n".join(f"{k} = {v}" if ln.startswith(f"{k} =") else ln for ln in text.splitlines())
    path = tmp_path / "flat.toml"
    path.write_text(text)
    return str(path)


def test_fixed_dt_above_critical_warns_then_the_guard_stops_it(tmp_path):
    crit = float(hybrid.build_scene(os.path.join(ROOT, "cases/flat_impact.toml")).critical_dt())
    # frames 0.002 us apart (the step is cut at every frame: it must be able to exceed crit)
    longer = {"duration": 0.02, "output_interval": 0.002}
    case = _flat_impact(tmp_path, dt=repr(5 * crit), **longer)
    out = str(tmp_path / "f.h5")
    r = _hybrid("run", case, "-o", out, "-q")
    assert r.returncode == 3
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 2
    assert lines[0].startswith("hybrid: warning:") and f"{5 * crit:.4g}" in lines[0] and f"{crit:.4g}" in lines[0]
    msg = lines[1]
    assert "energy balance error" in msg and "step" in msg and "t = " in msg
    assert "largest force" in msg and "largest velocity" in msg and "body 'block'" in msg
    with h5py.File(out, "r") as f:
        assert not f["stats"].attrs["completed"]
        n = len(f["time"])
        t = f["time"][:]
    pos = read_position(checkpoint_path(out))
    assert pos is not None and pos["frames"] < n and pos["t"] == pytest.approx(t[pos["frames"] - 1])
    # the same case with the max_energy_error raised runs to the end (the guard is a setting)
    r = _hybrid("run", _flat_impact(tmp_path, dt=repr(5 * crit), max_energy_error=10.0, **longer), "-o", out, "-q",
                "--overwrite")
    assert r.returncode == 0, r.stderr


def test_the_guard_allows_a_start_up_transient(tmp_path):
    """One frame over the limit is let through (the impulsive start of an imposed velocity)."""
    res = hybrid.run(_flat_impact(tmp_path), out=str(tmp_path / "ok.h5"))
    assert res.stats["completed"]


def _stretched_scene(model="meshfree"):
    body = {"name": "a", "group": "g", "model": model, "material": "co", "rectangle": [0, 0, 2, 1],
            "node_spacing": 0.25}
    if model == "fem":
        body["element"] = "P1"
    return {"run": {"duration": 0.004, "output_interval": 0.002},
            "materials": {"co": {"model": "neo-hookean", "E": 2110.0, "nu": 0.3, "density": 8900.0}},
            "bodies": [body], "loads": [{"body": "a", "edge": "left", "fix": ["x", "y"]}]}


@pytest.mark.parametrize("model", ["meshfree", "fem"])
def test_guard_names_an_inverted_point(model):
    from hybrid.guard import check_step

    sc = hybrid.build_scene(_stretched_scene(model))
    comp = sc.model.components[0]
    cs = sc.state.comp[0]
    key = "node_u" if model == "meshfree" else "node_x"
    x = comp.node_X
    # fold the right half onto the left: x -> 2 - x beyond x = 1.4
    fold = x[:, 0] > 1.4
    cs[key][fold, 0] += 2.8 - 2 * x[fold, 0]  # a mirror: J < 0
    sc.step()
    with pytest.raises(InstabilityError) as e:
        check_step(sc.model, sc.state)
    msg = str(e.value)
    assert "inverted" in msg and "body 'a'" in msg and "step 1" in msg and "largest force" in msg
    assert ("Gauss point" in msg) if model == "meshfree" else ("element" in msg)


def test_guard_stops_an_inverted_linear_elastic_element_at_a_frame():
    """A linear-elastic element flags nothing in its force kernel (the small-strain law goes
    on through J = 0): the frame check finds it and names it; an unfolded mesh passes."""
    from hybrid.guard import check_frame
    from hybrid.integrate import energies

    case = _stretched_scene("fem")
    case["materials"]["co"]["model"] = "linear-elastic"
    sc = hybrid.build_scene(case)
    comp, cs = sc.model.components[0], sc.state.comp[0]
    sc.step()
    check_frame(sc.model, sc.state, energies(sc.model, sc.state), 0.05)  # sound: no error
    x = comp.node_X
    fold = x[:, 0] > 1.4
    cs["node_x"][fold, 0] += 2.8 - 2 * x[fold, 0]  # a mirror: J < 0 beyond x = 1.4
    with pytest.raises(InstabilityError) as e:
        check_frame(sc.model, sc.state, {"error": 0.0}, 0.05)
    msg = str(e.value)
    assert "inverted" in msg and "linear-elastic" in msg and "body 'a'" in msg and "element" in msg
    assert "neo-hookean" in msg


def test_guard_names_a_non_finite_node():
    from hybrid.guard import check_frame
    from hybrid.integrate import energies

    sc = hybrid.build_scene(_stretched_scene("meshfree"))
    sc.step(3)
    sc.state.comp[0]["node_v"][17, 1] = np.nan
    with pytest.raises(InstabilityError) as e:
        check_frame(sc.model, sc.state, energies(sc.model, sc.state), 0.05)
    assert "non-finite node_v in body 'a' node 17" in str(e.value)


def test_guard_stops_a_run_on_a_non_finite_state(tmp_path, monkeypatch):
    """Through run(): the first frame with a NaN stops the run, the last good frame is the
    checkpoint, the file is marked incomplete."""
    from hybrid import integrate

    real = integrate.step

    def poisoned(model, state, dt=None, profile=None):
        real(model, state, dt, profile)
        if state.t > 0.0025:
            state.comp[0]["node_v"][5, 0] = np.inf

    monkeypatch.setattr("hybrid.runner.step", poisoned)
    case = _stretched_scene()
    case["loads"] = []  # a free grain in rigid translation: no start-up transient
    case["bodies"][0]["velocity"] = [1.0, 0.0]
    out = tmp_path / "nan.h5"
    with pytest.raises(InstabilityError, match=r"non-finite node_[uv] in body 'a' node 5"):
        hybrid.run(case, out=str(out))
    with h5py.File(out, "r") as f:
        assert len(f["time"]) == 2 and not f["stats"].attrs["completed"]
    assert read_position(checkpoint_path(out))["frames"] == 2


def test_no_dynamic_bound_says_which_step(tmp_path):
    case = {"run": {"duration": 0.01, "output_interval": 0.005},
            "materials": {"r": {"model": "rigid", "density": 3000.0}},
            "bodies": [{"name": "b", "group": "g", "model": "rigid", "material": "r",
                        "rectangle": [0, 0, 1, 1], "node_spacing": 0.5, "fixed": True}]}
    with pytest.warns(StabilityWarning, match=r"no spring, contact or damper bounds the step: dt = 0.005 us \(the output interval\)"):
        hybrid.run(case)


def test_info_names_the_checkpoint_and_refuses_one(tmp_path):
    case = _every_kind(tmp_path, duration=0.002)
    out = str(tmp_path / "r.h5")
    assert _hybrid("run", case, "-o", out, "-q").returncode == 0
    r = _hybrid("info", out)
    assert r.returncode == 0 and "checkpoint" in r.stdout and "t = 0.002 us" in r.stdout
    r = _hybrid("info", checkpoint_path(out))
    assert r.returncode == 2 and "a checkpoint, not a result file" in r.stderr
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    r = _hybrid("info", str(junk))
    assert r.returncode == 2 and "not a result file" in r.stderr and "Traceback" not in r.stderr
