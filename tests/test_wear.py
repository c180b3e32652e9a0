"""The wear probe: damage and wear levels, roughness moments, ejection, /wear datasets."""

import h5py
import numpy as np
import pytest

import hybrid


def _row_of_grains(pull=20000.0, eject=1.15):
    L = 8.0
    bodies = [{"name": "base", "group": "base", "model": "rigid", "material": "co",
               "rectangle": [0, 0, L, 2], "node_spacing": 0.25, "fixed": True}]
    for k in range(4):
        bodies.append({"name": f"g{k}", "group": "grains", "model": "rigid", "material": "co",
                       "rectangle": [2 * k, -2, 2 * k + 2, 0], "node_spacing": 0.25})
    czm = {"law": "czm", "k0": 1e6, "p_lim": 800.0, "delta_res": 0.002}
    return {"run": {"duration": 0.02, "dt_safety": 0.3, "periodic_x": L, "output_interval": 0.001},
            "materials": {"co": {"model": "rigid", "density": 8900.0}},
            "bodies": bodies,
            "loads": [{"body": "g1", "force": [0.0, -pull]}],
            "contacts": [dict(czm, between=["grains", "grains"]), dict(czm, between=["grains", "base"])],
            "wear": {"group": "grains", "eject_distance": eject}}


def test_wear_pulled_grain_is_ejected_and_counted(tmp_path):
    out = tmp_path / "w.h5"
    hybrid.run(_row_of_grains(), out=out)
    with h5py.File(out) as f:
        h_w, h_d, ej = f["wear/h_w"][:], f["wear/h_d"][:], f["wear/ejected"][:]
        removed = f["energy/removed"][:]
        Ra = f["wear/Ra"][:]
    assert h_w[0] == 0.0 and h_d[0] == 0.0 and Ra[0] == 0.0  # flat initial surface
    assert ej[-1] == 1
    # one grain of four (2 um high) gone: the surface rises by 2 um over a quarter of the period
    assert h_w[-1] == pytest.approx(0.5, abs=0.01)
    assert h_d[-1] == pytest.approx(0.5, abs=0.01)
    assert np.all(h_d >= h_w - 1e-12)
    assert removed[-1] > 0
    assert Ra[-1] == pytest.approx(0.75, abs=0.01)  # two-level profile: Ra = 2 p (1 - p) h


def test_wear_no_ejection_below_strength(tmp_path):
    hybrid.run(_row_of_grains(pull=100.0), out=tmp_path / "w.h5")
    with h5py.File(tmp_path / "w.h5") as f:
        assert f["wear/ejected"][-1] == 0
        assert abs(f["wear/h_w"][-1]) < 1e-3


def test_wear_meshfree_grain_ejected():
    """The same pulled grain as a meshfree body: ejected, frozen, its energy removed."""
    case = _row_of_grains(pull=8000.0)
    case["materials"]["cob"] = {"model": "neo-hookean", "E": 211000.0, "nu": 0.3, "density": 8900.0}
    for b in case["bodies"][1:]:
        b["model"] = "meshfree"
        b["material"] = "cob"
        b["node_spacing"] = 0.5
    case["loads"] = [{"body": "g1", "edge": "bottom", "pressure": -4000.0}]  # pulls 8000 N/m down
    case["run"]["duration"] = 0.03
    res = hybrid.run(case)
    from hybrid.integrate import energies

    st = res.scene.state
    assert st.wear["removed"].sum() == 1
    assert st.ledger["removed"] > 0
    mf = res.scene.model.component("meshfree")
    cs = st.comp[res.scene.model.components.index(mf)]
    k = int(np.flatnonzero(mf.body_index == 2)[0])  # g1 is global body 2
    a, b = mf.body_node[k], mf.body_node[k + 1]
    assert np.all(cs["node_v"][a:b] == 0.0) and cs["imposed"][a:b].all()
    assert abs(energies(res.scene.model, st)["error"]) < 0.05


