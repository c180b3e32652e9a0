"""The interface couples any body that implements the protocol: a truss wheel stand-in."""

import numpy as np

import hybrid
from hybrid.integrate import energies
from hybrid.scene import build_scene
from tests.helpers import mc, rigid_case
from tests.stand_in import SpringWheel


def _scene(block_velocity=(0.0, 0.0), block_fixed=False, wheel_v=(0.0, -1.0)):
    case = hybrid.load_case(rigid_case(
        bodies=[{"name": "block", "group": "debris", "rectangle": [-10.0, -6.0, 10.0, 0.0],
                 "node_spacing": 0.5, "velocity": list(block_velocity), "fixed": block_fixed},
                {"name": "dummy", "group": "wheel", "rectangle": [50.0, 50.0, 51.0, 51.0], "node_spacing": 0.5}],
        contacts=[mc("debris", "wheel", mu=0.3)], dt_safety=0.1, duration=1.0))
    def wheel(first_body, point_offset, threads):
        return SpringWheel(center=(0.0, 3.02), radius=3.0, n=40, mass=2700e-6 * np.pi * 9.0, k=1e5,
                           velocity=wheel_v, first_body=first_body, point_offset=point_offset)

    return build_scene(case, extra_components=[wheel])


def test_protocol_momentum_conserved_between_wheel_and_free_block():
    sc = _scene()
    m, s = sc.model, sc.state
    rig = m.component("rigid")
    wheel = m.components[-1]

    def momentum():
        p = (rig.mass[:, :2] * s.comp[0]["u"][:, :2]).sum(axis=0)
        return p + (wheel.m[:, None] * s.comp[1]["v"]).sum(axis=0)

    p0 = momentum()
    touched = False
    for _ in range(4000):
        sc.step()
        touched |= bool(np.any(s.iface["grp_fn"] > 0)) if len(s.iface["grp_fn"]) else False
    assert touched
    np.testing.assert_allclose(momentum(), p0, rtol=0, atol=1e-12 * np.abs(p0).max())
    assert abs(energies(m, s)["error"]) < 5e-3


def test_protocol_contact_stiffness_adds_to_bulk_in_dt():
    sc = _scene(block_fixed=True)
    wheel = sc.model.components[-1]
    dt = sc.critical_dt()
    assert dt < 2.0 / np.sqrt(wheel.omega2_bulk())  # contact springs lower the bound
    s = sc.state
    vmax = -1.0
    for _ in range(20000):
        sc.step()
        vmax = max(vmax, s.comp[1]["v"][:, 1].mean())
        if vmax > 0.5:
            break
    assert vmax > 0.5  # rebounds, stably, at the automatic step
    assert abs(energies(sc.model, s)["error"]) < 1e-2
