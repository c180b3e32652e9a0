"""Unit tests of every coupling interface: each pair of body models under each law.

A pair is two free bodies touching along y = 0 (``tests/verification/czm_cases.py``); the
upper one is thrown off (cohesive laws: opening and shearing the bond, which stretches,
damages, pulls back and presses) or onto (Mohr-Coulomb: pressing and sliding) the lower
one, a load-unload cycle with no load on either body.  Everything is measured on the
interface's own arrays: the boundary forces ``st["f"]`` and positions ``st["x"]``.
"""

import numpy as np
import pytest

from tests.verification.czm_cases import (InterfaceWork, body_sums, build, pair_case,
                                          pair_moment, rotate_case)

MODELS = ("rigid", "meshfree", "fem")
PAIRS = [(a, b) for i, a in enumerate(MODELS) for b in MODELS[i:]]
LAWS = ("mohr-coulomb", "czm", "czm-fatigue")
#: velocity of the upper body (m/s): cohesive laws thrown off obliquely, contact pressed and slid
THROW = {"mohr-coulomb": (3.0, -3.0), "czm": (4.0, 8.0), "czm-fatigue": (4.0, 8.0)}
LAW_KW = {"czm-fatigue": {"dD_f": 1.0e-4}}
DURATION = 3.0e-3  # µs: several bond oscillations, one contact bounce
IDS = [f"{a}-{b}" for a, b in PAIRS]


def _case(pair, law, **kw):
    return pair_case(pair[0], pair[1], law, v_hi=THROW[law], duration=DURATION,
                     **dict(LAW_KW.get(law, {}), **kw))


def _cycle(case, check=None):
    """Run the cycle; return the scene, its InterfaceWork and the largest body force."""
    sc = build(case)
    w = InterfaceWork(sc)
    fmax = 0.0
    while sc.state.t < DURATION:
        sc.step()
        w.update()
        fmax = max(fmax, float(np.abs(sc.state.iface["f"]).max()))
        if check is not None:
            check(sc)
    return sc, w, fmax


def _tangential_moment(sc):
    """sum over node-side points in Mohr-Coulomb contact of gap * the group's tangential force.
    Intact bonds add nothing: their forces are the exact gradient of the bond energy, which
    does not change under a rotation, so they exert no net moment; nor do the couples of the
    contact tributary's gradient (their forces sum to zero and so do their moments)."""
    st = sc.state.iface
    act = (st["grp_seg"] >= 0) & (st["grp_fn"] != 0.0)
    return float(np.sum(st["grp_gap"][act] * st["grp_ft"][act]))


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("pair", PAIRS, ids=IDS)
def test_coupling_forces_equal_and_opposite(pair, law):
    worst = [0.0, 0.0]

    def check(sc):
        s = body_sums(sc)
        worst[0] = max(worst[0], float(np.abs(s[0] + s[1]).max()))
        worst[1] = max(worst[1], float(np.abs(s[1]).max()))

    _cycle(_case(pair, law), check)
    assert worst[1] > 0.0
    assert worst[0] <= 1e-12 * worst[1]


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("pair", PAIRS, ids=IDS)
def test_coupling_moment_is_tangential_force_times_gap(pair, law):
    """About any point the pair's moment is sum(gap * tangential force) over Mohr-Coulomb
    contacts (node-to-segment: the reaction acts on the segment, offset by the gap) and zero
    for bonds (conservative: the couple gap * p_t is applied to the segment ends)."""
    worst = [0.0, 0.0, 0.0]

    def check(sc):
        m0 = pair_moment(sc, (0.0, 0.0))
        m1 = pair_moment(sc, (7.0, -3.0))
        mt = _tangential_moment(sc)
        scale = float(np.abs(sc.state.iface["f"]).sum()) * 1e-3  # force x 1 nm
        worst[0] = max(worst[0], abs(m0 - m1) / max(scale, 1e-300))
        worst[1] = max(worst[1], abs(m0 - mt) / max(scale, 1e-300))
        worst[2] = max(worst[2], abs(mt))

    _cycle(_case(pair, law), check)
    assert worst[0] < 1e-9 and worst[1] < 1e-9
    if law == "mohr-coulomb":
        assert worst[2] > 0.0  # the moment is not trivially zero


@pytest.mark.parametrize("law", ("czm", "czm-fatigue"))
def test_coupling_moment_zero_at_zero_gap(law):
    """A rigid block slid over a fixed one (velocity load: rotation held) keeps gap 0: the
    interface exerts no moment about any point."""
    case = pair_case("rigid", "rigid", law, duration=DURATION, dt=2e-5, **LAW_KW.get(law, {}))
    case["bodies"][0]["fixed"] = True
    case["loads"] = [{"body": "hi", "velocity": [2.0, 0.0]}]
    worst = [0.0, 0.0]

    def check(sc):
        worst[0] = max(worst[0], abs(pair_moment(sc, (3.0, 2.0))))
        worst[1] = max(worst[1], float(np.abs(sc.state.iface["f"]).sum()))

    _cycle(case, check)
    assert worst[1] > 1.0
    assert worst[0] <= 1e-12 * worst[1]


