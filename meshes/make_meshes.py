"""Make the committed base meshes: ``python meshes/make_meshes.py``.

* ``base_paper.msh``: the paper's non-degradable cobalt base, 200 x 30 µm, x in [0, 200],
  y in [0, 30] (shift it with the case's coordinates by meshing another rectangle if needed),
  periodic in x (left and right edge nodes at equal heights), graded from the grains' node
  spacing 0.1 µm at its bottom edge (the one that carries the matrix) to 3 µm at the fixed
  top, growth 1.15 per row.
* ``base_demo.msh``: a small base for the demo case, 40 x 8 µm, periodic, graded from 0.25 µm
  at the bottom to 1.5 µm, growth 1.2.

Triangles (elements P1 or P2); a Q1 base is meshed at run time from ``rectangle`` with the
``grade_edge`` option.  Files are gmsh 2.2 binary, read by meshio.
"""

import os
import sys

import meshio
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from hybrid.fem.meshing import rectangle_mesh  # noqa: E402

MESHES = {
    "base_paper.msh": dict(bounds=(0.0, 0.0, 200.0, 30.0), spacing=0.1, ratio=1.15, max_spacing=3.0),
    "base_demo.msh": dict(bounds=(0.0, 0.0, 40.0, 8.0), spacing=0.25, ratio=1.2, max_spacing=1.5),
}


def make(name, bounds, spacing, ratio, max_spacing):
    p, c = rectangle_mesh(bounds, spacing, "triangle", "bottom", ratio, max_spacing)
    path = os.path.join(HERE, name)
    mesh = meshio.Mesh(np.column_stack([p, np.zeros(len(p))]), [("triangle", c)])
    meshio.write(path, mesh, file_format="gmsh22", binary=True)
    return path, len(p), len(c)


if __name__ == "__main__":
    for name, spec in MESHES.items():
        path, n_p, n_c = make(name, **spec)
        print(f"{name}: {n_p} nodes, {n_c} triangles, {os.path.getsize(path) / 1e6:.2f} MB")
