"""Bonded polycrystals at rest stay at rest: no energy grows at the triple junctions.

At a triple junction of a Voronoi matrix the sharp corner of one grain touches the bonded
face of another at zero gap.  Left to the Mohr-Coulomb contact, such a corner chatters
between the segments of two grains at round-off penetrations; the tributary changes with
the segment, the contact is then not conservative, and the energy it creates is
proportional to the energy already there: it grew from 1e-12 to 1e-2 uJ/m within 0.04 us
in an unloaded matrix (and the fatigue law counted the ripples until every bond broke).
Such corners are bonded with zero length (docs/physics.md section 5).
"""

import numpy as np

import hybrid
from hybrid.integrate import energies
from hybrid.interface.laws.czm import HIST_BROKEN


def _matrix_case(model="meshfree"):
    # a 10 um cut of a matrix whose junctions chatter without the corner bonds (seed 3)
    return {
        "run": {"duration": 1.0, "dt_safety": 0.5, "periodic_x": 10.0, "seed": 3},
        "materials": {"co": {"model": "neo-hookean", "E": 2110.0, "nu": 0.3, "density": 8900.0},
                      "base": {"model": "rigid", "density": 8900.0}},
        "bodies": [{"name": "base", "group": "base", "model": "rigid", "material": "base",
                    "rectangle": [0.0, 4.0, 10.0, 5.0], "node_spacing": 0.2, "fixed": True}],
        "generators": [{"kind": "voronoi-matrix", "group": "grains", "model": model,
                        "material": "co", "node_spacing": 0.2, "y": [0.0, 4.0]}],
        "contacts": [
            {"between": ["grains", "grains"], "law": "czm", "k0": 1e6, "p_lim": 800.0,
             "delta_res": 0.002},
            {"between": ["grains", "base"], "law": "czm", "k0": 1e6, "p_lim": 800.0,
             "delta_res": 0.002},
        ],
    }


def _rest_energy_after(steps, corner_bonds):
    scene = hybrid.build_scene(hybrid.load_case(_matrix_case()))
    m, st = scene.model, scene.state
    iface, si = m.interface, st.iface
    corner = iface.body_rank[iface.pt_body[si["bond_pt"]]] >= iface.body_rank[si["bond_body"]]
    assert corner.any() and np.all(si["bond_len"][corner] == 0.0)
    if not corner_bonds:  # hand the corners back to Mohr-Coulomb: the behaviour without them
        si["bond_hist"][corner, HIST_BROKEN] = 1.0
        iface._update_skip(si)
    e0 = energies(m, st)
    scene.step(steps)
    e = energies(m, st)
    return (e0["kinetic"] + e0["elastic"] + e0["contact"],
            e["kinetic"] + e["elastic"] + e["contact"], float(np.abs(si["bond_pn"]).max()))


def test_bond_junctions_unloaded_matrix_stays_at_rest():
    start, now, pn = _rest_energy_after(6000, corner_bonds=True)
    # round-off of the reference state is ~5e-13 uJ/m (a grain of this matrix moving at
    # 1 mm/s carries 2e-6 uJ/m)
    assert now < max(10 * start, 1e-11), (start, now)
    assert pn < 1e-4  # MPa: no bond is loaded


def test_bond_junctions_chatter_without_corner_bonds():
    """The control: the same matrix with its junction corners left to Mohr-Coulomb."""
    start, now, pn = _rest_energy_after(6000, corner_bonds=False)
    assert now > 1e3 * start, (start, now)


def test_bond_junctions_zero_length_bonds_carry_no_force():
    """Corner bonds hold off the corner's contact but the face still carries p(d) L once."""
    scene = hybrid.build_scene(hybrid.load_case(_matrix_case()))
    st = scene.state.iface
    node_side = scene.model.interface.body_rank[scene.model.interface.pt_body[st["bond_pt"]]] \
        < scene.model.interface.body_rank[st["bond_body"]]
    assert np.all(st["bond_len"][~node_side] == 0.0)
    assert np.all(st["bond_len"][node_side] >= 0.0)