# ----------------------------------------------------------------------------------------
def _energy_params():
    return [pytest.param(pair, law, id=f"{pair[0]}-{pair[1]}-{law}") for pair in PAIRS for law in LAWS]


@pytest.mark.parametrize("pair,law", _energy_params())
def test_coupling_energy_balance_of_a_cycle(pair, law):
    """Work of the interface forces = change of stored energy + dissipation from the laws'
    own increments, within 1e-3 of the largest of them, at dt_safety 0.1."""
    sc, w, _ = _cycle(_case(pair, law, dt_safety=0.1))
    work, rhs, err, ds, dd = w.balance()
    if law != "mohr-coulomb":
        assert sc.state.iface["bond_hist"][:, 0].max() > 0.0 or law == "czm"
    assert abs(work) > 0.0
    assert abs(err) < 1e-3, (work, ds, dd, err)


def _convergence_params():
    return [pytest.param(pair, law, id=f"{pair[0]}-{pair[1]}-{law}") for pair in PAIRS for law in LAWS]


@pytest.mark.slow
@pytest.mark.parametrize("pair,law", _convergence_params())
def test_coupling_energy_balance_converges_with_dt(pair, law):
    """The balance error falls as dt_safety shrinks (0.1 ... 0.0125): at least in
    proportion to dt from the coarsest to the finest step (the values between may be lower
    than both where two error terms of opposite sign cancel, or sit on a pre-asymptotic
    plateau: a rigid-meshfree fatigue cycle gives 7.4e-6, 6.5e-6, 2.1e-6, 2.1e-7, 2.7e-8 at
    0.1, 0.05, 0.025, 0.0125, 0.00625 with 3 Gauss points in the grain's boundary
    triangles, 2.4e-5, 4.6e-7, 1.6e-6, 2.7e-7 at 0.1 ... 0.0125 with one), or is at
    round-off."""
    steps = (0.1, 0.05, 0.025, 0.0125)
    errs = [abs(_cycle(_case(pair, law, dt_safety=s))[1].balance()[2]) for s in steps]
    print(pair, law, errs)
    assert errs[-1] < 1e-6 or errs[-1] < errs[0] * steps[-1] / steps[0], errs


# ----------------------------------------------------------------------------------------
def _summary(sc, w):
    st = sc.state.iface
    work, rhs, err, ds, dd = w.balance()
    D = np.sort(st["bond_hist"][:, 0]) if "bond_hist" in st else np.zeros(0)
    return {"work": work, "stored": ds, "diss": dd, "D": D,
            "force": float(np.linalg.norm(body_sums(sc)[1]))}


def _same(a, b, rtol):
    for k in ("work", "stored", "diss", "force"):
        assert a[k] == pytest.approx(b[k], rel=rtol, abs=1e-12), k
    np.testing.assert_allclose(a["D"], b["D"], rtol=rtol, atol=1e-9)


MLS_REASON = ("hybrid/meshfree/geometry.py triangulate: Delaunay of the regular node lattice is "
              "degenerate (co-circular nodes), its diagonals follow the round-off of the absolute "
              "coordinates, so the Gauss quadrature and the stiffness change when a grain is moved")


def _mls_params():
    # MLS_REASON was fixed: the background triangulation is made in the body's own frame
    return [pytest.param(p, law, id=f"{p[0]}-{p[1]}-{law}") for p in PAIRS for law in LAWS]


@pytest.mark.parametrize("pair,law", _mls_params())
def test_coupling_invariant_under_rotation(pair, law, tmp_path):
    """The whole pair turned by a quarter turn (any angle for rigid pairs: their boundary
    sampling turns with them; deformable bodies fill their interior on an x-y lattice, which
    only a quarter turn maps onto itself) gives the same energies, damage and force."""
    angle = 0.7 if pair == ("rigid", "rigid") else 0.5 * np.pi
    base = _summary(*_cycle(_case(pair, law))[:2])
    turned = _summary(*_cycle(rotate_case(_case(pair, law), angle, str(tmp_path)))[:2])
    _same(base, turned, 1e-6)


@pytest.mark.parametrize("pair,law", _mls_params())
def test_coupling_invariant_across_periodic_seam(pair, law):
    """Period 20 um: the pair in the middle of the domain and the pair astride the seam x = 0."""
    mid = _summary(*_cycle(_case(pair, law, period=20.0, x0=10.0))[:2])
    seam = _summary(*_cycle(_case(pair, law, period=20.0, x0=0.3))[:2])
    _same(mid, seam, 1e-6)
