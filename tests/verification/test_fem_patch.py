"""Patch test: a uniform stress state is reproduced by every element (explicit solver)."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "fem"))
from fem_cases import body, build, load  # noqa: E402
from hybrid.fem import relax  # noqa: E402


def _distorted_mesh(tmp_path, element):
    """A mesh file with irregular interior nodes (meshio round trip)."""
    import meshio

    from hybrid.fem.meshing import rectangle_mesh

    kind = "quad" if element == "Q1" else "triangle"
    p, c = rectangle_mesh([0, 0, 4, 3], 0.5, kind, "bottom", 1.25)
    rng = np.random.default_rng(3)
    inner = (p[:, 0] > 1e-9) & (p[:, 0] < 4 - 1e-9) & (p[:, 1] > 1e-9) & (p[:, 1] < 3 - 1e-9)
    p[inner] += 0.08 * rng.uniform(-1, 1, (inner.sum(), 2))
    path = str(tmp_path / f"patch_{element}.msh")
    meshio.write(path, meshio.Mesh(np.column_stack([p, np.zeros(len(p))]), [(kind, c)]),
                 file_format="gmsh22", binary=False)
    return path


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_fem_patch_uniform_stress_reproduced_to_1e10(element, tmp_path):
    path = _distorted_mesh(tmp_path, element)
    loads = [load(0, "bottom", "fix", ["y"]), load(1, "left", "fix", ["x"]),
             load(2, "top", "pressure", 10.0), load(3, "right", "pressure", 4.0)]
    c = build([body(None, 0.25, element, mesh=path)], loads)
    st = c.init_state()
    relax(c, st, damping="auto", tol=1e-12, max_steps=40000)
    s = c.gauss_stress(st)[0]
    err = max(np.abs(s[..., 0] + 4.0).max(), np.abs(s[..., 1] + 10.0).max(),
              np.abs(s[..., 2]).max()) / 10.0
    assert err < 1e-10
    assert st["load_reaction"][0] == pytest.approx([0.0, 40.0], rel=1e-10)
    assert st["load_reaction"][1] == pytest.approx([12.0, 0.0], rel=1e-10)
