"""The boundary layer of the meshfree quadrature (option ``boundary_gauss_points``).

Triangles with a contour node get their own rule (3 points by default), the others
``gauss_points``: the weights still integrate the body's area, every triangle keeps its
points together in its place, and the consistency correction still makes the weak-form
patch test exact (an affine displacement leaves no force on any interior node).
"""

import numpy as np
import pytest

from hybrid.case.options import MESHFREE_DEFAULTS
from hybrid.meshfree.grain import grain_tables

PENTAGON = {"kind": "polygon", "vertices": [[0.0, 0.0], [2.2, 0.3], [2.6, 1.9], [1.1, 2.7], [-0.3, 1.6]]}


def _area(v):
    v = np.asarray(v)
    return 0.5 * abs(np.dot(v[:, 0], np.roll(v[:, 1], -1)) - np.dot(v[:, 1], np.roll(v[:, 0], -1)))


@pytest.mark.parametrize("inner,edge", [(1, 3), (1, 6), (3, 3), (1, 1), (3, 6)])
def test_boundary_rule_counts_and_weights(inner, edge):
    opts = dict(MESHFREE_DEFAULTS, gauss_points=inner, boundary_gauss_points=edge)
    t = grain_tables(PENTAGON, 0.3, opts)
    contour = np.zeros(len(t["nodes"]), bool)
    contour[t["b_node"]] = True
    at_edge = contour[t["tri"]].any(axis=1)
    assert at_edge.any() and not at_edge.all()
    assert len(t["gp_w"]) == edge * at_edge.sum() + inner * (~at_edge).sum()
    assert t["gp_w"].sum() == pytest.approx(_area(PENTAGON["vertices"]), rel=1e-12)
    assert (t["gp_w"] > 0).all()
    # each triangle's points lie inside it, in the triangles' order
    count = np.where(at_edge, edge, inner)
    owner = np.repeat(np.arange(len(t["tri"])), count)
    p = t["nodes"][t["tri"][owner]]
    g = t["gp_x"]
    for k in range(3):
        a, b = p[:, k], p[:, (k + 1) % 3]
        cross = (b[:, 0] - a[:, 0]) * (g[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (g[:, 0] - a[:, 0])
        assert (cross > 0).all()


def test_mixed_rule_passes_the_weak_form_patch_test():
    """sum_g w_g grad phi_I(x_g) equals the contour integral of phi_I n for every node once
    corrected, with the mixed rule as with a uniform one."""
    for edge in (1, 3):
        t = grain_tables(PENTAGON, 0.3, dict(MESHFREE_DEFAULTS, gauss_points=1, boundary_gauss_points=edge))
        assert t["vc_after"] < 1e-10 * max(t["vc_before"], 1e-30) + 1e-12, (edge, t["vc_before"], t["vc_after"])
