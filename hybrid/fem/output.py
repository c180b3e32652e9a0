"""Per-node output of FEM bodies for result files (``[output] fields``).

FEM nodes interpolate, so displacement and velocity are the nodal values.  Stresses are
evaluated at the quadrature points and carried to the nodes as the area-weighted mean, over
the elements around a node, of each element's mean stress (component by component: xx, yy,
xy, zz); a uniform stress is reproduced exactly.  The stress fields (``stress``, von Mises in
plane strain with sigma_zz, ``shear_stress`` = sigma_xy, in-plane ``max_shear``) are evaluated
from the nodal components by :func:`hybrid.stress.stress_fields`.  Nodes of the bodies of one
group are concatenated in body order; a body without a group is its own group.
"""

import numpy as np

from hybrid.kernels import fem_force as kf
from hybrid.stress import STRESS_FIELDS, stress_fields

__all__ = ["gauss_stress", "node_stress", "node_reference", "node_output", "node_damage",
           "FIELDS"]

#: fields an FEM component writes (``active`` always)
FIELDS = ("displacement", "velocity") + STRESS_FIELDS + ("damage",)


def gauss_stress(comp, st):
    """Cauchy stress at the quadrature points, one ``(ne, nq, 4)`` array per element group
    (``sxx, syy, sxy, szz``, MPa)."""
    res = []
    for g in comp.groups:
        out = np.zeros(g["dNdX"].shape[:2] + (4,))
        kf.fem_gauss_stress(g["nodes"], g["dNdX"], g["mu"], g["lam"],
                            np.full(len(g["mu"]), g["nonlinear"]), st["node_x"],
                            comp.node_X, out)
        res.append(out)
    return res


def node_stress(comp, st):
    """(n, 4) MPa: area-weighted mean over each node's elements of their mean stress."""
    acc = np.zeros((comp.n_nodes, 4))
    wsum = np.zeros(comp.n_nodes)
    for g, s in zip(comp.groups, gauss_stress(comp, st)):
        area = g["w"].sum(axis=1)
        mean = np.einsum("eq,eqk->ek", g["w"], s) / area[:, None]
        for a in range(g["nodes"].shape[1]):
            np.add.at(acc, g["nodes"][:, a], area[:, None] * mean)
            np.add.at(wsum, g["nodes"][:, a], area)
    return acc / np.maximum(wsum, 1e-300)[:, None]


def _group_nodes(comp):
    """{group: node indices}, bodies of a group concatenated in body order."""
    out = {}
    for b in comp.bodies:
        out.setdefault(b["group"] or b["name"], []).append(
            np.arange(b["offset"], b["offset"] + b["n_nodes"]))
    return {g: np.concatenate(v) for g, v in out.items()}


def node_reference(comp):
    """{group: (N, 2) float} reference node positions, µm.  Periodic bodies list every node
    once (the right-edge nodes are joined to their left twins)."""
    return {g: comp.node_X[i].copy() for g, i in _group_nodes(comp).items()}


def node_output(comp, st, fields):
    """{group: {field: array}} of the requested fields plus ``active``.

    Parameters
    ----------
    comp : FemComponent
    st : dict
        Component state.
    fields : sequence of str
        Among "displacement" (N, 2) µm, "velocity" (N, 2) m/s, "stress" (N, 4) MPa
        (Cauchy sxx, syy, sxy, szz), "von_mises" (N,) MPa, "shear_stress" (N,) MPa (Cauchy
        sigma_xy), "max_shear" (N,) MPa (in-plane), "damage" (N,); other names are ignored.

    Notes
    -----
    ``damage`` is zeros here: the base carries no damage variable; the damage of cohesive
    bonds lives in the interface, which fills the field through :func:`node_damage`.
    ``active`` is all True (a base is never ejected).
    """
    fields = list(fields)
    full = {}
    if "displacement" in fields:
        full["displacement"] = st["node_x"] - comp.node_X
    if "velocity" in fields:
        full["velocity"] = st["node_v"]
    if any(f in STRESS_FIELDS for f in fields):
        full.update(stress_fields(node_stress(comp, st), fields))
    if "damage" in fields:
        full["damage"] = np.zeros(comp.n_nodes)
    out = {}
    for g, idx in _group_nodes(comp).items():
        d = {k: np.ascontiguousarray(a[idx]) for k, a in full.items()}
        d["active"] = np.ones(len(idx), dtype=bool)
        out[g] = d
    return out


def node_damage(comp, point_damage):
    """{group: (N,) float}: the damage of each boundary point on its node, 0 inside.

    ``point_damage`` : (n_boundary,) float, the interface's damage of the component's
    boundary points (``Interface.point_damage``, sliced at ``point_offset``).
    """
    d = np.zeros(comp.n_nodes)
    d[comp.boundary_node] = np.asarray(point_damage, float)
    return {g: d[i] for g, i in _group_nodes(comp).items()}
