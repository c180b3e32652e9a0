"""A generated Voronoi matrix bonds along its internal boundaries at t = 0 (samples issue)."""

import numpy as np
import pytest

import hybrid
from hybrid.generate.metrics import bonded_fraction
from hybrid.geometry import shape_polygon


def matrix_case(L=20.0, model="rigid"):
    czm = {"law": "czm", "k0": 1e6, "p_lim": 800.0, "delta_res": 0.002, "bond_gap": 0.01}
    return {
        "run": {"duration": 0.01, "periodic_x": L, "seed": 2},
        "materials": {"co": {"model": "rigid", "density": 8900.0}},
        "bodies": [{"name": "base", "group": "base", "model": "rigid", "material": "co",
                    "rectangle": [0.0, 8.0, L, 10.0], "node_spacing": 0.1, "fixed": True}],
        "generators": [{"kind": "voronoi-matrix", "group": "grains", "model": model, "material": "co",
                        "node_spacing": 0.1, "y": [0.0, 8.0]}],
        "contacts": [dict(czm, between=["grains", "grains"]), dict(czm, between=["grains", "base"])],
    }


def test_matrix_internal_boundary_bonds_at_t0():
    sc = hybrid.build_scene(matrix_case())
    m, s = sc.model, sc.state
    st = s.iface
    grains = np.array([n.startswith("grains") for n in m.body_names])
    a = m.interface.pt_body[st["bond_pt"]]
    b = st["bond_body"]
    gg = grains[a] & grains[b]
    bonded_len = st["bond_len"][gg].sum()
    top_len = st["bond_len"][grains[a] ^ grains[b]].sum()
    polys = [shape_polygon(body["shape"]) for body in m.bodies if body["group"] == "grains"]
    geo = bonded_fraction(polys, 0.01, 20.0, y_top=8.0)
    internal_one_side = 0.5 * (geo["bonded"] + geo["unbonded_internal"])
    fraction = bonded_len / internal_one_side
    print(f"\n{len(polys)} grains: {len(st['bond_pt'])} bonds, grain-grain bonded length {bonded_len:.2f} um "
          f"of {internal_one_side:.2f} um internal boundary ({100 * fraction:.1f} %), "
          f"grain-base {top_len:.2f} um of 20 um")
    assert fraction >= 0.95
    assert fraction <= 1.02  # no double counting
    assert top_len == pytest.approx(20.0, rel=0.02)
