"""The committed base meshes: periodic, graded from 0.1 µm at the bottom, well shaped."""

import os

import numpy as np
import pytest

from fem_cases import body, build, load
from hybrid.fem.meshing import read_mesh

MESHES = os.path.join(os.path.dirname(__file__), "..", "..", "meshes")


def _angles(p, c):
    ang = []
    for k in range(3):
        a, b, d = p[c[:, k]], p[c[:, (k + 1) % 3]], p[c[:, (k + 2) % 3]]
        u, v = b - a, d - a
        cos = np.sum(u * v, axis=1) / np.linalg.norm(u, axis=1) / np.linalg.norm(v, axis=1)
        ang.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return np.concatenate(ang)


@pytest.mark.parametrize("name,size,h0", [("base_paper.msh", (200.0, 30.0), 0.1),
                                          ("base_demo.msh", (40.0, 8.0), 0.25)])
def test_fem_committed_base_mesh_is_periodic_graded_and_well_shaped(name, size, h0):
    p, c = read_mesh(os.path.join(MESHES, name), "triangle")
    assert np.allclose(p.min(axis=0), 0.0) and np.allclose(p.max(axis=0), size)
    bottom = np.sort(p[np.isclose(p[:, 1], 0.0), 0])
    top = np.sort(p[np.isclose(p[:, 1], size[1]), 0])
    assert np.diff(bottom).max() == pytest.approx(h0, rel=0.05)
    assert np.diff(top).min() > 5 * h0  # coarse at the fixed top
    assert _angles(p, c).min() > 25.0
    left = np.sort(p[np.isclose(p[:, 0], 0.0), 1])
    right = np.sort(p[np.isclose(p[:, 0], size[0]), 1])
    assert np.allclose(left, right)


def test_fem_demo_base_mesh_builds_as_a_periodic_body_with_the_top_fixed():
    path = os.path.abspath(os.path.join(MESHES, "base_demo.msh"))
    c = build([body(None, 0.25, "P1", mesh=path)], [load(0, "top", "fix", ["x", "y"])],
              periodic_x=40.0)
    assert c.bodies[0]["periodic"] == (0.0, 40.0)
    x = c.node_X[c.boundary_node]
    bottom = x[:, 1] < 1e-9
    assert c.boundary_length[bottom].sum() == pytest.approx(40.0)
    assert np.all(c.boundary_inv_mass[x[:, 1] > 8.0 - 1e-9] == 0.0)  # fixed top
