"""Bonded polycrystals at rest stay at rest: no energy grows at the triple junctions.

At a triple junction of a Voronoi matrix the sharp corner of one grain touches the bonded
face of another at zero gap.  Left to the Mohr-Coulomb contact, such a corner chatters
between the segments of two grains at round-off penetrations; the tributary changes with
the segment, the contact is then not conservative, and the energy it creates is
proportional to the energy already there: it grew from 1e-12 to 1e-2 uJ/m within 0.04 us
in an unloaded matrix (and the fatigue law counted the ripples until every bond broke).
Such corners are guarded: their contact is held off while the nearest bond of the face they
sit on is intact (docs/physics.md section 5).
"""

import numpy as np

import hybrid
from hybrid.integrate import energies
from hybrid.laws.czm import HIST_BROKEN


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


def _rest_energy_after(steps, guards):
    scene = hybrid.build_scene(hybrid.load_case(_matrix_case()))
    m, st = scene.model, scene.state
    iface, si = m.interface, st.iface
    assert len(si["guard_key"]) > 0  # the scene has far-side corners at bonded faces
    if not guards:  # hand the corners back to Mohr-Coulomb: the behaviour without guards
        si["guard_key"] = si["guard_key"][:0]
        si["guard_bond"] = si["guard_bond"][:0]
        iface.rebuild(si)
    e0 = energies(m, st)
    scene.step(steps)
    e = energies(m, st)
    return (e0["kinetic"] + e0["elastic"] + e0["contact"],
            e["kinetic"] + e["elastic"] + e["contact"], float(np.abs(si["bond_pn"]).max()))


def test_bond_junctions_unloaded_matrix_stays_at_rest():
    start, now, pn = _rest_energy_after(6000, guards=True)
    # round-off of the reference state is ~5e-13 uJ/m (a grain of this matrix moving at
    # 1 mm/s carries 2e-6 uJ/m)
    assert now < max(10 * start, 1e-11), (start, now)
    assert pn < 1e-4  # MPa: no bond is loaded


def test_bond_junctions_chatter_without_corner_bonds():
    """The control: the same matrix with its junction corners left to Mohr-Coulomb."""
    start, now, pn = _rest_energy_after(6000, guards=False)
    assert now > 1e3 * start, (start, now)


def test_bond_junctions_guards_follow_their_bond():
    """A guard holds its corner's contact off exactly while its bond is intact; the bonds
    themselves are the node side's only (the law applied once along a face)."""
    scene = hybrid.build_scene(hybrid.load_case(_matrix_case()))
    iface, si = scene.model.interface, scene.state.iface
    rank = iface.body_rank
    assert np.all(rank[iface.pt_body[si["bond_pt"]]] < rank[si["bond_body"]])
    nbod = len(iface.body_group)
    g_pt, g_body = si["guard_key"] // nbod, si["guard_key"] % nbod
    assert np.all(iface.pt_corner[g_pt]) and np.all(rank[iface.pt_body[g_pt]] > rank[g_body])
    b = si["guard_bond"]
    # the guard's bond is on the same two bodies, node on the other one
    assert np.all(iface.pt_body[si["bond_pt"][b]] == g_body)
    assert np.all(si["bond_body"][b] == iface.pt_body[g_pt])
    gg = si["guard_group"]
    assert np.all(si["grp_skip"][gg[gg >= 0]])
    k = int(np.flatnonzero(gg >= 0)[0])
    si["bond_hist"][b[k], HIST_BROKEN] = 1.0
    iface._update_skip(si)
    assert not si["grp_skip"][gg[k]]
