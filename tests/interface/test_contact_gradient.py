"""The normal contact force is the exact gradient of its stored energy 0.5 k_n l pen^2.

The tributary length l depends on the angles between the node's half-segments and the
contact tangent (a smooth step from full length to nothing between 20 and 40 degrees, tips
counted by projection).  Unless the force carries -0.5 k_n pen^2 grad l as well, turning a
pressed tip creates or destroys energy: the 200-polygon compaction of the foundation issue
found that.  Here every boundary point's force is compared with a central difference of
the stored energy, for tips whose half-segments lie on the smooth step, beyond it (a tip
counted by projection) and within it, and near a convex end of the face, where the
tributary is clipped.
"""

import numpy as np
import pytest

import hybrid
from tests.helpers import mc, rigid_case


def _scene(tip_angle_deg, turn_deg, spacing=0.25, x_apex=5.13):
    """A triangle with its apex (half-angle ``tip_angle_deg``) above a fixed block's face
    (x in [0, 10]) at ``x_apex``, turned by ``turn_deg``."""
    h = 2.0
    w = h * np.tan(np.radians(tip_angle_deg))
    tri = np.array([[0.0, 0.0], [w, h], [-w, h]])
    c, s = np.cos(np.radians(turn_deg)), np.sin(np.radians(turn_deg))
    tri = tri @ np.array([[c, s], [-s, c]])
    tri[:, 1] += 0.05 - tri[:, 1].min()
    tri[:, 0] += x_apex  # the apex off the floor's nodes (no tie of two segments)
    case = rigid_case(
        bodies=[{"name": "floor", "group": "wall", "rectangle": [0.0, -3.0, 10.0, 0.0],
                 "node_spacing": 0.5, "fixed": True},
                {"name": "tri", "group": "debris", "polygon": tri.tolist(),
                 "node_spacing": spacing}],
        contacts=[mc("debris", "wall", k_n=1e6, mu=0.0)])
    return hybrid.build_scene(case)


def _energy_and_force(sc, x):
    st = sc.state.iface
    st["x"][:] = x
    st["v"][:] = 0.0
    iface = sc.model.interface
    iface.contact_forces(st, 1e-6)
    iface.contact_forces(st, 1e-6)  # not a contact onset (that step's force is corrected)
    return float(st["energy"][0]), st["f"].copy()


def _gradient_error(sc, x0, f, h=1e-7):
    """Largest |force + d(stored energy)/dx| over the points that carry a force, by central
    differences, and the largest force component."""
    worst = 0.0
    for k in np.flatnonzero(np.abs(f).sum(axis=1) > 0.0):
        for d in range(2):
            xp = x0.copy()
            xp[k, d] += h
            xm = x0.copy()
            xm[k, d] -= h
            g = (_energy_and_force(sc, xp)[0] - _energy_and_force(sc, xm)[0]) / (2 * h)
            worst = max(worst, abs(f[k, d] + g))
    return worst, float(np.abs(f).max())


@pytest.mark.parametrize("tip,turn", [(30.0, 0.0), (30.0, 35.0), (20.0, 45.0), (45.0, 50.0),
                                      (60.0, 10.0), (15.0, 62.0), (25.0, 12.0)])
def test_contact_force_is_gradient_of_stored_energy(tip, turn):
    sc = _scene(tip, turn)
    x0 = sc.state.iface["x"].copy()
    tri = sc.model.interface.pt_body == 1
    x0[tri, 1] -= 0.05 + 0.02  # the lowest point 0.02 um into the floor
    e0, f = _energy_and_force(sc, x0)
    assert e0 > 0.0
    worst, scale = _gradient_error(sc, x0, f)
    assert worst < 1e-6 * scale, (worst, scale)


