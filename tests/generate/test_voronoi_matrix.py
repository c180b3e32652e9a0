"""voronoi-matrix: periodic seam, flat top, whole-cell bottom, consistent cleaning, bonding."""

import math

import numpy as np
import pytest

from hybrid.case.check import Where
from hybrid.errors import CaseError
from hybrid.generate import expand, validate_generator
from hybrid.generate import voronoi_matrix as vm
from hybrid.generate.metrics import bonded_fraction, boundary_within
from hybrid.geometry import polygon_area
from hybrid.roughness import moments, profile

L = 40.0
RUN = {"periodic_x": L, "seed": 3}


def table(**kw):
    return validate_generator({"kind": "voronoi-matrix", "group": "grains", "material": "cobalt",
                               "y": [0.0, 8.0], **kw}, Where("t.toml", "generators[0]"))


@pytest.fixture(scope="module")
def sample():
    t = table()
    polys, info = vm.generate(t, RUN, np.random.default_rng(3))
    return t, polys, info


def test_voronoi_matrix_bodies_in_loader_form():
    t = table(model="rigid", node_spacing=0.2, options={"n_support": 9})
    bodies = expand(t, RUN, np.random.default_rng(0))
    assert len(bodies) > 20
    b = bodies[7]
    assert b["name"] == "grains_00007" and b["group"] == "grains" and b["model"] == "rigid"
    assert b["material"] == "cobalt" and b["node_spacing"] == 0.2 and b["options"] == {"n_support": 9}
    assert b["velocity"] == (0.0, 0.0) and b["angular_velocity"] == 0.0 and b["fixed"] is False
    assert b["shape"]["kind"] == "polygon"
    for b in bodies:
        assert polygon_area(np.array(b["shape"]["vertices"])) > 0  # counter-clockwise


def test_voronoi_matrix_deterministic_for_a_seed():
    t = table()
    a = expand(t, RUN, np.random.default_rng(5))
    b = expand(t, RUN, np.random.default_rng(5))
    c = expand(t, RUN, np.random.default_rng(6))
    assert a == b
    assert a != c


def test_voronoi_matrix_seam_edges_coincide_exactly(sample):
    _, polys, _ = sample
    assert any(p[:, 0].max() > L for p in polys) or any(p[:, 0].min() < 0 for p in polys)
    exact, _ = boundary_within(polys, 1e-9, period=L)
    loose, _ = boundary_within(polys, 0.01, period=L)
    # the loose count also holds the few pieces next to a void's apex, within 0.01 of a neighbour
    assert exact >= 0.995 * loose
    # without the periodic images the seam edges are unmatched: the counts do see the seam
    no_image, _ = boundary_within(polys, 1e-9, period=None)
    assert no_image < exact - 2.0


def test_voronoi_matrix_shared_edges_have_the_same_vertices_on_both_sides(sample):
    _, polys, _ = sample
    verts = [set(map(tuple, np.round(np.column_stack([np.mod(p[:, 0], L), p[:, 1]]), 9))) for p in polys]
    for i, p in enumerate(polys):
        q = np.roll(p, -1, axis=0)
        for a, b in zip(p, q):
            m = 0.5 * (a + b)
            ka = (round(float(np.mod(a[0], L)), 9), round(float(a[1]), 9))
            kb = (round(float(np.mod(b[0], L)), 9), round(float(b[1]), 9))
            for j, vj in enumerate(verts):
                if j != i and ka in vj and kb in vj:
                    break
            else:
                # an edge with no partner holding both its end points must touch no other cell
                shifted = [polys[j] + [s, 0] for j in range(len(polys)) if j != i for s in (-L, 0, L)]
                near = min(_dist_to_boundary(m, r) for r in shifted)
                assert near > 1e-6


def _dist_to_boundary(pt, poly):
    a, b = poly, np.roll(poly, -1, axis=0)
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", pt - a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
    return float(np.min(np.hypot(*(a + t[:, None] * d - pt).T)))


def test_voronoi_matrix_top_flat_bottom_whole_cells(sample):
    t, polys, info = sample
    x, z_top = profile(polys, L, 0.05, side="top")
    np.testing.assert_allclose(z_top, 8.0, atol=1e-9)
    x, z = profile(polys, L, 0.05)
    m = moments(z)
    assert m["Ra"] > 0.1 * 2.3  # a clipped bottom would be flat (Ra = 0)
    crossing = [p for p in polys if p[:, 1].min() < 0.0]
    assert len(crossing) > 3
    for p in crossing:
        assert not np.any(np.abs(p[:, 1]) < 1e-9)  # no vertex on the surface line: not clipped
    for p in info["raw"]:  # the keep rule, on the cells before cleaning
        assert vm._fraction_above(p, 0.0) >= t["keep_fraction"] - 1e-12
    assert abs(z.mean()) < 0.5 * 2.3


def test_voronoi_matrix_cleaning_removes_acute_angles_and_tiny_edges(sample):
    t, polys, info = sample
    assert info["collapsed"] > 0
    min_ang = math.radians(t["min_angle_deg"])
    n_short = n_edges = 0
    for p in polys:
        a, b = np.roll(p, 1, axis=0) - p, np.roll(p, -1, axis=0) - p
        cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
        ang = np.arctan2(np.abs(cross), np.sum(a * b, 1))
        on_top = np.abs(p[:, 1] - 8.0) < 1e-9
        assert np.all((ang >= min_ang - 1e-9) | (cross > 0) | on_top)
        ln = np.hypot(*b.T)
        n_short += np.sum(ln < t["min_edge"] * (1 - 1e-9))
        n_edges += len(p)
    assert n_short <= 0.02 * n_edges


def test_voronoi_matrix_bonded_fraction_of_internal_boundary(sample):
    _, polys, info = sample
    b = bonded_fraction(polys, 0.01, L, y_top=8.0)
    print(f"bonded fraction of the internal boundary at t = 0: {b['fraction']:.4f} "
          f"({info['cut']} corners cut, {info['collapsed']} edges collapsed)")
    assert b["fraction"] >= 0.95
    assert b["top"] == pytest.approx(L)  # the flat top, bonded to the base, not to grains
    assert b["exterior"] > L  # the rough bottom is longer than the period


def test_voronoi_matrix_bonded_fraction_sees_the_voids_of_cut_corners():
    t = table(min_angle_deg=80.0)
    polys, info = vm.generate(t, RUN, np.random.default_rng(3))
    b = bonded_fraction(polys, 0.01, L, y_top=8.0)
    raw = bonded_fraction(info["raw"], 0.01, L, y_top=8.0)
    assert info["cut"] > 20
    assert raw["fraction"] > 0.999
    assert b["unbonded_internal"] > 10 * raw["unbonded_internal"]
    assert b["fraction"] < raw["fraction"]


def test_voronoi_matrix_walls_when_not_periodic():
    t = table(x=[0.0, 30.0])
    polys, _ = vm.generate(t, {"periodic_x": None}, np.random.default_rng(1))
    allv = np.concatenate(polys)
    assert allv[:, 0].min() == pytest.approx(0.0, abs=1e-9)
    assert allv[:, 0].max() == pytest.approx(30.0, abs=1e-9)


def test_voronoi_matrix_periodic_span_mismatch_is_an_error():
    with pytest.raises(CaseError) as e:
        vm.generate(table(x=[0.0, 30.0]), RUN, np.random.default_rng(1))
    assert e.value.key == "x"
