"""Sweeps: point names, product and zip, key addresses, skip on rerun, failures, the CLI."""

import csv
import os
import re
import subprocess
import sys

import pytest

from hybrid.errors import CaseError
from hybrid.sweep import point_name, run_points
from hybrid.sweep.keys import KeyPathError, set_key
from hybrid.sweep.spec import load_sweep, run_sweep
from tests.io.cases import deformable_case

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def tiny_case(duration=0.004):
    """The FEM base with two bonded meshfree grains and a rigid pentagon (0.004 µs, 330
    steps, about a second), wear probe on, only displacements saved."""
    case = deformable_case("P1", duration=duration, fields=("displacement",))
    case["wear"] = {"group": "grains"}
    return case


def _sweep(combine="product", **axes_kw):
    return {"base": tiny_case(), "combine": combine,
            "axes": [{"label": "p_lim", "keys": ["contacts[grains-base].p_lim", "contacts[grains-grains].p_lim"],
                      "values": [700.0, 800.0]},
                     {"key": "run.dt_safety", "values": [0.3, 0.4]}]}


def _hybrid(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "hybrid.cli", *args], cwd=cwd, capture_output=True, text=True)


def test_point_name_deterministic_and_file_safe():
    assert point_name(["p_lim", "dD_f"], [50.0, 1e-4]) == "p_lim-50__dD_f-0.0001"
    assert point_name(["dD_f"], [1e-5]) == "dD_f-1e-05"
    assert point_name(["E", "x"], [2.1e5, "P 2/x"]) == "E-210000__x-P-2-x"
    long = point_name([f"key{k}" for k in range(20)], list(range(20)))
    assert len(long) <= 96 and long == point_name([f"key{k}" for k in range(20)], list(range(20)))
    code = ("from hybrid.sweep import point_name; "
            "print(point_name(['a' * 40, 'b' * 40, 'c'], [0.1, 1e-7, 'w']))")
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=dict(os.environ, PYTHONHASHSEED=seed)).stdout for seed in ("1", "2")}
    assert len(outs) == 1 and outs.pop().strip() == point_name(["a" * 40, "b" * 40, "c"], [0.1, 1e-7, "w"])


def test_sweep_product_and_zip():
    prod = load_sweep(_sweep("product"))
    assert prod.names == ["p_lim-700__dt_safety-0.3", "p_lim-700__dt_safety-0.4",
                          "p_lim-800__dt_safety-0.3", "p_lim-800__dt_safety-0.4"]
    assert prod.params[1] == {"p_lim": 700.0, "dt_safety": 0.4}
    z = load_sweep(_sweep("zip"))
    assert z.names == ["p_lim-700__dt_safety-0.3", "p_lim-800__dt_safety-0.4"]
    case = dict(z.points)["p_lim-800__dt_safety-0.4"]
    assert case.run["dt_safety"] == 0.4
    assert [c.get("p_lim") for c in case.contacts] == [800.0, 800.0, None]
    bad = _sweep("zip")
    bad["axes"][1]["values"] = [0.3, 0.4, 0.5]
    with pytest.raises(CaseError, match=r"zipped axes need the same number of values \(p_lim 2, dt_safety 3\)"):
        load_sweep(bad)