@pytest.mark.parametrize("x_apex,turn", [(9.97, 0.0), (9.99, 0.0), (9.99, 35.0), (9.99, 12.0), (9.985, -20.0)])
def test_contact_force_is_gradient_of_stored_energy_at_a_convex_face_end(x_apex, turn):
    """A tip near the floor's convex corner at x = 10: its tributary is clipped at the end of
    the face (lo, hi), and the force carries the clip's gradient (without it the force
    missed 11 % and 28 % of the energy's gradient at 9.97 and 9.99)."""
    lengths = []
    for x in (5.13, x_apex):
        sc = _scene(30.0, turn, x_apex=x)
        x0 = sc.state.iface["x"].copy()
        tri = sc.model.interface.pt_body == 1
        x0[tri, 1] -= 0.05 + 0.02
        e0, f = _energy_and_force(sc, x0)
        st = sc.state.iface
        lengths.append(st["grp_len"][st["grp_gap"] < 0].sum())
    assert e0 > 0.0
    assert lengths[1] < 0.8 * lengths[0]  # clipped at the end of the face
    worst, scale = _gradient_error(sc, x0, f)
    assert worst < 1e-6 * scale, (worst, scale)


@pytest.mark.parametrize("turn", [-20.0, 0.0])
def test_stored_energy_is_continuous_across_the_bisector_of_a_convex_corner(turn):
    """A tip 0.02 um inside a floor, moved past its right-angle corner: its closest face
    changes from the top to the side at the corner's bisector, where the tributary of each
    face differs (4.17 against 8.18 uJ/m at turn -20 before the blend, corner_blend).  The
    depth has a kink there (the closer of two faces), the energy must not jump: along the
    path it changes by no more than the step times the larger force on the tip's body, and
    at the bisector itself it is the same on both sides."""
    sc = _scene(30.0, turn, x_apex=9.95)
    x0 = sc.state.iface["x"].copy()
    tri = sc.model.interface.pt_body == 1
    x0[tri, 1] -= 0.05 + 0.02  # the apex 0.02 um deep

    def at(shift):
        x = x0.copy()
        x[tri, 0] += shift
        e, f = _energy_and_force(sc, x)
        return e, abs(f[tri, 0].sum())

    dx = 2e-4
    e_prev, f_prev = at(0.0)
    worst = 0.0
    for k in range(1, 351):  # the apex from 9.95 to 10.02, its depth below the side 0.02 at 9.98
        e, f = at(k * dx)
        worst = max(worst, abs(e - e_prev) / (dx * max(f, f_prev) + 1e-12))
        e_prev, f_prev = e, f
    # a kink peaks between two samples, so the end forces bound a step's change only nearly
    # (1.006 here); the jumps before the blend were 66 and 79 times the bound
    assert worst <= 1.1, worst
    if turn == 0.0:  # the apex on the bisector of the floor's corner at x = 9.98
        e_in, _ = at(0.03 - 1e-9)
        e_out, _ = at(0.03 + 1e-9)
        assert abs(e_in - e_out) < 1e-5 * e_in, (e_in, e_out)


def _notch_scene(opening_deg=75.0, depth=2.0, tip_deg=12.0):
    """A fixed block with a V-notch (opening ``opening_deg``, reflex vertex at (5, 0)) and a
    small triangle above it, apex down (half-angle ``tip_deg``), to be moved into the block
    near the vertex."""
    w = depth * np.tan(np.radians(opening_deg / 2))
    block = [[0.0, -3.0], [10.0, -3.0], [10.0, depth], [5.0 + w, depth], [5.0, 0.0], [5.0 - w, depth],
             [0.0, depth]]
    h = 0.6 / np.tan(np.radians(max(tip_deg, 45.0))) * np.tan(np.radians(45.0))
    tri = [[5.0, 3.0], [5.0 + h * np.tan(np.radians(tip_deg)), 3.0 + h], [5.0 - h * np.tan(np.radians(tip_deg)), 3.0 + h]]
    case = rigid_case(
        bodies=[{"name": "block", "group": "wall", "polygon": block, "node_spacing": 0.5, "fixed": True},
                {"name": "tri", "group": "debris", "polygon": tri, "node_spacing": 0.1}],
        contacts=[mc("debris", "wall", k_n=1e6, mu=0.0)])
    return hybrid.build_scene(case)


