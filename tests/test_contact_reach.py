"""``[run] dt_contact_reach``: the estimate counts the Mohr-Coulomb springs that can close
before the next estimate, not every candidate (hybrid.integrate._reachable)."""

import dataclasses

import numpy as np
import pytest

import hybrid
from hybrid.case import load_case
from hybrid.errors import CaseError
from hybrid.integrate import _estimate, energies
from tests.helpers import assert_same_state, mc, restored, rigid_case


def _pack(reach=None, duration=0.1):
    """Twelve rigid discs in two rows between a fixed wall and a lid pressed at 10 MPa,
    periodic in x, thrown at each other."""
    period = 12.3
    bodies = [{"name": "wall", "group": "wall", "rectangle": [0.0, -2.0, period, 0.0],
               "node_spacing": 0.25, "fixed": True},
              {"name": "lid", "group": "lid", "rectangle": [0.0, 4.1, period, 5.1],
               "node_spacing": 0.25, "velocity": [0.0, -2.0]}]
    rng = np.random.default_rng(7)
    for row in range(2):
        for k in range(6):
            c = [1.05 + 2.05 * k + 0.5 * row, 1.02 + 2.02 * row]
            bodies.append({"name": f"d{row}{k}", "group": "debris", "disc": {"center": c, "radius": 1.0},
                           "node_spacing": 0.2,
                           "velocity": [float(rng.uniform(-2.0, 2.0)), float(rng.uniform(-2.0, 2.0))]})
    case = rigid_case(bodies, [mc("wall", "debris"), mc("debris", "debris"), mc("lid", "debris")],
                      duration=duration, dt_safety=0.5, output_interval=duration / 4, periodic_x=period,
                      loads=[{"body": "lid", "force": [0.0, -10.0 * period]}])
    if reach is not None:
        case["run"]["dt_contact_reach"] = reach
    return case


def test_the_key_is_off_by_default_and_refused_outside_0_1():
    assert load_case(_pack()).run["dt_contact_reach"] == "candidates"
    assert load_case(_pack(0.25)).run["dt_contact_reach"] == 0.25
    for bad in (0.0, -0.1, 1.5, "half"):
        with pytest.raises(CaseError, match="dt_contact_reach"):
            load_case(_pack(bad))


def test_every_contact_that_closes_was_counted_by_the_estimate_of_its_step(monkeypatch):
    """The invariant the step relies on: a record in contact at the end of a step (whose
    force the step's last half kick applies) was among the records counted by the
    estimate that set the step, new candidates of a rebuild included."""
    import hybrid.integrate as integrate

    counted = {}
    inner = integrate._reachable

    def recording(model, rec):
        out = inner(model, rec)
        counted["keys"] = set(zip(out["a_point"].tolist(), out["b_body"].tolist())) if out["count"] else set()
        return out

    monkeypatch.setattr(integrate, "_reachable", recording)
    f = 0.25
    sc = hybrid.build_scene(_pack(f))
    st, iface = sc.state, sc.model.interface
    closed_seen = 0
    for _ in range(3000):
        keys = counted["keys"]
        sc.step()
        rec = iface.contact_records(st.iface)
        if not rec["count"]:
            continue
        closed = rec["closed"] & ~iface.law_is_czm[rec["law"]]
        if not closed.any():
            continue
        closed_seen += 1
        now = set(zip(rec["a_point"][closed].tolist(), rec["b_body"][closed].tolist()))
        assert now <= keys, now - keys
    assert closed_seen > 500
    # estimated between rebuilds, not only at them
    assert st.timestep["counts"].sum() > 2 * st.iface["n_rebuilds"][0]