def test_wear_half_size_eject_distance():
    """eject_distance = "half-size": each grain travels its equivalent radius (sqrt(4/pi) um
    for a 2 x 2 um grain) before it counts as ejected."""
    case = _row_of_grains(eject="half-size")
    res = hybrid.run(case)
    assert res.scene.state.wear["removed"].sum() == 1
    from hybrid.wear import WearProbe

    probe = WearProbe(res.scene.model, hybrid.build_scene(case).state)
    assert probe.radius[2] == pytest.approx(np.sqrt(4.0 / np.pi), rel=1e-9)


# --- hand-made scenes with a known answer ---------------------------------------------------
# A periodic matrix (L = 8 um) under a fixed rigid base (y in [0, 1]): an inner row of eight
# 1 x 1 um squares (y in [-1, 0]) and an outer row of six (y in [-2, -1], x in [0, 6]) that
# covers 3/4 of the period.  Grain edges fall on integers, between the probe's samples (bin
# centres, step 0.125 um), so the sampled coverage is exact.

_CZM = {"law": "czm", "k0": 1e6, "p_lim": 800.0, "delta_res": 0.002, "after_break": {"mu": 0.0}}
_MESHFREE = {"model": "meshfree", "material": "cob", "options": {"gauss_points": 3}}


def _two_rows(model="rigid", outer=None, eject=0.1, duration=0.02):
    L = 8.0
    bodies = [{"name": "base", "group": "base", "model": "rigid", "material": "co",
               "rectangle": [0, 0, L, 1], "node_spacing": 0.25, "fixed": True}]
    grain = {"group": "grains", "model": "rigid", "material": "co", "node_spacing": 0.25}
    if model == "meshfree":
        grain.update(_MESHFREE)
    for k in range(8):
        bodies.append(dict(grain, name=f"in{k}", rectangle=[k, -1, k + 1, 0]))
    for k, r in enumerate(outer or [[k, -2, k + 1, -1] for k in range(6)]):
        bodies.append(dict(grain, name=f"out{k}", rectangle=r))
    return {"run": {"duration": duration, "dt_safety": 0.3, "periodic_x": L, "output_interval": 0.001},
            "materials": {"co": {"model": "rigid", "density": 8900.0},
                          "cob": {"model": "neo-hookean", "E": 211000.0, "nu": 0.3, "density": 8900.0}},
            "bodies": bodies,
            "contacts": [dict(_CZM, between=["grains", "grains"]), dict(_CZM, between=["grains", "base"])],
            "wear": {"group": "grains", "eject_distance": eject}}


def _break_bonds_of(model, state, names):
    """Set D = 1 on every bond of the named bodies (the row is detached by construction)."""
    from hybrid.laws.czm import HIST_BROKEN, HIST_D

    iface, st = model.interface, state.iface
    bodies = [model.body_names.index(n) for n in names]
    mine = np.isin(iface.pt_body[st["bond_pt"]], bodies) | np.isin(st["bond_body"], bodies)
    st["bond_hist"][mine, HIST_D] = 1.0
    st["bond_hist"][mine, HIST_BROKEN] = 1.0
    return bodies


def _two_level(p, h):
    """Roughness of a profile at two levels h apart, the upper one over a fraction p of x."""
    q = p * (1 - p)
    return {"Ra": 2 * q * h, "Rq": h * np.sqrt(q), "Rsk": (1 - 2 * p) / np.sqrt(q),
            "Rku": (1 - 3 * q) / q}


@pytest.mark.parametrize("model", ["rigid", "meshfree"])
def test_wear_levels_of_a_row_detached_in_the_state(model):
    from hybrid.wear import WearProbe

    sc = hybrid.build_scene(_two_rows(model))
    probe = WearProbe(sc.model, sc.state)
    assert probe.z0 == pytest.approx(0.75 * 2 + 0.25 * 1, abs=1e-12)
    w = probe.measure(sc.model, sc.state)
    assert w["h_w"] == pytest.approx(0.0, abs=1e-12) and w["h_d"] == pytest.approx(0.0, abs=1e-12)
    for key, v in _two_level(0.75, 1.0).items():
        assert w[key] == pytest.approx(v, rel=1e-9), key
    _break_bonds_of(sc.model, sc.state, [f"out{k}" for k in range(6)])
    w = probe.measure(sc.model, sc.state)
    # the row's thickness (1 um) times the fraction of x it covers (6/8); h_w: still there
    assert w["h_d"] == pytest.approx(0.75, abs=1e-12)
    assert w["h_w"] == pytest.approx(0.0, abs=1e-12)
    assert w["ejected"] == 0


