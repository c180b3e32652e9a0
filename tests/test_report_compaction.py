"""The compaction check of ``hybrid report``: the state when sliding starts."""

import pytest

import hybrid
from hybrid.io.frames import open_result
from hybrid.report.compaction import compaction_check, sliding_start


def test_sliding_start_from_the_loads():
    assert sliding_start({"loads": [{"body": "w", "velocity": [5.0, "free"]}]}) == ("w", 0.0)
    rows = [[0, 0, "free"], [0.4, 0, "free"], [0.5, 50, "free"]]
    assert sliding_start({"loads": [{"body": "w", "force": [0, 1.0]},
                                    {"body": "w", "velocity_table": rows}]}) == ("w", 0.4)
    assert sliding_start({"loads": [{"body": "w", "velocity": ["free", 1.0]}]}) is None


def test_compaction_check_reads_the_frame_before_sliding(tmp_path):
    """A debris block moving at 2 m/s (and spinning) and a workpiece pushed in y: the check
    gives the block's kinetic energy 0.5 m v^2 + 0.5 I w^2 and the workpiece's normal speed
    at the last frame before the sliding starts."""
    case = {"run": {"duration": 0.05, "output_interval": 0.01, "dt": 1e-4},
            "materials": {"rock": {"model": "rigid", "density": 2700.0}},
            "bodies": [{"name": "d", "group": "debris", "model": "rigid", "material": "rock",
                        "rectangle": [0, 0, 2, 1], "node_spacing": 0.5, "velocity": [2.0, 0.0],
                        "angular_velocity": 0.5},
                       {"name": "w", "group": "workpiece", "model": "rigid", "material": "rock",
                        "rectangle": [0, -10, 10, -5], "node_spacing": 1.0}],
            "loads": [{"body": "w", "force": [0.0, 27.0]},
                      {"body": "w", "velocity_table": [[0, 0, "free"], [0.025, 0, "free"], [0.04, 5, "free"]]}]}
    hybrid.run(case, out=tmp_path / "c.h5")
    with open_result(tmp_path / "c.h5") as res:
        c = compaction_check(res)
    assert c["t_us"] == pytest.approx(0.02)
    m = 2700e-6 * 2.0
    inertia = 2700e-6 * 2.0 * (2.0**2 + 1.0**2) / 12
    assert c["debris_kinetic_energy"] == pytest.approx(0.5 * m * 4.0 + 0.5 * inertia * 0.25, rel=1e-9)
    m_w = 2700e-6 * 50.0
    assert c["workpiece_normal_speed"] == pytest.approx(27.0 / m_w * 0.02, rel=1e-9)
    assert c["ke_over_work"] == pytest.approx(c["debris_kinetic_energy"] / c["external_work"])