@pytest.mark.parametrize("reach, gap", [(None, 0.3), (0.25, 0.03), (0.25, 0.3)])
def test_a_body_at_rest_under_a_load_does_not_step_through_a_wall(reach, gap):
    """No spring to bound the step and no velocity: the step is still capped by the load's
    acceleration (the drift of the next step), so the disc lands on the wall, with every
    candidate counted (the gap beyond the skin) as with the reach."""
    bodies = [{"name": "wall", "group": "wall", "rectangle": [-3.0, -2.0, 3.0, 0.0], "node_spacing": 0.25,
               "fixed": True},
              {"name": "disc", "group": "debris", "disc": {"center": [0.0, 1.0 + gap], "radius": 1.0},
               "node_spacing": 0.2}]
    case = rigid_case(bodies, [mc("wall", "debris")], duration=0.3, dt_safety=0.5, output_interval=0.05,
                      loads=[{"body": "disc", "force": [0.0, -20.0]}])
    if reach is not None:
        case["run"]["dt_contact_reach"] = reach
    sc = hybrid.build_scene(case)
    iface = sc.model.interface
    assert gap > iface.skin or reach is not None
    deepest = 0.0
    while sc.state.t < 0.3:
        sc.step()
        rec = iface.contact_records(sc.state.iface)
        deepest = min(deepest, float(rec["gap"].min()) if rec["count"] else 0.0)
        assert sc.state.comp[0]["q"][1, 1] > 0.5, "the disc went through the wall"
    assert -0.05 < deepest < 0.0  # it landed, and rests on the wall


def test_the_assembled_estimate_takes_the_reach():
    from tests.io.cases import deformable_case

    case = deformable_case()
    case["run"]["dt_estimate"] = "lanczos"
    base = hybrid.build_scene(case)
    case["run"]["dt_contact_reach"] = 0.25
    sc = hybrid.build_scene(case)
    assert sc.model.dt_contact_reach == 0.25
    sc.step(20)
    assert sc.state.dt_critical >= base.state.dt_critical


def test_a_fixed_step_keeps_every_candidate():
    case = _pack(0.25)
    case["run"]["dt"] = 1e-5
    assert hybrid.build_scene(case).model.dt_contact_reach is None


def test_the_bound_counts_fewer_springs_and_stays_above_every_closed_one():
    """At a state of the pack with contacts closed, the reach estimate lies between the
    estimate of every candidate and that of the closed contacts alone."""
    sc = hybrid.build_scene(_pack())
    sc.step(300)
    m, st = sc.model, sc.state
    rec = m.interface.contact_records(st.iface)
    assert np.sum(rec["gap"] < 0) > 5
    dt_all = _estimate(m, st)[0]
    dt_reach = _estimate(dataclasses.replace(m, dt_contact_reach=0.25), st)[0]
    dt_closed = _estimate(dataclasses.replace(m, dt_contact_reach=1e-12), st)[0]
    assert dt_all < dt_reach <= dt_closed


def test_the_pack_runs_with_a_longer_step_and_keeps_its_energy(tmp_path):
    res0 = hybrid.run(_pack(), out=tmp_path / "all.h5")
    res1 = hybrid.run(_pack(0.25), out=tmp_path / "reach.h5")
    assert res1.stats["steps"] < 0.8 * res0.stats["steps"]
    for res in (res0, res1):
        assert abs(energies(res.scene.model, res.scene.state)["error"]) < 1e-2


def test_a_checkpoint_keeps_the_positions_of_the_last_estimate(tmp_path):
    """Restored mid-way, the scene steps on bit for bit: the positions of the last estimate
    travel with the checkpoint."""
    a = hybrid.build_scene(_pack(0.25))
    a.step(250)
    b = restored(a, tmp_path / "c.checkpoint")
    a.step(400)
    b.step(400)
    assert_same_state(a, b)


def test_an_estimate_rebuilds_the_lists_once_points_have_moved_past_what_the_reach_allows():
    """A pair outside the lists was a skin apart at the last rebuild: the estimate rebuilds
    them first once a point has moved (1 - f) skin / 2 since, so that no pair outside them
    can close before the next estimate."""
    from hybrid.integrate import _choose_dt

    f = 0.25
    sc = hybrid.build_scene(_pack(f))
    st, iface = sc.state, sc.model.interface
    n0 = int(st.iface["n_rebuilds"][0])
    st.iface["x_ref"][:] = st.iface["x"]
    st.iface["x_ref"][0, 1] -= 0.49 * (1.0 - f) * iface.skin  # as if point 0 had moved this far
    _choose_dt(sc.model, st)
    assert int(st.iface["n_rebuilds"][0]) == n0
    st.iface["x_ref"][0, 1] -= 0.02 * (1.0 - f) * iface.skin
    _choose_dt(sc.model, st)
    assert int(st.iface["n_rebuilds"][0]) == n0 + 1
    assert np.array_equal(st.iface["x_ref"], st.iface["x"])


