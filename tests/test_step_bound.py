"""What bounds the step: recorded at every estimate, saved per frame in /timestep, printed
by hybrid info."""

import os
import subprocess
import sys

import h5py
import numpy as np

import hybrid
from hybrid.integrate import LIMIT_TERMS, limit_text
from tests.io.cases import deformable_case
from tests.test_wear import _row_of_grains

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _term(scene):
    return LIMIT_TERMS[int(scene.state.timestep["limit"][0])]


def test_contact_bounds_a_rigid_impact():
    sc = hybrid.build_scene(os.path.join(ROOT, "cases/flat_impact.toml"))
    assert _term(sc) == "contact"
    words = limit_text(sc.model, sc.state.timestep["limit"])
    assert "wall-debris" in words or "debris-wall" in words
    assert "block" in words or "wall" in words


def test_bonds_bound_a_bonded_row():
    sc = hybrid.build_scene(_row_of_grains())
    assert _term(sc) == "bonds"
    assert "grains" in limit_text(sc.model, sc.state.timestep["limit"])


def test_bulk_bounds_a_stiff_base_and_the_term_moves_with_the_stiffness():
    case = deformable_case()
    sc = hybrid.build_scene(case)
    assert _term(sc) == "bulk"
    assert sc.model.components[int(sc.state.timestep["limit"][1])].kind == "fem"
    for c in case["contacts"]:  # bonds 100 times stiffer: now they bound the step
        if c["law"] == "czm":
            c["k0"] = 1e8
    sc = hybrid.build_scene(case)
    assert _term(sc) == "bonds"


def test_timestep_saved_per_frame_and_printed(tmp_path):
    out = tmp_path / "r.h5"
    res = hybrid.run(os.path.join(ROOT, "cases/flat_impact.toml"), out=out)
    with h5py.File(out, "r") as f:
        g = f["timestep"]
        n = len(f["time"])
        assert g["dt"].shape == (n,) and g["dt_critical"].shape == (n,) and g["limit"].shape == (n, 5)
        assert g["estimates"].shape == (n, len(LIMIT_TERMS)) and len(g["bound"]) == n
        assert list(g.attrs["terms"]) == list(LIMIT_TERMS)
        assert np.all(np.diff(g["estimates"][:].sum(axis=1)) >= 0)
        assert np.min(g["dt_critical"][:]) == res.stats["dt_critical"]
    r = subprocess.run([sys.executable, "-m", "hybrid.cli", "info", str(out)], capture_output=True, text=True)
    assert r.returncode == 0 and "step bound" in r.stdout and "contact" in r.stdout
