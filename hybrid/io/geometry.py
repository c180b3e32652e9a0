"""The geometry a result file carries beside its frames (an extension to schema v1).

Written once, at file creation (docs/case-format.md, "Extensions to v1"):

- ``/nodes/<group>/cells`` (C, k) int64: node indices into the group's node arrays, with
  attribute ``cell_type`` (meshio's name: "triangle", "quad" or "triangle6");
- ``/nodes/<group>/body`` (N,) int64: the body of every node, an index into
- ``/nodes/<group>/body_names`` (B,) str: the group's bodies in order;
- ``/bodies/<name>/vertices`` (V, 2) float, µm: a rigid body's polygon in its body frame
  (centre of mass at the origin, angle 0), so that ``world = R(angle) v + position``;
  attribute ``group``.
"""

import h5py
import numpy as np

__all__ = ["write_geometry"]


def write_geometry(f, model):
    """Write the cells of the deformable groups and the rigid polygons into ``f``.

    Parameters
    ----------
    f : h5py.File, open for writing (before SWMR mode)
    model : hybrid.model.Model
    """
    for comp in model.components:
        if not comp.deformable:  # the same test as the writer's for node output
            continue
        for group, c in comp.node_cells().items():
            g = f.require_group(f"nodes/{group}")
            ds = g.create_dataset("cells", data=np.asarray(c["cells"], np.int64))
            ds.attrs["cell_type"] = c["cell_type"]
            g.create_dataset("body", data=np.asarray(c["body"], np.int64))
            g.create_dataset("body_names", data=c["body_names"], dtype=h5py.string_dtype())
    rig = model.component("rigid")
    if rig is None:
        return
    groups = model.interface.body_group
    for k, name in enumerate(rig.body_names):
        g = f.require_group(f"bodies/{name}")
        ds = g.create_dataset("vertices", data=rig.vertices[k] - rig.q0[k, :2])
        ds.attrs["group"] = model.group_names[groups[rig.body_index[k]]]
