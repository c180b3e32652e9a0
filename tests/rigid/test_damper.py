"""The ``damper`` and ``damper_table`` loads: a dashpot between a rigid body and the frame."""

import h5py
import numpy as np
import pytest

import hybrid
from hybrid.errors import CaseError


def _block(load, dt="auto"):
    return {"run": {"duration": 0.05, "output_interval": 0.01, "dt": dt},
            "materials": {"rock": {"model": "rigid", "density": 2700.0}},
            "bodies": [{"name": "b", "group": "g", "model": "rigid", "material": "rock",
                        "rectangle": [0, 0, 10, 10], "node_spacing": 1.0}],
            "loads": [{"body": "b", "force": [0.0, 100.0]}, dict(load, body="b")]}


def test_damper_terminal_velocity_and_ledger(tmp_path):
    """Under a force F against a damper c the body tends to F / c; the damper's work is
    booked as dissipation (the ledger closes), and its reaction is -c v."""
    out = tmp_path / "d.h5"
    hybrid.run(_block({"damper": [0.0, 50.0]}, dt=1e-5), out=out)
    with h5py.File(out) as f:
        v = f["bodies/b/velocity"][:, 1]
        r = f["loads/1/reaction"][:, 1]
        e = {k: f["energy/" + k][:] for k in f["energy"]}
    m = 2700e-6 * 100.0  # internal mass units
    t = np.arange(6) * 0.01
    exact = 2.0 * (1.0 - np.exp(-50.0 * t / m))  # F / c = 2 m/s, time constant m / c
    assert v == pytest.approx(exact, rel=1e-3, abs=1e-6)
    assert r == pytest.approx(-50.0 * v, rel=1e-9)
    assert e["dissipated"][-1] > 0
    bal = e["kinetic"] + e["dissipated"] - e["external_work"]
    assert np.max(np.abs(bal)) < 1e-6 * e["external_work"][-1]


def test_damper_table_released():
    """A damper table released to 0 leaves the body free: it accelerates at F / m again."""
    res = hybrid.run(_block({"damper_table": [[0, 0, 50.0], [0.02, 0, 50.0], [0.03, 0, 0.0]]}))
    st = res.scene.state.comp[0]
    m = 2700e-6 * 100.0
    v_release = 2.0 * (1.0 - np.exp(-50.0 * 0.02 / m))
    # from 0.03 us on the body is free under 100 N/m
    assert st["u"][0, 1] > v_release + 100.0 / m * 0.015


@pytest.mark.parametrize("load, msg", [
    ({"damper": [0.0, -1.0]}, ">= 0"),
    ({"damper": [0.0, 0.0]}, "does nothing"),
    ({"damper": [0.0, "free"]}, "number"),
    ({"damper_table": [[0, 0, -5.0]]}, ">= 0"),
])
def test_damper_bad_values_refused(load, msg):
    with pytest.raises(CaseError, match=msg):
        hybrid.load_case(_block(load))


def test_damper_refused_on_deformable_body():
    case = _block({"damper": [0.0, 1.0]})
    case["materials"]["co"] = {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0}
    case["bodies"][0].update(model="fem", material="co")
    case["loads"] = [{"body": "b", "edge": "top", "damper": [0.0, 1.0]}]
    with pytest.raises(CaseError, match="rigid"):
        hybrid.load_case(case)


def test_damper_bounds_the_step():
    """With no spring in the scene the damper's rate c / m sets the critical step 2 m / c."""
    scene = hybrid.build_scene(hybrid.load_case(_block({"damper": [0.0, 50.0]})))
    m = 2700e-6 * 100.0
    assert scene.state.dt_critical == pytest.approx(2.0 * m / 50.0, rel=1e-12)


def test_damper_dead_band_limits_the_speed(tmp_path):
    """With a dead band b the damper acts on |v| - b only: terminal speed b + F / c, no
    force while the body is slower than b (a speed limiter for a compaction)."""
    out = tmp_path / "d.h5"
    case = _block({"damper": [0.0, 1000.0], "dead_band": [0.0, 3.0]}, dt=1e-5)
    hybrid.run(case, out=out)
    with h5py.File(out) as f:
        v = f["bodies/b/velocity"][:, 1]
        r = f["loads/1/reaction"][:, 1]
        e = {k: f["energy/" + k][:] for k in f["energy"]}
    assert v[-1] == pytest.approx(3.0 + 100.0 / 1000.0, rel=1e-4)
    assert r[-1] == pytest.approx(-100.0, rel=1e-3)
    bal = e["kinetic"] + e["dissipated"] - e["external_work"]
    assert np.max(np.abs(bal)) < 1e-6 * e["external_work"][-1]
    slow = _block({"damper": [0.0, 1000.0], "dead_band": [0.0, 3.0]}, dt=1e-5)
    slow["loads"][0]["force"] = [0.0, 1.0]  # reaches only 1 / 0.27 * 0.05 = 0.19 m/s
    res = hybrid.run(slow)
    assert res.scene.state.comp[0]["u"][0, 1] == pytest.approx(1.0 / (2700e-6 * 100) * 0.05, rel=1e-9)


def test_damper_dead_band_only_with_a_damper():
    case = _block({"damper": [0.0, 1.0]})
    case["loads"][0]["dead_band"] = [0.0, 1.0]
    with pytest.raises(CaseError, match="dead_band goes with"):
        hybrid.load_case(case)