def test_key_addresses_set_the_right_value():
    t = tiny_case()
    set_key(t, "contacts[base-grains].p_lim", 123.0)  # a group pair, either order
    assert [c.get("p_lim") for c in t["contacts"]] == [123.0, 800.0, None]
    set_key(t, "contacts[grains,grains].delta_res", 0.003)
    assert t["contacts"][1]["delta_res"] == 0.003 and t["contacts"][0]["delta_res"] == 0.002
    set_key(t, "contacts[law=czm].k0", 2e6)  # every entry with that value
    assert [c.get("k0") for c in t["contacts"]] == [2e6, 2e6, None]
    set_key(t, "contacts[2].mu", 0.5)
    set_key(t, "bodies[debris].node_spacing", 0.2)
    set_key(t, "bodies[1].node_spacing", 0.3)
    set_key(t, "materials.co.E", 1000.0)
    set_key(t, "run.dt_safety", 0.25)  # a key the base does not set
    assert t["contacts"][2]["mu"] == 0.5 and t["bodies"][3]["node_spacing"] == 0.2
    assert t["bodies"][1]["node_spacing"] == 0.3 and t["materials"]["co"]["E"] == 1000.0
    assert t["run"]["dt_safety"] == 0.25
    for addr, words in (("contacts[grains-foo].p_lim", re.escape("no contact between such groups (there: grains-base, "
                                                                 "grains-grains, debris-grains)")),
                        ("contacts[7].p_lim", r"index out of range \(the case has 3 entries\)"),
                        ("contacts[law=czm-fatigue].p_lim", "no entry has law = czm-fatigue"),
                        ("run.duration.x", "inside a value"), ("contacts..p_lim", "cannot read")):
        with pytest.raises(KeyPathError, match=words):
            set_key(tiny_case(), addr, 1.0)


def test_bad_key_stops_the_sweep_with_one_line():
    s = _sweep()
    s["axes"][0]["keys"] = ["contacts[grains-fo].p_lim"]
    with pytest.raises(CaseError) as e:
        load_sweep(s)
    assert e.value.line() == ("<dict>: [axes[0]] keys = 'contacts[grains-fo].p_lim': axis 'p_lim', point "
                              "p_lim-700__dt_safety-0.3: contacts[grains-fo]: no entry named 'grains-fo' and no "
                              "contact between such groups (there: grains-base, grains-grains, debris-grains)")
    s = _sweep()
    s["axes"][0]["keys"] = ["contacts[grains-base].plim"]  # misspelt: load_case names it
    with pytest.raises(CaseError, match=r"^<dict>: axis 'p_lim' \(axes\[0\]\), point p_lim-700__dt_safety-0.3: "
                       r"\[contacts\[0\]\] plim = 700.0: unknown key \(did you mean 'p_lim'\?\)"):
        load_sweep(s)
    s = _sweep()
    s["axes"][1]["values"] = [0.3, -0.4]  # a bad value at one point
    with pytest.raises(CaseError, match=r"axis 'dt_safety' \(axes\[1\]\), point p_lim-700__dt_safety--0.4: "
                       r"\[run\] dt_safety = -0.4: must be"):
        load_sweep(s)


def test_rerun_skips_completed_points(tmp_path):
    s = load_sweep(_sweep("zip"))
    rows, summary = run_sweep(s, tmp_path, workers=0, progress=False)
    assert [r["status"] for r in rows] == ["done", "done"]
    assert all(r["cpu_time_s"] > 0 and r["wall_time_s"] > 0 and r["completed"] for r in rows)
    stamp = [os.stat(r["result"]).st_mtime_ns for r in rows]
    again, _ = run_sweep(s, tmp_path, workers=0, progress=False)
    assert [r["status"] for r in again] == ["skipped", "skipped"]
    assert [os.stat(r["result"]).st_mtime_ns for r in again] == stamp
    assert [r["steps"] for r in again] == [r["steps"] for r in rows]
    assert [r["cpu_time_s"] for r in again] == pytest.approx([r["cpu_time_s"] for r in rows], rel=1e-12)
    with open(summary, newline="") as fh:
        table = list(csv.DictReader(fh))
    assert [(t["name"], t["p_lim"], t["dt_safety"], t["status"]) for t in table] == [
        ("p_lim-700__dt_safety-0.3", "700.0", "0.3", "skipped"), ("p_lim-800__dt_safety-0.4", "800.0", "0.4", "skipped")]
    assert float(table[0]["h_w_um"]) == rows[0]["h_w_um"]
    changed = _sweep("zip")
    changed["base"]["run"]["duration"] = 0.003  # same names, another case: refused, not reused
    rows3, _ = run_sweep(load_sweep(changed), tmp_path, workers=0, progress=False)
    assert [r["status"] for r in rows3] == ["failed", "failed"]
    assert "holds the result of another case" in rows3[0]["error"]


