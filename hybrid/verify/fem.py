"""Analytic verification cases of the FEM bodies: Flamant (relaxed explicitly), Hertz 2D.

Used by tests/verification/test_fem_*.py and benchmarks/fem_work_precision.py.
"""

import time

import numpy as np

from hybrid.case import load_case
from hybrid.fem.component import FemComponent
from hybrid.fem.solve import relax
from hybrid.verify.hertz import hertz_measure

__all__ = ["flamant_stress", "flamant", "stress_error", "hertz", "hertz_case"]

COBALT = {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0, "damping": 0.0}


def flamant_stress(x, y, P):
    """Flamant line load ``P`` (N/m) at the origin on the half-plane ``y < 0``.

    ``sigma_rr = -2 P cos(theta) / (pi r)`` (theta from the inward normal), all other
    polar components zero.  Returns ``sxx, syy, sxy`` (MPa) at points ``x, y`` (µm).
    """
    r2 = x * x + y * y
    c = 2.0 * P * y / (np.pi * r2 * r2)
    return c * x * x, c * y * y, c * x * y


def stress_error(comp, st, b, exact, intorder=6):
    """Relative L2 error of the small-strain stress of body ``b`` against ``exact(x, y)``."""
    import skfem

    basis = comp.bodies[b]["basis"]
    vb = skfem.Basis(basis.mesh, basis.elem, intorder=intorder)
    lam, mu = comp.groups[0]["lam"][0], comp.groups[0]["mu"][0]
    g = vb.interpolate(comp.body_displacement(st, b)).grad  # (2, 2, ne, nq)
    exx, eyy, exy = g[0, 0], g[1, 1], 0.5 * (g[0, 1] + g[1, 0])
    sh = (lam * (exx + eyy) + 2 * mu * exx, lam * (exx + eyy) + 2 * mu * eyy, 2 * mu * exy)
    X = np.asarray(vb.global_coordinates())
    se = exact(X[0], X[1])
    num = sum((a - e) ** 2 for a, e in zip(sh, se)) + (sh[2] - se[2]) ** 2
    den = sum(e ** 2 for e in se) + se[2] ** 2
    return float(np.sqrt(np.sum(num * vb.dx) / np.sum(den * vb.dx)))


def flamant(element, h, P=10.0, tol=1e-9, bounds=(-1.0, -1.5, 1.0, -0.5)):
    """Block under the exact Flamant tractions on its whole boundary, relaxed explicitly.

    Parameters
    ----------
    element : {"P1", "P2", "Q1"}
    h : float, µm
        Element size.
    P : float, N/m
        Line load at the origin (outside the block, above its top edge).

    Returns
    -------
    dict with ``element, h, dofs, error`` (relative L2 stress error), ``steps``,
    ``wall_s`` (set-up + relaxation + error, s).
    """
    import skfem

    t0 = time.perf_counter()
    case = load_case({"run": {"duration": 1.0}, "materials": {"co": COBALT},
                      "bodies": [{"name": "block", "group": "base", "model": "fem",
                                  "material": "co", "rectangle": list(bounds),
                                  "node_spacing": h, "element": element}]})
    comp = FemComponent.build(case.run, case.materials, list(enumerate(case.bodies)), [],
                              case.base_dir)
    st = comp.init_state()
    basis = comp.bodies[0]["basis"]
    fb = skfem.FacetBasis(basis.mesh, basis.elem, intorder=14)

    @skfem.LinearForm
    def traction(v, w):
        sxx, syy, sxy = flamant_stress(w.x[0], w.x[1], P)
        n = w.n
        return (sxx * n[0] + sxy * n[1]) * v[0] + (sxy * n[0] + syy * n[1]) * v[1]

    comp.add_external_dof_forces(st, 0, traction.assemble(fb))
    steps, _ = relax(comp, st, damping="auto", tol=tol, max_steps=500000)
    err = stress_error(comp, st, 0, lambda x, y: flamant_stress(x, y, P))
    return {"element": element, "h": h, "dofs": 2 * comp.n_nodes, "error": err,
            "steps": steps, "wall_s": time.perf_counter() - t0}


def hertz_case(element, h, E=2110.0, nu=0.3, R=10.0, P=100.0, duration=0.25, sides=1000):
    """Case dict: a rigid 1000-sided cylinder pressed by ``P`` (N/m) on a 20 x 10 µm block.

    The block (bottom fixed, graded from ``h`` at its top) and the cylinder (frictionless
    Mohr-Coulomb contact, k_n = 1e6 MPa/µm) are damped to rest (mass-proportional rates
    30/µs and 100/µs).
    """
    return {
        "run": {"duration": duration, "dt": "auto", "dt_safety": 0.5,
                "output_interval": duration},
        "materials": {
            "co": {"model": "linear-elastic", "E": E, "nu": nu, "density": 8900.0,
                   "damping": 30.0},
            "steel": {"model": "rigid", "density": 890.0, "damping": 100.0}},
        "bodies": [
            {"name": "block", "group": "base", "model": "fem", "material": "co",
             "rectangle": [-10.0, -10.0, 10.0, 0.0], "node_spacing": h, "element": element,
             "options": {"grade_edge": "top", "grade_ratio": 1.25, "max_spacing": 1.5}},
            {"name": "cyl", "group": "tool", "model": "rigid", "material": "steel",
             "disc": {"center": [0.0, R + 1e-4], "radius": R, "sides": sides},
             "node_spacing": 0.05}],
        "loads": [{"body": "block", "edge": "bottom", "fix": ["x", "y"]},
                  {"body": "cyl", "force": [0.0, -P]}],
        "contacts": [{"between": ["tool", "base"], "law": "mohr-coulomb", "k_n": 1e6,
                      "mu": 0.0, "damping": 0.5}],
    }


def hertz(element, h, E=2110.0, nu=0.3, R=10.0, P=100.0, duration=0.25):
    """Run :func:`hertz_case` through ``hybrid.build_scene`` and measure the contact.

    The contact forces on the block's top nodes are the total nodal forces minus the
    block's own (internal, damping), measured against Hertz by
    :func:`hybrid.verify.hertz.hertz_measure` at the nodes' reference x.

    Returns
    -------
    dict with ``element, h, dofs, a_ratio`` (a / a_Hertz), ``p_ratio`` (p_max / p_0),
    ``force_ratio`` (sum F / P), ``error`` (max of |a_ratio - 1|, |p_ratio - 1|), ``wall_s``.
    """
    import hybrid

    t0 = time.perf_counter()
    scene = hybrid.build_scene(hertz_case(element, h, E, nu, R, P, duration))
    comp = next(c for c in scene.model.components if c.kind == "fem")
    st = scene.state.comp[scene.model.components.index(comp)]
    while scene.state.t < duration:
        scene.step()
    total = st["node_f"].copy()
    saved = {k: v.copy() for k, v in st.items()}
    comp.compute_forces(st, scene.state.t)
    f_contact = total - st["node_f"]
    for k, v in saved.items():
        st[k][...] = v
    bn = comp.boundary_node
    top = np.isclose(comp.node_X[bn, 1], 0.0)
    m = hertz_measure(-f_contact[bn[top], 1], comp.node_X[bn[top], 0], comp.boundary_length[top],
                      E, nu, R, P)
    res = {"element": element, "h": h, "dofs": 2 * comp.n_nodes}
    res.update({k: m[k] for k in ("a_ratio", "p_ratio", "force_ratio", "error")})
    res["wall_s"] = time.perf_counter() - t0
    return res
