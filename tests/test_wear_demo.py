"""The wear demo (cases/wear_demo.toml) on a smaller cut: the whole chain steps, balances
its energy and is deterministic.

The cut keeps every component of the demo (meshfree grains bonded to each other and to an
FEM base by the fatigue CZM, rigid Fourier debris, the workpiece under its normal force with
the speed limiter, the wear probe) on a period of 8 um instead of 16, with the sliding
started at t = 0 and the workpiece raised to touch the lowest debris, so that contacts,
friction, damping and the limiter all act within the few hundred steps the default suite
can afford.
"""

import copy
import os
import tomllib

import numpy as np
import pytest

import hybrid
from hybrid.generate import expand
from hybrid.integrate import energies

CASE = os.path.join(os.path.dirname(__file__), "..", "cases", "wear_demo.toml")


def _cut(period=8.0):
    with open(CASE, "rb") as f:
        c = tomllib.load(f)
    c = copy.deepcopy(c)
    old = c["run"]["periodic_x"]
    c["run"]["periodic_x"] = period
    for b in c["bodies"]:
        if "rectangle" in b:
            b["rectangle"][2] = period
    for ld in c["loads"]:
        for key in ("force", "damper"):
            if key in ld:
                ld[key] = [v * period / old for v in ld[key]]
        if "force_table" in ld:
            ld["force_table"] = [[r[0], r[1] * period / old, r[2] * period / old] for r in ld["force_table"]]
        if "velocity_table" in ld:  # sliding from t = 0
            ld.pop("velocity_table")
            ld["velocity"] = [20.0, "free"]
    # the lowest point of the generated debris (the generators draw in order from the seed)
    norm = hybrid.load_case(c)
    rng = np.random.default_rng(norm.run["seed"])
    low = np.inf
    for gen in norm.generators:
        made = expand(gen, norm.run, rng)
        if gen["group"] == "debris":
            low = min(np.min(np.array(b["shape"]["vertices"])[:, 1]) for b in made)
    for b in c["bodies"]:
        if b["name"] == "workpiece":
            b["rectangle"][3] = float(low) - 0.005
            b["velocity"] = [0.0, 6.0]
    return c


def _run(case, steps):
    scene = hybrid.build_scene(hybrid.load_case(case))
    scene.step(steps)
    return scene


def test_wear_demo_cut_balances_and_repeats():
    case = _cut()
    a = _run(case, 600)
    e = energies(a.model, a.state)
    friction, damping = a.state.iface["diss"]
    assert friction > 0.0 and damping > 0.0  # the workpiece drags and hits the debris
    assert abs(e["error"]) < 0.01, e
    assert "bond_pt" in a.state.iface and len(a.state.iface["bond_pt"]) > 0
    b = _run(case, 600)
    for x, y in zip(a.state.arrays().values(), b.state.arrays().values()):
        np.testing.assert_array_equal(x, y)


def test_wear_demo_case_loads():
    case = hybrid.load_case(CASE)
    kinds = {b["model"] for b in case.bodies} | {g.get("model", "rigid") for g in case.generators}
    assert kinds == {"fem", "meshfree", "rigid"}
    assert case.wear is not None
    laws = {c["law"] for c in case.contacts}
    assert laws == {"czm-fatigue", "mohr-coulomb"}