def test_wear_row_without_bonds_is_damaged_then_ejected_into_h_w(tmp_path):
    """An outer row placed beyond bond_gap (0.02 um below the inner row, 0.25 um gaps
    between its grains) has no bond: it is damaged from t = 0.  It slides along x at
    10 m/s (coverage unchanged: h_w = 0) until it has moved eject_distance; then
    h_w = h_d, and its kinetic energy is in /energy/removed."""
    from hybrid.io.results import read_summary
    from hybrid.wear import CHECK_EVERY, check_levels

    outer = [[k + 0.125, -2.02, k + 0.875, -1.02] for k in range(6)]
    case = _two_rows(outer=outer, eject=0.1, duration=0.02)
    for b in case["bodies"][9:]:
        b["velocity"] = [10.0, 0.0]
    out = tmp_path / "row.h5"
    dt = hybrid.run(case, out=out).stats["dt"]
    with h5py.File(out) as f:
        t = f["time"][:]
        h_w, h_d, ej = f["wear/h_w"][:], f["wear/h_d"][:], f["wear/ejected"][:]
        removed, kin = f["energy/removed"][:], f["energy/kinetic"][:]
    fraction = 6 * 0.75 / 8
    assert np.allclose(h_d, 1.02 * fraction, atol=1e-12)
    before, after = ej == 0, ej == 6
    assert before.any() and after.any() and np.all(before | after)  # one check ejects all six
    assert np.all(np.abs(h_w[before]) < 1e-12)
    assert np.allclose(h_w[after], 1.02 * fraction, atol=1e-12)
    # ejected once 0.1 um travelled (at t = 0.01 us), at the next check (CHECK_EVERY steps):
    # the first frame after it (frames every 0.001 us) is t = 0.011
    assert CHECK_EVERY * dt < 0.001
    assert t[np.argmax(after)] == pytest.approx(0.011, abs=1e-9)
    assert removed[-1] == pytest.approx(kin[0], rel=1e-12) and kin[-1] == pytest.approx(0.0, abs=1e-12)
    assert read_summary(out)["balance_error"] < 1e-12
    check_levels(out)


def _pushed_grain(model):
    """A grain with no bond pushed along x by a rigid pusher at 5 m/s against a 200 N/m
    drag, next to a grain bonded to the base: in contact when it is ejected."""
    L = 8.0
    grain = {"group": "grains", "model": "rigid", "material": "co", "node_spacing": 0.25}
    loose = dict(grain, name="loose", rectangle=[3, -1.02, 4, -0.02])
    if model == "meshfree":
        loose.update(_MESHFREE)
        drag = {"body": "loose", "edge": "right", "pressure": 200.0}
    else:
        drag = {"body": "loose", "force": [-200.0, 0.0]}
    bodies = [{"name": "base", "group": "base", "model": "rigid", "material": "co",
               "rectangle": [0, 0, L, 1], "node_spacing": 0.25, "fixed": True},
              dict(grain, name="stuck", rectangle=[0, -1, 1, 0]), loose,
              {"name": "pusher", "group": "debris", "model": "rigid", "material": "co",
               "rectangle": [1.5, -1.02, 2.99, -0.02], "node_spacing": 0.25}]
    mc = {"law": "mohr-coulomb", "k_n": 1e6, "mu": 0.0, "damping": 0.5}
    return {"run": {"duration": 1.0, "dt_safety": 0.3, "periodic_x": L},
            "materials": {"co": {"model": "rigid", "density": 8900.0},
                          "cob": {"model": "neo-hookean", "E": 211000.0, "nu": 0.3, "density": 8900.0}},
            "bodies": bodies,
            "loads": [{"body": "pusher", "velocity": [5.0, 0.0]}, drag],
            "contacts": [dict(_CZM, between=["grains", "grains"]), dict(_CZM, between=["grains", "base"]),
                         dict(mc, between=["debris", "grains"]), dict(mc, between=["debris", "base"])],
            "wear": {"group": "grains", "eject_distance": 0.2}}