@pytest.mark.parametrize("phi", [-140.0, -125.0, -100.0, -90.0, -60.0, -42.0])
def test_contact_inside_a_reflex_vertex_is_a_vertex_contact(phi):
    """A point inside the body whose closest boundary feature is a reflex vertex (a sharp
    notch, 75 degrees) is in contact with the vertex at the distance to it, whatever its
    direction within the vertex's wedge (-142.5 to -37.5 degrees here), and that contact is
    conservative too."""
    sc = _notch_scene()
    st = sc.state.iface
    iface = sc.model.interface
    apex = int(np.flatnonzero(iface.pt_body == 1)[np.argmin(st["x"][iface.pt_body == 1, 1])])
    d = 0.02
    target = np.array([5.0, 0.0]) + d * np.array([np.cos(np.radians(phi)), np.sin(np.radians(phi))])
    x0 = st["x"].copy()
    x0[iface.pt_body == 1] += target - x0[apex]
    st["x"][:] = x0
    iface.rebuild(st)
    e0, f = _energy_and_force(sc, x0)
    g = np.flatnonzero(st["grp_pt"] == apex)
    assert len(g) == 1
    assert st["grp_vtx"][g[0]] and st["grp_gap"][g[0]] == pytest.approx(-d, rel=1e-9)
    assert e0 > 0.0
    worst, scale = _gradient_error(sc, x0, f)
    assert worst < 1e-6 * scale, (worst, scale)



def test_stored_energy_is_continuous_from_face_to_reflex_vertex_contact():
    """A point that moves round a reflex vertex at a fixed distance inside the body passes
    from a face contact to the vertex contact and on to the other face: its gap is
    continuous there, and so must be its tributary length and stored energy.  A face that
    ended at a reflex corner (clipped as at a convex one) gave the point on it a tributary
    cut to the half before the vertex at the face's end, and the vertex contact beyond it
    both halves: a jump of 2x in one step, energy made from nothing (a grain corner in a
    debris' notch at the p_n = 100 MPa point of the stability grid).  Here the point is the
    middle node of a small plate whose face runs along the notch's left face, past the
    vertex."""
    opening = 110.0
    depth = 0.5
    w = depth * np.tan(np.radians(opening / 2))
    block = [[0.0, -3.0], [10.0, -3.0], [10.0, depth], [5.0 + w, depth], [5.0, 0.0], [5.0 - w, depth],
             [0.0, depth]]
    a = np.radians(90.0 - opening / 2)
    t = np.array([np.cos(a), -np.sin(a)])  # down the left face, towards the vertex and past it
    n = np.array([np.sin(a), np.cos(a)])  # out of the left face
    p0 = np.array([5.0, 1.0])
    plate = [p0 - 0.1 * t, p0 + 0.1 * t, p0 + 0.1 * t + 0.1 * n, p0 - 0.1 * t + 0.1 * n]
    sc = hybrid.build_scene(rigid_case(
        bodies=[{"name": "block", "group": "wall", "polygon": block, "node_spacing": 0.5, "fixed": True},
                {"name": "plate", "group": "debris", "polygon": np.array(plate).tolist(),
                 "node_spacing": 0.1}],
        contacts=[mc("debris", "wall", k_n=1e6, mu=0.0)]))
    st = sc.state.iface
    iface = sc.model.interface
    plate_pts = iface.pt_body == 1
    mid = int(np.flatnonzero(plate_pts)[np.argmin(np.linalg.norm(st["x"][plate_pts] - p0, axis=1))])
    assert np.linalg.norm(st["x"][mid] - p0) < 1e-12
    x_start = st["x"].copy()
    d = 0.02
    energies, lengths, vertex = [], [], []
    for phi in np.linspace(-175.0, -5.0, 341):  # 0.5 degree, 1.7e-4 um of arc a sample
        target = np.array([5.0, 0.0]) + d * np.array([np.cos(np.radians(phi)), np.sin(np.radians(phi))])
        x = x_start.copy()
        x[plate_pts] += target - x[mid]
        st["x"][:] = x
        iface.rebuild(st)
        e, _ = _energy_and_force(sc, x)
        g = np.flatnonzero(st["grp_pt"] == mid)
        energies.append(e)
        lengths.append(float(st["grp_len"][g[0]]))
        vertex.append(bool(st["grp_vtx"][g[0]]))
    energies = np.array(energies)
    vertex = np.array(vertex)
    assert vertex.any() and not vertex.all()  # the path crosses face -> vertex -> face
    assert min(lengths) > 0.0
    assert np.abs(np.diff(lengths)).max() < 0.02 * max(lengths)
    jumps = np.abs(np.diff(energies))
    assert jumps.max() < 0.02 * energies.max(), (jumps.max(), energies.max())


