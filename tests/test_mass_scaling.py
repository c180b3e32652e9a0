"""``bond_mass_scaling``: M' = M + alpha K_bond solved exactly, translations keep their mass,
the step grows to the bulk's, the run stays stable and its ledger converges."""

import numpy as np
import pytest

import hybrid
from hybrid.errors import CaseError
from hybrid.integrate import energies, initialise, mass_scaler
from tests.helpers import assert_same_state, restored
from tests.test_spectrum import bonded_grains, energy_growth, rigid_row


def scaled(c=1.0):
    case = bonded_grains("lanczos")
    case["run"]["bond_mass_scaling"] = c
    return case


def _correct(sms, v_before):
    """Turn the lumped kick that took the bonded DOFs' velocities from ``v_before``
    (`BondMassScaling.velocities`) to the current ones into the kick of ``M'``: the Woodbury
    correction of the velocity change itself, the form the step's shared solve replaces."""
    v = sms.velocities()
    v -= sms.minv * (sms.BT @ sms._solve(sms.B @ (v - v_before)))
    for key, cs, lo, hi, idx in sms._where:
        cs[key].reshape(-1)[idx] = v[lo:hi]


def _kick_pair(sms, dv0):
    """(velocities before, after the correction) of a lumped kick dv0 on the DOFs the
    bonds move (`BondMassScaling.free` order)."""
    v1 = sms.velocities()
    v0 = v1 - dv0
    _correct(sms, v0)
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


def _break(state, bonds):
    """Mark ``bonds`` (indices of the interface's bond arrays) broken, as the law does."""
    from hybrid.laws.czm import HIST_BROKEN

    state.iface["bond_hist"][bonds, HIST_BROKEN] = 1.0