def _grains(reach):
    """Two neo-Hookean meshfree grains thrown at each other over a fixed wall, periodic."""
    L = 8.0
    bodies = [{"name": "wall", "group": "wall", "model": "rigid", "material": "rock",
               "rectangle": [0.0, -1.0, L, 0.0], "node_spacing": 0.25, "fixed": True}]
    bodies += [{"name": f"g{k}", "group": "grains", "model": "meshfree", "material": "co",
                "rectangle": [0.6 + 4 * k, 0.05, 3.4 + 4 * k, 1.55], "node_spacing": 0.25,
                "velocity": [30.0 * (1 - 2 * k), -10.0]} for k in range(2)]
    case = {"run": {"duration": 0.05, "periodic_x": L, "dt_safety": 0.5, "output_interval": 0.01},
            "materials": {"co": {"model": "neo-hookean", "E": 2110.0, "nu": 0.3, "density": 8900.0},
                          "rock": {"model": "rigid", "density": 2700.0}},
            "bodies": bodies,
            "contacts": [mc("grains", "grains"), mc("grains", "wall")]}
    if reach is not None:
        case["run"]["dt_contact_reach"] = reach
    return case


@pytest.mark.parametrize("reach", [None, 0.25])
def test_the_bulk_stiffening_is_computed_at_the_estimates_that_follow_a_rebuild(monkeypatch, tmp_path, reach):
    """The tangent pass (`bulk_omega2_change`, or its share of the force pass that a
    rebuild's estimate follows, `compute_forces_and_bulk_change`) runs once for every
    estimate of the default mode (each follows a rebuild); with the reach, the estimates
    between two rebuilds keep the value of the rebuild's, and a checkpoint carries it (the
    resumed scene keeps its bits)."""
    from hybrid.meshfree.component import MeshfreeComponent

    calls, box = [], {}
    real = MeshfreeComponent.bulk_omega2_change
    real_fused = MeshfreeComponent.compute_forces_and_bulk_change

    def counted(self, st):
        if "scene" in box:
            calls.append(int(box["scene"].state.iface["n_rebuilds"][0]))
        return real(self, st)

    def counted_fused(self, st, t):
        if "scene" in box:
            calls.append(int(box["scene"].state.iface["n_rebuilds"][0]))
        return real_fused(self, st, t)

    monkeypatch.setattr(MeshfreeComponent, "bulk_omega2_change", counted)
    monkeypatch.setattr(MeshfreeComponent, "compute_forces_and_bulk_change", counted_fused)
    sc = box["scene"] = hybrid.build_scene(_grains(reach))
    n0 = int(sc.state.timestep["counts"].sum())
    sc.step(300)
    estimates = int(sc.state.timestep["counts"].sum()) - n0
    assert sc.state.timestep["bulk_change"][1:].max() > 0.0  # strained: the pass counts
    if reach is None:
        assert len(calls) == estimates
    else:
        assert len(calls) == len(set(calls)) < 0.6 * estimates  # once per rebuild
    b = restored(sc, tmp_path / "c.checkpoint")
    sc.step(200)
    b.step(200)
    assert_same_state(sc, b)


@pytest.mark.parametrize("reach", [None, 0.25])
def test_the_force_pass_makes_the_rebuilds_tangent_pass_with_the_same_bits(monkeypatch, reach):
    """After a rebuild the meshfree forces make the estimate's tangent pass over the same
    Gauss points (`compute_forces_and_bulk_change`); against the forces and a pass of its
    own (the base class's two calls), the run keeps every bit, and the fused pass ran."""
    from hybrid.component import Component
    from hybrid.meshfree.component import MeshfreeComponent

    fused = hybrid.build_scene(_grains(reach))
    fused.step(300)
    n_fused = int(fused.state.iface["n_rebuilds"][0])
    monkeypatch.setattr(MeshfreeComponent, "compute_forces_and_bulk_change",
                        Component.compute_forces_and_bulk_change)
    two = hybrid.build_scene(_grains(reach))
    two.step(300)
    assert n_fused > 3 and fused.state.timestep["bulk_change"][1:].max() > 0.0
    assert_same_state(fused, two)