def test_incomplete_point_is_rerun(tmp_path):
    (tmp_path / "a.h5").write_bytes(b"not a result file")
    rows = run_points([("a", tiny_case())], tmp_path, workers=0, progress=False)
    assert rows[0]["status"] == "done" and rows[0]["completed"] and rows[0]["resumed"] is False


def test_incomplete_point_with_checkpoint_is_resumed(tmp_path):
    """A point whose file lost its /stats (killed) and has a checkpoint goes on from it."""
    import h5py

    case = tiny_case()
    case["run"]["checkpoint_interval"] = 0.002
    first = run_points([("c", case)], tmp_path, workers=0, progress=False)[0]
    with h5py.File(first["result"], "a") as f:
        del f["stats"]  # as a kill leaves it (here after the last checkpoint)
    again = run_points([("c", case)], tmp_path, workers=0, progress=False)[0]
    assert again["status"] == "done" and again["resumed"] is True and again["completed"], again
    assert again["steps"] == first["steps"] and again["warnings"] == ""
    with h5py.File(first["result"], "a") as f:
        del f["stats"]
        f["time"].resize(11, axis=0)  # fewer frames than the checkpoint: it cannot be taken
    third = run_points([("c", case)], tmp_path, workers=0, progress=False)[0]
    assert third["status"] == "done" and third["resumed"] is False and third["steps"] == first["steps"]
    assert third["warnings"].startswith("checkpoint not resumed (")


def test_failing_point_is_reported_and_the_others_complete(tmp_path):
    blows = tiny_case()
    blows["run"]["max_energy_error"] = 1e-9  # the guard stops it at its second frame
    bad = tiny_case()
    bad["contacts"][0]["p_lim"] = -1.0
    rows = run_points([("ok1", tiny_case()), ("blows", blows), ("bad", bad), ("ok2", tiny_case(0.003))],
                      tmp_path, workers=0, progress=False)
    assert [r["status"] for r in rows] == ["done", "failed", "failed", "done"]
    assert rows[1]["error"].startswith("InstabilityError: unstable at step") and "max_energy_error" in rows[1]["error"]
    assert rows[2]["error"] == "<dict>: [contacts[0]] p_lim = -1.0: must be > 0"
    assert rows[3]["t_end_us"] == pytest.approx(0.003)


def test_no_wear_point_is_reported_as_such(tmp_path):
    quiet = tiny_case()
    quiet["bodies"][3]["velocity"] = [0.0, 0.0]  # the pentagon stays away: no damage, no wear
    quiet["loads"] = quiet["loads"][:1]
    row = run_points([("quiet", quiet)], tmp_path, workers=0, progress=False)[0]
    assert row["status"] == "done" and row["wear_status"] == "no wear"
    assert row["steady_rate_um_per_us"] != row["steady_rate_um_per_us"]  # NaN
    assert row["wear_note"].startswith("no grain ejected")


def test_point_summary_steady_rate_of_the_phase_detector(tmp_path):
    """On a result file whose h_w is rewritten to run-in, steady ramp and plateau (grains
    ejected), point_summary gives the detector's steady rate and span."""
    import h5py
    import numpy as np

    from hybrid.phases import detect_phases
    from hybrid.sweep import point_summary

    row = run_points([("w", tiny_case())], tmp_path, workers=0, progress=False)[0]
    with h5py.File(row["result"], "a") as f:
        t = f["time"][:]
        h = np.interp(t, [0.0, 0.001, 0.003, 0.004], [0.0, 0.0005, 0.0205, 0.021])
        f["wear/h_w"][:] = h
        f["wear/h_d"][:] = h + 0.01
        f["wear/ejected"][:] = np.where(t > 0.001, 3.0, 0.0)
    s = point_summary(row["result"])
    ph = detect_phases(t, h)
    assert s["wear_status"] == "steady" and s["ejected"] == 3.0
    assert s["steady_rate_um_per_us"] == ph["rate"] and s["steady_rate_um_per_us"] == pytest.approx(10.0, rel=0.05)
    assert (s["steady_start_us"], s["steady_end_us"]) == ph["steady"]
    assert s["h_w_um"] == pytest.approx(0.021) and s["h_d_um"] == pytest.approx(0.031)