def _chamfer_scene(chamfer_deg, x_apex):
    """A fixed block whose top face (y = 0, x <= 10) ends at a convex corner V = (10, 0)
    that turns by ``chamfer_deg`` onto a chamfer, and a 30-degree tip above x_apex."""
    c, s = np.cos(np.radians(chamfer_deg)), np.sin(np.radians(chamfer_deg))
    end = [10.0 + 2.0 * c, -2.0 * s]
    floor = [[0.0, -3.0], [end[0], -3.0], end, [10.0, 0.0], [0.0, 0.0]]
    w = 2.0 * np.tan(np.radians(30.0))
    tri = np.array([[0.0, 0.0], [w, 2.0], [-w, 2.0]]) + [x_apex, 0.05]
    case = rigid_case(
        bodies=[{"name": "floor", "group": "wall", "polygon": floor, "node_spacing": 0.5, "fixed": True},
                {"name": "tri", "group": "debris", "polygon": tri.tolist(), "node_spacing": 0.25}],
        contacts=[mc("debris", "wall", k_n=1e6, mu=0.0)])
    return hybrid.build_scene(case)


@pytest.mark.parametrize("chamfer", [45.0, 51.0, 90.0])
def test_stored_energy_is_continuous_past_a_shallow_convex_corner(chamfer):
    """The tip 0.02 um deep, moved along the top face past a corner that turns by 45 or 51
    degrees: the corner's blend (corner_blend) reaches beyond the normal to the chamfer at V
    there (u = 1 / cos(turn) - 1 < 1 on it), and ending it on that normal made the energy
    jump 15 and 7.7 times the bound of the bisector test (a pressed grain corner vibrating
    across it leaked 0.9 uJ/m of the stability grid's p_n = 10 MPa point)."""
    sc = _chamfer_scene(chamfer, 9.95)
    x0 = sc.state.iface["x"].copy()
    tri = sc.model.interface.pt_body == 1
    x0[tri, 1] -= 0.05 + 0.02

    def at(shift):
        x = x0.copy()
        x[tri, 0] += shift
        e, f = _energy_and_force(sc, x)
        return e, abs(f[tri, 0].sum()) + abs(f[tri, 1].sum())

    dx = 2e-4
    e_prev, f_prev = at(0.0)
    worst = 0.0
    for k in range(1, 321):  # the apex from 9.95 to 10.014, inside all along
        e, f = at(k * dx)
        worst = max(worst, abs(e - e_prev) / (dx * max(f, f_prev) + 1e-12))
        e_prev, f_prev = e, f
    assert worst <= 1.1, worst


@pytest.mark.parametrize("x_apex", [9.972, 9.978, 9.99])
def test_contact_force_is_gradient_of_stored_energy_at_a_shallow_convex_corner(x_apex):
    """At a 45-degree corner the blend acts beyond V's normal to the chamfer (9.965 < x <
    9.98 at 0.02 um deep: its distance to the chamfer is then its distance to V) and below
    the chamfer's line (x > 9.98): the force carries the gradient of both."""
    sc = _chamfer_scene(45.0, x_apex)
    x0 = sc.state.iface["x"].copy()
    tri = sc.model.interface.pt_body == 1
    x0[tri, 1] -= 0.05 + 0.02
    e0, f = _energy_and_force(sc, x0)
    assert e0 > 0.0
    worst, scale = _gradient_error(sc, x0, f)
    assert worst < 1e-6 * scale, (worst, scale)
