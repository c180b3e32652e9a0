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
    assert np.all(cs["node_v"][a:b] == 0.0) and not cs["free"][a:b].any()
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
