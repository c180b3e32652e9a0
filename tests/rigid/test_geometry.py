"""Mass properties and boundary points of rigid polygons."""

import numpy as np
import pymunk
import pytest
from scipy.spatial import ConvexHull

from hybrid.geometry import polygon_area, polygon_mass_properties
from hybrid.rigid.component import periodic_chains
from hybrid.geometry import shape_polygon
from hybrid.rigid.geometry import sample_contour


def _random_convex(rng, n=12, scale=10.0, shift=50.0):
    p = rng.normal(size=(n, 2)) * scale + shift
    return p[ConvexHull(p).vertices]  # counter-clockwise


@pytest.mark.parametrize("seed", range(10))
def test_geometry_mass_properties_match_pymunk(seed):
    rng = np.random.default_rng(seed)
    v = _random_convex(rng, shift=rng.uniform(-100, 100))
    area, c, j = polygon_mass_properties(v)
    assert area == pytest.approx(pymunk.area_for_poly([tuple(p) for p in v]), rel=1e-10)
    mass = 3.7
    # pymunk: moment about the body origin of a polygon offset from it; with the centroid at
    # the origin it is the centroidal moment
    moment = pymunk.moment_for_poly(mass, [tuple(p) for p in v], offset=(-c[0], -c[1]))
    assert mass * j / area == pytest.approx(moment, rel=1e-9)
    # and about the origin of the coordinates (parallel axes)
    moment0 = pymunk.moment_for_poly(mass, [tuple(p) for p in v])
    assert mass * (j / area + c @ c) == pytest.approx(moment0, rel=1e-9)


def test_geometry_disc_is_inscribed_ngon():
    v = shape_polygon({"kind": "disc", "center": [1.0, 2.0], "radius": 3.0, "sides": 64})
    area, c, _ = polygon_mass_properties(v)
    assert area == pytest.approx(0.5 * 64 * 9.0 * np.sin(2 * np.pi / 64), rel=1e-12)
    np.testing.assert_allclose(c, [1.0, 2.0], atol=1e-12)


def test_geometry_contour_points_include_vertices_and_spacing():
    v = shape_polygon({"kind": "rectangle", "bounds": [0, 0, 10, 3]})
    p, s = sample_contour(v, 1.0)
    assert len(p) == 26
    for q in v:
        assert np.min(np.linalg.norm(p - q, axis=1)) < 1e-12
    d = np.linalg.norm(p[s[:, 1]] - p[s[:, 0]], axis=1)
    assert d.max() <= 1.0 + 1e-12
    assert polygon_area(p) > 0  # counter-clockwise


def test_geometry_periodic_chains_close_across_seam():
    v = shape_polygon({"kind": "rectangle", "bounds": [0, 0, 20, 2]})
    p, s = periodic_chains(v, 20.0, 1.0)
    assert len(p) == 40  # 20 bottom, 20 top, no end faces
    d = p[s[:, 1]] - p[s[:, 0]]
    d[:, 0] -= 20.0 * np.round(d[:, 0] / 20.0)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    # bottom runs +x (material above, on the left), top runs -x
    assert np.all(d[:20, 0] > 0) and np.all(d[20:, 0] < 0)
