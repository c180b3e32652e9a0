"""``dt_estimate = "lanczos"``: the assembled bulk + bond eigenvalue is the critical step of
bonded scenes (stable just below it, divergent just above), and tighter than the bounds."""

import numpy as np
import pytest

import hybrid
from hybrid.integrate import LIMIT_TERMS, energies, initialise
from hybrid.spectrum import BondedOperator
from tests.test_wear import _row_of_grains


def bonded_grains(dt_estimate, k0=1e6):
    """Two meshfree grains bonded to each other and to an FEM strip (all free), periodic."""
    L = 8.0
    bodies = [{"name": "base", "group": "base", "model": "fem", "material": "co", "element": "P1",
               "rectangle": [0, 2, L, 3], "node_spacing": 0.25}]
    bodies += [{"name": f"g{k}", "group": "grains", "model": "meshfree", "material": "co",
                "rectangle": [4 * k, 0, 4 * k + 4, 2], "node_spacing": 0.25} for k in range(2)]
    czm = {"law": "czm", "k0": k0, "p_lim": 800.0, "delta_res": 0.02}
    return {"run": {"duration": 1.0, "periodic_x": L, "dt_estimate": dt_estimate},
            "materials": {"co": {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0}},
            "bodies": bodies,
            "contacts": [dict(czm, between=["grains", "grains"]), dict(czm, between=["grains", "base"])]}


def rigid_row(dt_estimate):
    case = _row_of_grains()
    case["loads"] = []
    case["run"]["dt_estimate"] = dt_estimate
    return case


def energy_growth(case, factor, steps=400, seed=1, window=50):
    """Growth of the stored energy over ``steps`` at ``factor`` times the estimated critical
    step, from a small random velocity on every free DOF: (largest over the last ``window``
    steps, largest over the run) over the largest over the first ``window // 10`` steps.
    Velocity Verlet's energy at whole steps oscillates by a factor up to
    1 / (1 - (omega h / 2)^2) on a stable mode, so single readings are no measure; an
    unstable mode grows until it breaks bonds, then stays."""
    sc = hybrid.build_scene(case)
    m, s = sc.model, sc.state
    dt = factor * s.dt_critical
    rng = np.random.default_rng(seed)
    for c, cs in zip(m.components, s.comp):
        v = cs[c.dof_keys[0]]
        v += 1e-4 * rng.standard_normal(v.shape) * (c.dof_inv_mass(cs) > 0)
    initialise(m, s)

    def stored(e):
        return e["kinetic"] + e["elastic"] + e["contact"]

    e = np.zeros(steps)
    for k in range(steps):
        sc.step(dt=dt)
        e[k] = stored(energies(m, s))
    first = e[: max(window // 10, 1)].max()
    return e[-window:].max() / first, e.max() / first


@pytest.mark.parametrize("make", [bonded_grains, rigid_row], ids=["meshfree-fem", "rigid"])
def test_spectrum_estimate_is_the_critical_step(make):
    assert energy_growth(make("lanczos"), 0.9)[1] < 1.1
    for f in (1.1, 1.2):
        assert energy_growth(make("lanczos"), f)[1] > 1e3


def test_spectrum_tighter_than_bounds_and_bounds_stay_safe():
    lan = hybrid.build_scene(bonded_grains("lanczos")).state
    bnd = hybrid.build_scene(bonded_grains("bounds")).state
    assert lan.dt_critical > 1.1 * bnd.dt_critical
    assert energy_growth(bonded_grains("bounds"), 0.99)[1] < 1.1  # the bounds are loose, not wrong
    assert LIMIT_TERMS[int(lan.timestep["limit"][0])] == "bonds"


def test_spectrum_operator_is_symmetric_and_keeps_rigid_translations():
    sc = hybrid.build_scene(bonded_grains("lanczos"))
    op = BondedOperator(sc.model, sc.state)
    rng = np.random.default_rng(0)
    x, y = rng.standard_normal(op.n), rng.standard_normal(op.n)
    assert x @ op.matvec(y) == pytest.approx(y @ op.matvec(x), rel=1e-10)
    # a translation of every body (u = const, i.e. x = M^1/2 const) stores no energy
    s = np.concatenate([np.sqrt(1.0 / c.dof_inv_mass(cs)).ravel() for c, cs in zip(sc.model.components, sc.state.comp)])
    t = s * np.tile([1.0, 0.0], op.n // 2)
    assert np.abs(op.matvec(t)).max() < 1e-9 * np.abs(op.matvec(x)).max()


def test_spectrum_refreshed_when_bonds_break():
    from hybrid.integrate import LANCZOS_REFRESH, _bonded_spectrum
    from hybrid.laws.czm import HIST_BROKEN

    sc = hybrid.build_scene(bonded_grains("lanczos"))
    ts = sc.state.timestep
    w0, n0 = ts["lanczos"][0], ts["lanczos"][1]
    hist = sc.state.iface["bond_hist"]
    hist[: int(np.ceil((1 - LANCZOS_REFRESH) * len(hist))) + 1, HIST_BROKEN] = 1.0
    _bonded_spectrum(sc.model, sc.state)
    assert ts["lanczos"][5] == 2 and ts["lanczos"][1] < n0
    assert ts["lanczos"][0] <= w0 * (1 + 1e-4)  # fewer springs: no larger eigenvalue (to Lanczos tol)