def test_broken_bonds_leave_the_scaled_mass_by_a_downdate_of_the_same_factor():
    """Bonds that break are dropped from the factor (no new factorisation): the kick is then
    that of M + alpha K of the remaining bonds, and the same as a factor made anew gives;
    past `MAX_DROPPED_ROWS` the factor is made anew on the intact bonds."""
    from hybrid.mass_scaling import MAX_DROPPED_ROWS

    sc = hybrid.build_scene(scaled())
    st = sc.state
    sms = mass_scaler(sc.model, st)
    factors = sms._factors
    gone = sms.bond_index[[1, 4, 5]]
    _break(st, gone)
    assert mass_scaler(sc.model, st) is sms and sms._factors is factors  # the same factor
    assert sms.n_intact == len(st.iface["bond_hist"]) - 3 and list(sms._rows) == [2, 3, 8, 9, 10, 11]
    dv0 = np.random.default_rng(1).standard_normal(len(sms.free))
    v0, v1 = _kick_pair(sms, dv0)
    k_live = np.where(np.isin(np.repeat(sms.bond_index, 2), gone), 0.0, sms.k)
    K = sms.BT @ (k_live[:, None] * sms.B.toarray())
    M = np.diag(1.0 / sms.minv)
    want = np.linalg.solve(M + sms.alpha * K, M @ dv0)
    assert np.allclose(v1 - v0, want, rtol=1e-8, atol=1e-12 * np.abs(want).max())
    # a factor made anew on the intact bonds alone kicks the same
    st.iface.pop("bms_factored")
    st.scratch.clear()
    fresh = mass_scaler(sc.model, st)
    assert fresh is not sms and fresh.n_bonds == sms.n_bonds - 3 and fresh._down is None
    assert np.array_equal(fresh.free, sms.free)
    for key, cs, lo, hi, idx in sms._where:  # the velocities before the kick pair
        cs[key].reshape(-1)[idx] = v0[lo:hi] + dv0[lo:hi]
    _, v2 = _kick_pair(fresh, dv0)
    assert np.allclose(v2, v1, rtol=1e-10, atol=1e-12 * np.abs(v1).max())
    # the bonds' added kinetic energy counts the remaining bonds only
    bv = sms.B @ sms.velocities()
    assert sms.added_kinetic() == pytest.approx(0.5 * sms.alpha * np.sum(k_live * bv * bv), rel=1e-12)
    assert fresh.added_kinetic() == pytest.approx(sms.added_kinetic(), rel=1e-10)
    # past the limit: a new factor on the intact bonds
    more = fresh.bond_index[:MAX_DROPPED_ROWS // 2 + 1]
    assert len(more) < fresh.n_bonds
    _break(st, more)
    again = mass_scaler(sc.model, st)
    assert again is not fresh and again._down is None and again.n_bonds == fresh.n_bonds - len(more)
    assert np.array_equal(st.iface["bms_factored"], np.isin(np.arange(len(st.iface["bond_hist"])),
                                                            again.bond_index))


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


def test_the_triangular_solves_match_superlu_on_random_sparse_systems():
    """`hybrid.kernels.sparse_solve` against SuperLU's own solve: symmetric positive definite
    systems like the scaling's S, and a non-symmetric one whose pivoting permutes rows."""
    import scipy.sparse as sp
    from scipy.sparse.linalg import splu

    from hybrid.kernels.sparse_solve import lu_factors, lu_solve

    rng = np.random.default_rng(4)
    for n, sym in ((1, True), (40, True), (300, True), (300, False)):
        A = sp.random(n, n, density=min(1.0, 6.0 / n), random_state=rng, format="csr")
        A = A @ A.T + sp.identity(n) if sym else A + sp.diags(rng.uniform(-3, 3, n)) + sp.random(n, n, 0.02, random_state=rng)
        lu = splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A")
        if not sym:
            assert not np.array_equal(lu.perm_r, lu.perm_c)  # rows pivoted: both maps count
        b = rng.standard_normal(n)
        x = lu_solve(*lu_factors(lu), b)
        want = lu.solve(b)
        assert np.allclose(x, want, rtol=1e-10, atol=1e-12 * np.abs(want).max())
        assert np.abs(A @ x - b).max() < 1e-9 * np.abs(b).max()


def _kdk_with_correct(sc, h):
    """One step as `hybrid.integrate.step` made it before the half kicks shared their
    solve: each half kick corrected by its own velocity difference (`_correct`)."""
    from hybrid.integrate import _forces

    m, st = sc.model, sc.state
    sms = mass_scaler(m, st)
    v0 = sms.velocities()
    for c, cs in zip(m.components, st.comp):
        c.kick(cs, 0.5 * h, st.t + 0.5 * h)
    _correct(sms, v0)
    for c, cs in zip(m.components, st.comp):
        c.drift(cs, h, st.t)
    st.t += h
    _forces(m, st, h)
    v0 = sms.velocities()
    for c, cs in zip(m.components, st.comp):
        c.kick(cs, 0.5 * h, st.t)
    _correct(sms, v0)
    st.step += 1


def test_the_half_kicks_share_one_solve_and_step_as_two_would():
    """One solve per force evaluation (`kick_correction` scaled by each half kick's step),
    against a step whose half kicks each solve for their own velocity change: the same
    motion to round-off, and one solve per force evaluation."""
    a, b = hybrid.build_scene(scaled()), hybrid.build_scene(scaled())
    for sc in (a, b):
        rng = np.random.default_rng(5)
        for c, cs in zip(sc.model.components, sc.state.comp):
            cs[c.dof_keys[0]] += 1e-2 * rng.standard_normal(cs[c.dof_keys[0]].shape)
    sms = mass_scaler(a.model, a.state)
    calls = []
    real = sms._solve
    sms._solve = lambda r: calls.append(1) or real(r)
    hs = a.state.dt * np.array([0.9, 0.5, 0.7, 0.9, 0.3] * 8)  # the step may change between steps
    for h in hs:
        a.step(dt=h)
        _kdk_with_correct(b, h)
    # the forces of the set-up, then one per step
    assert mass_scaler(a.model, a.state) is sms and len(calls) == len(hs) + 1
    moved = 0.0
    for c, ca, cb in zip(a.model.components, a.state.comp, b.state.comp):
        for key in c.dof_keys[:1] + ("node_u",) if "node_u" in ca else c.dof_keys[:1]:
            scale = np.abs(cb[key]).max()
            assert np.allclose(ca[key], cb[key], rtol=0, atol=1e-9 * scale), key
            moved = max(moved, np.abs(ca[key] - cb[key]).max() / scale)
    assert moved < 1e-9


def test_a_scaled_run_resumes_from_a_checkpoint_bit_for_bit(tmp_path):
    """A restored scene steps on with the same bits as the one that wrote it: its scaling
    is built on the restored arrays (not on those of the scene the checkpoint loader built
    first), and the kick's solve is made from the forces, which the checkpoint holds."""
    a = hybrid.build_scene(scaled())
    rng = np.random.default_rng(6)
    for c, cs in zip(a.model.components, a.state.comp):
        cs[c.dof_keys[0]] += 1e-2 * rng.standard_normal(cs[c.dof_keys[0]].shape)
    a.step(30)
    b = restored(a, tmp_path / "c.checkpoint")
    a.step(40)
    b.step(40)
    assert_same_state(a, b)


def test_a_scaled_run_with_broken_bonds_resumes_bit_for_bit(tmp_path):
    """Bonds broken since the factor was made: the restored scene factorises the same bonds
    (``bms_factored``) and drops the same rows, so it steps on with the same bits."""
    a = hybrid.build_scene(scaled())
    rng = np.random.default_rng(6)
    for c, cs in zip(a.model.components, a.state.comp):
        cs[c.dof_keys[0]] += 1e-2 * rng.standard_normal(cs[c.dof_keys[0]].shape)
    a.step(10)
    sms = mass_scaler(a.model, a.state)
    _break(a.state, sms.bond_index[[0, 3]])
    a.step(10)
    assert mass_scaler(a.model, a.state) is sms and len(sms._rows) == 4
    b = restored(a, tmp_path / "c.checkpoint")
    a.step(30)
    b.step(30)
    assert_same_state(a, b)
    assert len(mass_scaler(b.model, b.state)._rows) == 4
