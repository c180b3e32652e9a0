"""Analytic verification cases of the meshfree grains, run through the scene users run.

Used by tests/verification/test_meshfree_hertz.py and benchmarks/meshfree_work_precision.py.
"""

import time

import numpy as np

from hybrid.verify.hertz import hertz_measure

__all__ = ["hertz_case", "contact_measure", "hertz"]


def hertz_case(h, E=2110.0, nu=0.3, R=10.0, a_target=1.0, width=16.0, depth=8.0, sides=2000,
               k_n=1e5, duration=0.25, damping=120.0, options=None):
    """Case dict: a rigid ``sides``-gon cylinder pressed on a meshfree block (Hertz 2D).

    The load P (N/m) is chosen so that the Hertz half-width is ``a_target`` (µm):
    ``P = pi E* a^2 / (4 R)``.  The block ``[-width/2, width/2] x [-depth, 0]`` (linear
    elastic, bottom fixed) and the cylinder (x and rotation held, y free under the force,
    frictionless Mohr-Coulomb contact) are brought to rest by mass-proportional damping
    (dynamic relaxation): ``damping`` 1/µs, about twice the block's lowest angular frequency.
    The block's perimeter is smaller than the cylinder's, so its boundary points are the
    node side of the contact pairs: each is pressed on facets much shorter than the node
    spacing and carries the pressure at its own position.
    """
    if 2.0 * (width + depth) >= 2.0 * np.pi * R:
        raise ValueError("the block must have the smaller perimeter (its points are then the node side)")
    Es = E / (1.0 - nu * nu)
    P = np.pi * Es * a_target**2 / (4.0 * R)
    return {
        "run": {"duration": duration, "dt": "auto", "dt_safety": 0.5, "output_interval": duration},
        "materials": {
            "co": {"model": "linear-elastic", "E": E, "nu": nu, "density": 8900.0, "damping": damping},
            "tool": {"model": "rigid", "density": 890.0, "damping": 100.0}},
        "bodies": [
            {"name": "block", "group": "base", "model": "meshfree", "material": "co",
             "rectangle": [-0.5 * width, -depth, 0.5 * width, 0.0], "node_spacing": h,
             "options": dict(options or {})},
            {"name": "cyl", "group": "tool", "model": "rigid", "material": "tool",
             "disc": {"center": [0.0, R + 1e-4], "radius": R, "sides": sides}, "node_spacing": 0.05}],
        "loads": [{"body": "block", "edge": "bottom", "fix": ["x", "y"]},
                  {"body": "cyl", "velocity": [0.0, "free"]},
                  {"body": "cyl", "force": [0.0, -P]}],
        "contacts": [{"between": ["tool", "base"], "law": "mohr-coulomb", "k_n": k_n, "mu": 0.0}],
    }


def contact_measure(scene, E=2110.0, nu=0.3, R=10.0, P=None):
    """Half-width and peak pressure of the contact from the interface's per-group forces.

    The normal force of each contact group ``grp_fn`` (N/m) acts at its boundary point
    ``x[grp_pt]``, x measured from the cylinder's axis, with the tributary length ``grp_len``
    (projected on the facet); :func:`hybrid.verify.hertz.hertz_measure` compares them with
    Hertz.

    Returns
    -------
    dict: :func:`hybrid.verify.hertz.hertz_measure`.
    """
    si = scene.state.iface
    mf = scene.model.component("meshfree")
    lo = mf.point_offset
    if not np.all((si["grp_pt"] >= lo) & (si["grp_pt"] < lo + mf.n_boundary)):
        raise ValueError("the block's boundary points must be the node side of the contact")
    fn = si["grp_fn"]
    on = fn > 0
    x = si["x"][si["grp_pt"][on], 0]
    rigid = scene.model.component("rigid")
    xc = scene.state.comp[scene.model.components.index(rigid)]["q"][0, 0]
    return hertz_measure(fn[on], x - xc, si["grp_len"][on], E, nu, R, P)


def hertz(h, **kw):
    """Run :func:`hertz_case` through ``hybrid.build_scene`` and measure it.

    Returns
    -------
    dict: :func:`contact_measure` plus ``h, nodes, steps, wall_s`` (set-up + run).
    """
    import hybrid

    t0 = time.perf_counter()
    case = hertz_case(h, **kw)
    scene = hybrid.build_scene(case)
    duration = case["run"]["duration"]
    while scene.state.t < duration:
        scene.step()
    mat = case["materials"]["co"]
    R = case["bodies"][1]["disc"]["radius"]
    P = -case["loads"][2]["force"][1]
    res = contact_measure(scene, mat["E"], mat["nu"], R, P)
    res.update({"h": h, "nodes": scene.model.component("meshfree").n_nodes, "steps": scene.state.step,
                "wall_s": time.perf_counter() - t0})
    return res