@pytest.mark.parametrize("model", ["rigid", "meshfree"])
def test_wear_ejection_closes_the_ledger_and_leaves_the_contacts(model):
    """At the ejection the grain's kinetic energy and the normal energy of the contact it
    leaves move to `removed` (the balance does not jump, the contact term drops to 0);
    afterwards, while the pusher runs into the place of the frozen grain, no candidate pair
    and no contact involves it, and the balance moves only by the cut contact's force
    acting for the next half step (F v dt / 2, docs/physics.md)."""
    from hybrid.integrate import energies, step
    from hybrid.wear import CHECK_EVERY, WearProbe

    sc = hybrid.build_scene(_pushed_grain(model))
    m, s = sc.model, sc.state
    probe = WearProbe(m, s)
    loose = m.body_names.index("loose")
    iface = m.interface
    start = probe._centres(m, s)[loose].copy()
    while not probe.removed[loose]:
        step(m, s)
        e0 = energies(m, s)
        c_before = probe._centres(m, s)[loose].copy()
        probe.after_step(m, s)
        assert s.t < 0.1
    e1 = energies(m, s)
    assert e0["contact"] > 0.02  # pressed by the pusher when ejected (200 N/m: ~0.02 uJ/m)
    scale = max(abs(e0[k]) for k in ("kinetic", "contact", "dissipated", "external_work"))
    assert abs(e1["total"] - e0["total"]) <= 1e-12 * scale
    assert e1["contact"] == pytest.approx(0.0, abs=1e-12 * scale)
    assert e1["removed"] - e0["removed"] == pytest.approx(e0["kinetic"] - e1["kinetic"] + e0["contact"],
                                                         rel=1e-12)
    # ejected once it has moved 0.2 um, at the first check after (5 m/s, CHECK_EVERY steps)
    moved = np.hypot(*(c_before - start))
    assert 0.2 <= moved <= 0.2 + 5.5 * CHECK_EVERY * s.dt
    for _ in range(200):
        step(m, s)
        st = s.iface
        assert not np.any(iface.pt_body[st["grp_pt"]] == loose) and not np.any(st["grp_body"] == loose)
        assert not np.any(iface.active_contacts(st)["bodies"] == loose)
    jump = energies(m, s)["total"] - e1["total"]
    assert abs(jump) <= 0.6 * 200.0 * 5.0 * s.dt


def test_wear_hole_without_base_is_the_back_of_the_matrix():
    """With no base behind the matrix, where no undamaged grain covers x the surface is the
    back of the matrix at t = 0: damaging the inner grain at x in [7, 8] (nothing in front
    of it) deepens h_d by its 1 um over 1/8 of the period (ignoring the hole would give
    h_d < h_w)."""
    from hybrid.wear import WearProbe

    case = _two_rows()
    case["bodies"] = case["bodies"][1:]
    for b in case["bodies"][:8]:
        b["fixed"] = True
    case["contacts"] = case["contacts"][:1]
    sc = hybrid.build_scene(case)
    probe = WearProbe(sc.model, sc.state)
    _break_bonds_of(sc.model, sc.state, ["in7"])
    w = probe.measure(sc.model, sc.state)
    assert w["h_d"] == pytest.approx(1.0 / 8, abs=1e-12)
    assert w["h_w"] == pytest.approx(0.0, abs=1e-12)


def test_check_levels_flags_h_d_below_h_w(tmp_path):
    from hybrid.wear import check_levels

    def write(path, h_w, h_d):
        with h5py.File(path, "w") as f:
            f["time"] = np.arange(len(h_w)) * 0.1
            f["wear/h_w"] = h_w
            f["wear/h_d"] = h_d
        return path

    check_levels(write(tmp_path / "ok.h5", [0.0, 0.5, 1.0], [0.0, 0.5 - 1e-12, 2.0]))
    with pytest.raises(AssertionError, match=r"frame 1 \(t = 0.1 us\)"):
        check_levels(write(tmp_path / "bad.h5", [0.0, 0.5, 1.0], [0.0, 0.49, 2.0]))
    with h5py.File(tmp_path / "none.h5", "w") as f:
        f["time"] = [0.0]
    check_levels(tmp_path / "none.h5")
