"""Cells of FEM bodies for result files (``/nodes/<group>/cells``, ``body``).

P1 elements are written as meshio ``"triangle"``, Q1 as ``"quad"`` and P2 as
``"triangle6"`` (corners, then the mid-side nodes of edges 0-1, 1-2, 2-0: scikit-fem's
element DOF order), counter-clockwise, in the group's node numbering (that of
``node_reference``).  A
periodic body's elements at its right end refer to the left-edge nodes their right-edge
nodes were joined to: readers draw them with the minimum image in x.
"""

import numpy as np

from hybrid.fem.output import _group_nodes
from hybrid.io.cells import group_cells, orient_ccw

__all__ = ["node_cells", "CELL_TYPE"]

#: meshio cell type of each element
CELL_TYPE = {"P1": "triangle", "Q1": "quad", "P2": "triangle6"}


def node_cells(comp):
    """{group: {"cells", "cell_type", "body", "body_names"}} (see `hybrid.io.cells.group_cells`)."""
    blocks = []
    for g in comp.groups:
        ct = CELL_TYPE[g["element"]]
        blocks.append((ct, orient_ccw(ct, g["nodes"], comp.node_X, comp.period or None)))
    node_body = np.repeat(np.arange(len(comp.bodies)), np.diff(comp.body_node))
    return group_cells(_group_nodes(comp), blocks, node_body, [b["name"] for b in comp.bodies])
