"""``bond_mass_scaling``: M' = M + alpha K_bond solved exactly, translations keep their mass,
the step grows to the bulk's, the run stays stable and its ledger converges."""

import numpy as np
import pytest

import hybrid
from hybrid.errors import CaseError
from hybrid.integrate import energies, initialise, mass_scaler
from tests.test_spectrum import bonded_grains, energy_growth, rigid_row


def scaled(c=1.0):
    case = bonded_grains("lanczos")
    case["run"]["bond_mass_scaling"] = c
    return case


def _kick_pair(sms, dv0):
    """(velocities before, after the correction) of a lumped kick dv0 on the DOFs the
    bonds move (`BondMassScaling.free` order)."""
    v1 = sms.velocities()
    v0 = v1 - dv0
    sms.correct(v0)
    return v0, sms.velocities()


def test_mass_scaling_solves_the_scaled_mass_exactly():
    sc = hybrid.build_scene(scaled())
    sms = mass_scaler(sc.model, sc.state)
    dv0 = np.random.default_rng(0).standard_normal(len(sms.free))
    v0, v1 = _kick_pair(sms, dv0)
    K = (sms.BT @ (sms.k[:, None] * sms.B.toarray()))
    M = np.diag(1.0 / sms.minv)
    want = np.linalg.solve(M + sms.alpha * K, M @ dv0)
    assert np.allclose(v1 - v0, want, rtol=1e-8, atol=1e-12 * np.abs(want).max())
    assert len(sms.free) < sms.n_dof  # interior DOFs are left out


def test_mass_scaling_keeps_the_mass_of_a_translation():
    sc = hybrid.build_scene(scaled())
    sms = mass_scaler(sc.model, sc.state)
    dv0 = np.where(sms.free % 2 == 0, 0.3, 0.0)  # x of every node: (n, 2) arrays, even offsets
    v0, v1 = _kick_pair(sms, dv0)
    assert np.allclose(v1 - v0, dv0, rtol=0, atol=1e-12)
    assert sms.added_kinetic() < 1e-20 + 1e-12 * energies(sc.model, sc.state)["kinetic"]


def test_mass_scaling_lengthens_the_step_and_stays_stable():
    base = hybrid.build_scene(bonded_grains("lanczos")).state.dt_critical
    dt = hybrid.build_scene(scaled(1.0)).state.dt_critical
    assert dt > 3.0 * base
    assert energy_growth(scaled(1.0), 0.9)[1] < 1.1
    assert energy_growth(scaled(4.0), 0.9)[1] < 1.1


def _ledger(frac, T=0.02):
    """Largest |ledger error| over a free vibration of random small velocities."""
    sc = hybrid.build_scene(scaled())
    m, s = sc.model, sc.state
    rng = np.random.default_rng(2)
    for c, cs in zip(m.components, s.comp):
        cs[c.dof_keys[0]] += 1e-3 * rng.standard_normal(cs[c.dof_keys[0]].shape)
    initialise(m, s)
    dt = frac * s.dt_critical
    worst = 0.0
    for _ in range(int(T / dt)):
        sc.step(dt=dt)
        worst = max(worst, abs(energies(m, s)["error"]))
    return worst


def test_mass_scaling_ledger_closes_with_the_added_kinetic_energy():
    # second order (measured 0.062, 0.0148, 0.0037 at 0.4, 0.2, 0.1 of the step): the
    # kinetic energy of the added mass is booked in the ledger
    e1, e2 = _ledger(0.4), _ledger(0.1)
    assert e2 < e1 / 12


def test_mass_scaling_refuses_bonds_on_rigid_bodies():
    case = rigid_row("bounds")
    case["run"]["bond_mass_scaling"] = 1.0
    with pytest.raises(CaseError, match="bond_mass_scaling"):
        hybrid.build_scene(case)


def test_mass_scaling_runs_and_rolls_back(tmp_path):
    import copy

    case = scaled()
    case["run"].update(duration=0.002, output_interval=0.001)
    res = hybrid.run(case, out=tmp_path / "r.h5")
    assert res.stats["completed"]
    sc = hybrid.build_scene(scaled())
    mass_scaler(sc.model, sc.state)
    twin = copy.deepcopy(sc.state)  # the runner's snapshot: derived objects are rebuilt
    assert twin.scratch == {} and mass_scaler(sc.model, twin).n_bonds == mass_scaler(sc.model, sc.state).n_bonds


def test_a_scaled_run_resumes_from_a_checkpoint_bit_for_bit(tmp_path):
    """A restored scene steps on with the same bits as the one that wrote it: its scaling
    is built on the restored arrays (not on those of the scene the checkpoint loader built
    first), and the kick's solve is made from the forces, which the checkpoint holds."""
    from hybrid.io.checkpoint import load_checkpoint, save_checkpoint

    a = hybrid.build_scene(scaled())
    rng = np.random.default_rng(6)
    for c, cs in zip(a.model.components, a.state.comp):
        cs[c.dof_keys[0]] += 1e-2 * rng.standard_normal(cs[c.dof_keys[0]].shape)
    a.step(30)
    save_checkpoint(tmp_path / "c.checkpoint", a)
    b = load_checkpoint(tmp_path / "c.checkpoint")
    a.step(40)
    b.step(40)
    assert a.state.t == b.state.t and a.state.dt == b.state.dt
    sa, sb = a.state.arrays(), b.state.arrays()
    for k in sa:
        assert np.array_equal(sa[k], sb[k]), k
