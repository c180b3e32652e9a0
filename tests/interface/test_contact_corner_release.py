"""A contact that leaves its face round a convex corner of the other body.

The wedge's apex sweeps across the top face of a fixed block at high speed: each of the block's
top nodes meets the wedge's front flank, is pushed along it to the apex and goes round it
onto the rear flank, where it opens.  With a contact damper the traction of such a short
contact is mostly the damper's, so the law's bookkeeping of the steps in which the face
changes decides the energy balance (docs/physics.md section 3, "Impacts and the step").
"""

import numpy as np
import pytest

from tests.verification.czm_cases import MATERIALS, InterfaceWork, build

DURATION = 0.03  # µs: the apex crosses the fixed block's 0.5 µm top at 50 m/s (0.02 µs)


def _wedge_case(damping, dt_safety=0.3):
    wedge = [[-1.7, 1.0], [-0.8, -0.03], [0.1, 1.0]]  # apex 0.03 µm below the block's top
    return {
        "run": {"duration": DURATION, "dt": "auto", "dt_safety": dt_safety, "output_interval": DURATION},
        "materials": {k: dict(v) for k, v in MATERIALS.items()},
        "bodies": [
            {"name": "lo", "group": "lo", "model": "rigid", "material": "rock", "node_spacing": 0.05,
             "polygon": [[-0.25, -0.5], [0.25, -0.5], [0.25, 0.0], [-0.25, 0.0]], "fixed": True},
            {"name": "hi", "group": "hi", "model": "rigid", "material": "rock", "node_spacing": 0.1,
             "polygon": wedge, "velocity": [50.0, 0.0]},
        ],
        "contacts": [{"between": ["lo", "hi"], "law": "mohr-coulomb", "k_n": 1.0e5, "mu": 0.0,
                      "damping": damping}],
    }


def _sweep(case):
    sc = build(case)
    w = InterfaceWork(sc)
    closed = 0
    while sc.state.t < DURATION:
        sc.step()
        w.update()
        closed = max(closed, int(np.count_nonzero(sc.state.iface["grp_fn"] != 0.0)))
    return w.balance(), closed


@pytest.mark.xfail(strict=True, reason=(
    "two errors of the contact at a convex corner swept at the motion cap's step (0.25 skin): "
    "the depth min(d1, d2) has a kink at the corner's bisector, so the normal turns by the "
    "corner's angle inside one step (undamped: 0.11 of 0.59 uJ/m stored); and the onset "
    "correction of a traction that is mostly the damper's, which grows 42 -> 77 N/m between "
    "the first two steps (damped: 1.3 %); docs/physics.md section 3"))
@pytest.mark.parametrize("damping", [0.0, 0.3])
def test_energy_balance_of_contacts_leaving_round_a_corner(damping):
    """The interface's work equals its stored energy change plus its dissipation within
    2e-3 of the largest of them, with and without the damper."""
    (work, rhs, err, ds, dd), closed = _sweep(_wedge_case(damping))
    assert closed > 0 and abs(work) > 1e-6
    if damping:
        assert dd > 0.0
    assert abs(err) < 2e-3, (work, ds, dd, err)


@pytest.mark.slow
def test_energy_balance_of_the_plough_with_contact_dampers():
    """The substrate study's plough (rigid base variant, frictionless, dampers 0.3) to
    0.1 µs: its ploughing indenter's corners sweep bonded grains' corners at 50 m/s, where a
    contact that is mostly its damper's traction changes face or opens off another face
    than the one it pressed on.  The interface's work against its books: 9.8e-5 µJ/m over
    the run (0.092 before those steps were booked at the rates along the old face, which
    also booked 0.008 µJ/m of dissipation where 0.021 is)."""
    from hybrid.case import load_case
    from hybrid.scene import build_scene
    from hybrid.study._substrates_scene import plough_case

    t = plough_case("rigid", passes=1)
    for c in t["contacts"]:
        if c["law"] == "mohr-coulomb":
            c["mu"] = 0.0
    sc = build_scene(load_case(t))
    w = InterfaceWork(sc)
    while sc.state.t < 0.1:
        sc.step()
        w.update()
    work, rhs, err, ds, dd = w.balance()
    assert abs(work - rhs) < 1e-3, (work, rhs, ds, dd)
    assert dd > 0.01  # the dampers worked (0.021 µJ/m)
