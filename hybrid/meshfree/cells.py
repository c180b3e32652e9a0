"""Cells of meshfree grains for result files (``/nodes/<group>/cells``, ``body``).

The cells are the background triangles of each grain's quadrature (meshio
``"triangle"``), in the group's node numbering (that of ``node_reference``).  They only
carry the picture: MLS fields are smooth across them.  A periodic grain's triangles at its
right end refer to left-end nodes: readers draw them with the minimum image in x.
"""

import numpy as np

from hybrid.io.cells import group_cells
from hybrid.meshfree.output import _group_nodes

__all__ = ["node_cells"]


def node_cells(comp):
    """{group: {"cells", "cell_type", "body", "body_names"}} (see `hybrid.io.cells.group_cells`)."""
    node_body = np.repeat(np.arange(len(comp.body_names)), np.diff(comp.body_node))
    return group_cells(_group_nodes(comp), [("triangle", comp.cell_tri)], node_body, comp.body_names)
