"""Analytic verification cases of the FEM base, run by the explicit solver users run.

Used by tests/verification/test_fem_*.py and benchmarks/fem_work_precision.py.
"""

import time

import numpy as np

from hybrid.fem.component import FemComponent
from hybrid.fem.solve import relax

__all__ = ["flamant_stress", "flamant", "stress_error"]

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
    X = vb.global_coordinates().value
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
    body = {"name": "block", "group": "base", "model": "fem", "material": "co",
            "shape": {"kind": "rectangle", "bounds": list(bounds)}, "node_spacing": h,
            "element": element, "velocity": [0.0, 0.0], "options": {}}
    comp = FemComponent.build({"periodic_x": None, "gravity": [0.0, 0.0]}, {"co": COBALT},
                              [(0, body)], [], ".")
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