def rigid_pair():
    """Two rigid blocks that meet (a rigid-only scene: the CLI tests import no FEM/MLS)."""
    from tests.helpers import mc, rigid_case

    return rigid_case(bodies=[{"name": "floor", "group": "wall", "rectangle": [0.0, -1.0, 4.0, 0.0],
                               "node_spacing": 0.5, "fixed": True},
                              {"name": "block", "group": "debris", "rectangle": [1.0, 0.01, 2.0, 1.01],
                               "node_spacing": 0.5, "velocity": [0.0, -20.0]}],
                      contacts=[mc("debris", "wall")], duration=0.002, dt_safety=0.3)


def _cli(capsys, cwd, *args):
    """``hybrid ARGS`` in this process (from folder ``cwd``): exit status, stdout, stderr."""
    from hybrid.cli import main

    old = os.getcwd()
    os.chdir(cwd)
    try:
        code = main(list(args))
    finally:
        os.chdir(old)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_sweep_and_exit_status(tmp_path, capsys):
    import tomli_w

    sweep = {"base": rigid_pair(), "combine": "zip",
             "axes": [{"key": "contacts[debris-wall].mu", "values": [0.2, 0.4]},
                      {"key": "run.dt_safety", "values": [0.2, 0.3]}]}
    (tmp_path / "ok.toml").write_text(tomli_w.dumps(sweep))
    sweep["axes"][1] = {"key": "run.max_energy_error", "values": [0.05, 1e-12]}  # the second blows at run time
    (tmp_path / "one_fails.toml").write_text(tomli_w.dumps(sweep))
    sweep["axes"][1]["key"] = "run.max_energy_eror"
    (tmp_path / "bad.toml").write_text(tomli_w.dumps(sweep))
    code, out, err = _cli(capsys, tmp_path, "sweep", "bad.toml", "--workers", "0")
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith("hybrid: bad.toml: axis 'max_energy_eror' (axes[1]), point "
                               "mu-0.2__max_energy_eror-0.05: [run] max_energy_eror = 0.05: unknown key "
                               "(did you mean 'max_energy_error'?)"), err
    assert not (tmp_path / "bad").exists()
    r = _hybrid("sweep", "one_fails.toml", "--workers", "0", "-q", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert "point mu-0.4__max_energy_error-1e-12 failed: InstabilityError" in r.stderr
    assert "1 run, 0 skipped (complete), 1 failed" in r.stdout
    code, out, err = _cli(capsys, tmp_path, "sweep", "ok.toml", "--workers", "0", "-q", "-o", "out")
    assert code == 0, err
    assert "2 run, 0 skipped (complete), 0 failed" in out
    code, out, err = _cli(capsys, tmp_path, "sweep", "ok.toml", "--dry-run", "-o", "out")
    assert code == 0 and out.count("[complete]") == 2, out
    os.remove(tmp_path / "out" / "mu-0.4__dt_safety-0.3.h5")
    code, out, err = _cli(capsys, tmp_path, "sweep", "ok.toml", "--summarize", "-o", "out")
    assert code == 0 and "1 complete, 0 incomplete, 1 missing (nothing run)" in out, out + err
    with open(tmp_path / "out" / "summary.csv", newline="") as fh:
        assert [r["status"] for r in csv.DictReader(fh)] == ["skipped", "missing"]
    assert not (tmp_path / "out" / "mu-0.4__dt_safety-0.3.h5").exists()
    code, out, err = _cli(capsys, tmp_path, "fit", "out/summary.csv")  # no /wear: nothing to fit, said so
    assert code == 1 and "no fit: 0 point(s) with a steady wear rate" in out, out + err
    assert out.count("left out: ") == 2 and "no wear probe" in out
    assert (tmp_path / "out" / "fit.csv").exists() and (tmp_path / "out" / "fit.png").exists()
    code, out, err = _cli(capsys, tmp_path, "fit", "out/summary.csv", "--x", "p_lim")
    assert code == 2 and "no parameter column 'p_lim' (columns: mu, dt_safety)" in err, err


def test_local_cluster_two_workers(tmp_path):
    """A real 2-worker LocalCluster: both points run in worker processes, one thread each."""
    rows = run_points([("a", tiny_case()), ("b", tiny_case(0.003))], tmp_path, workers=2, progress=False)
    assert [r["status"] for r in rows] == ["done", "done"], [r["error"] for r in rows]
    assert rows[0]["t_end_us"] == pytest.approx(0.004) and rows[1]["t_end_us"] == pytest.approx(0.003)
    import tomllib

    import h5py

    with h5py.File(rows[0]["result"], "r") as f:
        assert tomllib.loads(f.attrs["case"])["run"]["threads"] == 1


def test_local_cluster_workers_run_without_the_profiler():
    """The runs' cluster starts with WORKER_CONFIG (the profiler off, slow ticks and
    monitors: docs/sweeps.md "Efficiency") and numba's pool sized to the workers' threads."""
    import dask
    from dask.distributed import Client

    from hybrid.sweep.points import local_cluster

    from hybrid.sweep.points import WORKER_CONFIG

    caller = {k: dask.config.get(k) for k in WORKER_CONFIG}
    cluster = local_cluster(1, 1, dashboard=None)
    try:
        with Client(cluster) as client:
            got = client.run(lambda: ({k: dask.config.get(k) for k in WORKER_CONFIG},
                                      os.environ.get("NUMBA_NUM_THREADS")))
            # the scheduler (in this process) started its event loop's tick at 1 s
            tick = cluster.scheduler.periodic_callbacks["tick"].callback_time
    finally:
        cluster.close()
    assert list(got.values()) == [(WORKER_CONFIG, "1")]
    assert tick == 1000
    assert {k: dask.config.get(k) for k in WORKER_CONFIG} == caller  # the caller's is untouched


@pytest.mark.parametrize("name,label,values,fixed", [
    ("sweep_plim.toml", "p_lim", [50.0, 100.0, 200.0, 400.0, 800.0], ("dD_f", 0.001)),
    ("sweep_dDf.toml", "dD_f", [0.0001, 0.001, 0.01, 0.05, 0.1, 0.5], ("p_lim", 800.0))])
def test_paper_sweep_files(name, label, values, fixed, tmp_path):
    """The shipped sweeps: their points at demo and full scale set the right keys on every
    fatigue bond; the first demo point of the p_lim sweep builds and runs a few frames (the
    dD_f sweep's points differ from it in two bond values only)."""
    path = os.path.join(ROOT, "cases", name)
    for base in (None, os.path.join(ROOT, "cases", "wear_paper.toml")):
        s = load_sweep(path, base=base)
        assert s.labels == (label,) and [p[label] for p in s.params] == values
        for (pname, case), v in zip(s.points, values):
            bonds = [c for c in case.contacts if c["law"] == "czm-fatigue"]
            assert len(bonds) == 2 and all(c[label] == v and c[fixed[0]] == fixed[1] for c in bonds), pname
            assert case.run["checkpoint_interval"] == 0.25
    s = load_sweep(path)
    assert s.base.endswith("wear_demo.toml")
    if name != "sweep_plim.toml":
        return
    pname, case = s.points[0]
    import tomllib

    tables = tomllib.loads(case.text)
    tables["run"].update(duration=2e-4, output_interval=1e-4)
    row = run_points([(pname, load_case_here(tables))], tmp_path, workers=0, progress=False)[0]
    assert row["status"] == "done" and row["completed"] and row["t_end_us"] == pytest.approx(2e-4), row["error"]


def load_case_here(tables):
    import hybrid

    return hybrid.load_case(tables, base_dir=os.path.join(ROOT, "cases"))
