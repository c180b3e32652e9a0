"""hybrid.geometry: the polygon helpers against exact values."""

import numpy as np
import pytest

from hybrid.geometry import (edge_mask, min_image, points_in_polygon, polygon_area, polygon_centroid,
                             polygon_defect, polygon_mass_properties,
                             triangle_area)

SQUARE = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])


def test_polygon_area_sign_follows_orientation():
    assert polygon_area(SQUARE) == 4.0
    assert polygon_area(SQUARE[::-1]) == -4.0


def test_polygon_centroid_and_mass_properties_of_a_rectangle():
    v = np.array([[1.0, 1.0], [4.0, 1.0], [4.0, 3.0], [1.0, 3.0]])
    assert polygon_centroid(v) == pytest.approx([2.5, 2.0], abs=1e-14)
    area, c, j = polygon_mass_properties(v)
    assert area == pytest.approx(6.0, rel=1e-14)
    assert c == pytest.approx([2.5, 2.0], abs=1e-14)
    assert j == pytest.approx(6.0 * (9.0 + 4.0) / 12.0, rel=1e-13)  # A (a^2 + b^2) / 12


def test_triangle_area_is_vectorised_and_signed():
    p = np.zeros((2, 2))
    q = np.array([[1.0, 0.0], [0.0, 1.0]])
    r = np.array([[0.0, 1.0], [1.0, 0.0]])
    assert triangle_area(p, q, r).tolist() == [0.5, -0.5]


def test_points_in_polygon_even_odd():
    pts = np.array([[1.0, 1.0], [3.0, 1.0], [1.0, -0.5], [0.5, 1.9]])
    assert points_in_polygon(pts, SQUARE).tolist() == [True, False, False, True]
    assert points_in_polygon(pts, SQUARE[::-1]).tolist() == [True, False, False, True]


def test_polygon_defect_finds_crossings_touches_and_folds():
    bow = np.array([[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]])
    assert polygon_defect(bow) == ("cross", 0, 2)
    touch = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 0.0], [2.0, 2.0]])  # vertex 2 on edge 0
    assert polygon_defect(touch)[0] in ("fold", "cross")
    assert polygon_defect(SQUARE) is None


def test_min_image_wraps_into_half_periods():
    dx = np.array([-7.0, -2.0, 0.0, 2.0, 7.0])
    assert min_image(dx, 10.0).tolist() == [3.0, -2.0, 0.0, 2.0, -3.0]
    assert min_image(dx, 0.0) is dx


def test_edge_mask_takes_the_points_within_tol_inside_each_edge():
    # a 0.5 µm grid on [0, 2] x [0, 1]: each edge takes its own row or column of nodes
    x = np.array([[i * 0.5, j * 0.5] for i in range(5) for j in range(3)])
    lo, hi = x.min(axis=0), x.max(axis=0)
    for edge, axis, at in (("bottom", 1, 0.0), ("top", 1, 1.0), ("left", 0, 0.0), ("right", 0, 2.0)):
        m = edge_mask(x, edge, lo, hi, 0.25)
        assert m.tolist() == (x[:, axis] == at).tolist()
    assert edge_mask(x, "top", lo, hi, 0.5).sum() == 10  # tol reaching the next row takes it
    with pytest.raises(ValueError, match="unknown edge"):
        edge_mask(x, "side", lo, hi, 0.25)
