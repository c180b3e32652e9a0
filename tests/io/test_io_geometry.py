"""The geometry extension of result files: cells, node bodies, rigid polygons."""

import h5py
import numpy as np
import pytest

import hybrid
from hybrid.io.cells import linear_cells, unwrap_cells
from hybrid.geometry import polygon_area, polygon_mass_properties
from hybrid.rigid.geometry import triangulate_polygon
from tests.io.cases import deformable_case


def _areas(p):
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


@pytest.mark.parametrize("element, cell_type, k", [("P1", "triangle", 3), ("Q1", "quad", 4),
                                                    ("P2", "triangle6", 6)])
def test_geometry_cells_tile_every_body(tmp_path, element, cell_type, k):
    """The cells of each group cover its bodies exactly (areas 16 and 2 x 4 µm^2), all
    counter-clockwise once the periodic seam is minimum-imaged; P2 mid-side nodes sit at
    the middle of edges 0-1, 1-2, 2-0 (meshio's triangle6)."""
    out = tmp_path / "g.h5"
    hybrid.run(deformable_case(element, duration=0.002), out=out)
    with h5py.File(out, "r") as f:
        base = f["nodes/base"]
        assert base["cells"].attrs["cell_type"] == cell_type and base["cells"].shape[1] == k
        X = base["reference_position"][:]
        c = base["cells"][:]
        assert c.min() >= 0 and c.max() < len(X) and len(np.unique(c)) == len(X)
        _, tri, _ = linear_cells(cell_type, c)
        a = _areas(unwrap_cells(X, tri, 8.0))
        assert a.min() > 0 and a.sum() == pytest.approx(16.0, rel=1e-12)
        seam = np.ptp(X[tri][..., 0], axis=1) > 4.0  # cells joined across x = 8 -> 0
        assert seam.any()
        if cell_type == "triangle6":
            p = unwrap_cells(X, c, 8.0)
            for m, (i, j) in zip((3, 4, 5), ((0, 1), (1, 2), (2, 0))):
                assert np.allclose(p[:, m], 0.5 * (p[:, i] + p[:, j]), atol=1e-12)
        assert list(base["body_names"].asstr()[:]) == ["base"] and np.all(base["body"][:] == 0)
        g = f["nodes/grains"]
        assert g["cells"].attrs["cell_type"] == "triangle"
        Xg = g["reference_position"][:]
        cg = g["cells"][:]
        ag = _areas(unwrap_cells(Xg, cg, 8.0))
        body = g["body"][:]
        assert list(g["body_names"].asstr()[:]) == ["g0", "g1"]
        assert ag.min() > 0
        for b, x0 in ((0, 0.0), (1, 4.0)):  # each grain's cells: its own nodes, area 4
            mine = body[cg[:, 0]] == b
            assert np.all(body[cg[mine]] == b)
            assert ag[mine].sum() == pytest.approx(4.0, rel=1e-12)
            assert Xg[body == b, 0].min() == pytest.approx(x0)


def test_geometry_rigid_vertices_in_body_frame(tmp_path):
    """world = R(angle) v + position reproduces the case's polygon at frame 0."""
    out = tmp_path / "r.h5"
    case = deformable_case("P1", duration=0.002)
    hybrid.run(case, out=out)
    poly = np.array(case["bodies"][3]["polygon"])
    with h5py.File(out, "r") as f:
        v = f["bodies/debris/vertices"][:]
        assert f["bodies/debris/vertices"].attrs["group"] == "debris"
        _, c, _ = polygon_mass_properties(v)
        assert np.allclose(c, 0.0, atol=1e-12)
        th = f["bodies/debris/angle"][0]
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        assert np.allclose(v @ R.T + f["bodies/debris/position"][0], poly, atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_triangulate_polygon_tiles_star(seed):
    """Ear clipping of a random star polygon: n - 2 triangles, all counter-clockwise, whose
    areas add up to the polygon's."""
    rng = np.random.default_rng(seed)
    n = 7 + 5 * seed
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(0.3, 1.0, n)
    v = np.column_stack([r * np.cos(a), r * np.sin(a)])
    t = triangulate_polygon(v)
    assert t.shape == (n - 2, 3)
    areas = [polygon_area(v[x]) for x in t]
    assert min(areas) > 0
    assert sum(areas) == pytest.approx(polygon_area(v), rel=1e-12)
