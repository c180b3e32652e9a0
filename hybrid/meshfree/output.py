"""Per-node output of meshfree grains for result files (``[output] fields``).

MLS does not interpolate: the displacement and velocity written for a field node are those
of the material point at its reference position, ``sum_j phi_j(X_I) u_j``, not the nodal
parameter ``u_I``.  Stresses are computed at the Gauss points and carried to the nodes by
the lumped (row-sum) L2 projection with the same MLS functions,
``s_I = sum_g w_g phi_I(x_g) s_g / sum_g w_g phi_I(x_g)`` (the denominator is the node's
lumped-mass area, positive for every node), component by component (xx, yy, xy, zz); the
stress fields (``stress``, von Mises in plane strain with sigma_zz, ``shear_stress`` =
sigma_xy, in-plane ``max_shear``) are evaluated from the projected components by
:func:`hybrid.stress.stress_fields`, as for FEM bodies.
"""

import numpy as np

from hybrid.stress import STRESS_FIELDS, stress_fields

__all__ = ["node_reference", "node_output", "node_damage", "node_stress", "project_to_nodes",
           "FIELDS"]

#: fields a meshfree component writes (``active`` always)
FIELDS = ("displacement", "velocity") + STRESS_FIELDS + ("damage",)


def _group_nodes(comp):
    """{group: node indices} in body order (a body without a group is its own group)."""
    out = {}
    for k, name in enumerate(comp.body_names):
        g = comp.body_groups[k] or name
        out.setdefault(g, []).append(np.arange(comp.body_node[k], comp.body_node[k + 1]))
    return {g: np.concatenate(v) for g, v in out.items()}


def node_reference(comp):
    """{group: (N, 2) float} reference positions of the field nodes, µm."""
    return {g: comp.node_X[i].copy() for g, i in _group_nodes(comp).items()}


def _interp(comp, a):
    """sum_j phi_j(X_I) a_j for every node I: (n, 2)."""
    own = np.repeat(np.arange(comp.n_nodes), np.diff(comp.n_ptr))
    return np.column_stack([np.bincount(own, comp.n_phi * a[comp.n_nbr, c], comp.n_nodes) for c in range(a.shape[1])])


def project_to_nodes(comp, values):
    """Lumped L2 projection of Gauss-point values (n_g, k) to the field nodes (n, k)."""
    own = np.repeat(np.arange(len(comp.gp_w)), np.diff(comp.gp_ptr))
    wphi = comp.gp_phi * comp.gp_w[own]
    nbr = comp.gp_nbr.astype(np.int64)
    num = np.column_stack([np.bincount(nbr, wphi * values[own, c], comp.n_nodes) for c in range(values.shape[1])])
    return num / comp.node_area[:, None]


def node_stress(comp, st):
    """(n, 4) MPa: Cauchy ``sxx, syy, sxy, szz`` at the field nodes (lumped L2 projection of
    the Gauss-point stress)."""
    from hybrid.meshfree.stress import gauss_stress_zz

    return project_to_nodes(comp, gauss_stress_zz(comp, st)[0])


def node_output(comp, st, fields):
    """{group: {field: array}} of the requested fields plus ``active``.

    Parameters
    ----------
    comp : MeshfreeComponent
    st : dict
        Component state.
    fields : sequence of str
        Among "displacement" (N, 2) µm, "velocity" (N, 2) m/s, "stress" (N, 4) MPa
        (Cauchy sxx, syy, sxy, szz), "von_mises" (N,) MPa, "shear_stress" (N,) MPa (Cauchy
        sigma_xy), "max_shear" (N,) MPa (in-plane), "damage" (N,); other names are ignored.

    Notes
    -----
    ``damage`` is zeros here: the grains themselves carry no damage variable; the damage of
    the cohesive bonds lives in the interface, which fills this field from its bonds
    (``Interface.point_damage`` of the boundary points, onto the nodes
    ``comp.boundary_node``). ``active`` (N,) bool is false on the nodes of the grains the
    wear probe ejected (``st["body_ejected"]``, set by ``MeshfreeComponent.deactivate``).
    """
    fields = list(fields)
    full = {}
    if "displacement" in fields:
        full["displacement"] = _interp(comp, st["node_u"])
    if "velocity" in fields:
        full["velocity"] = _interp(comp, st["node_v"])
    if any(f in STRESS_FIELDS for f in fields):
        full.update(stress_fields(node_stress(comp, st), fields))
    if "damage" in fields:
        full["damage"] = np.zeros(comp.n_nodes)  # the lead fills it from the interface's bonds
    active = np.repeat(~st["body_ejected"], np.diff(comp.body_node))
    out = {}
    for g, idx in _group_nodes(comp).items():
        d = {key: np.ascontiguousarray(a[idx]) for key, a in full.items()}
        d["active"] = active[idx]
        out[g] = d
    return out


def node_damage(comp, point_damage):
    """{group: (N,) float}: each boundary point's damage on the node under it, 0 inside.

    Parameters
    ----------
    point_damage : (n_boundary,) float
        Damage of the interface's bonds per boundary point of this component.
    """
    d = np.zeros(comp.n_nodes)
    np.maximum.at(d, comp.boundary_node, np.asarray(point_damage, dtype=np.float64))
    return {g: d[i] for g, i in _group_nodes(comp).items()}
