"""Small builders shared by the meshfree tests (not a test module): one-call grains and a
standalone Verlet loop of one component without an interface.

Also used by benchmarks/bench_meshfree.py and benchmarks/meshfree_work_precision.py. A scene
steps with `hybrid.integrate.step`; these only serve tests of the component alone. The grains
are written as a case gives them and normalised by :func:`hybrid.load_case`, whose tables the
component is built from, as a scene does.
"""

from hybrid.case import load_case
from hybrid.meshfree.component import MeshfreeComponent

__all__ = ["grains", "verlet", "case_shape"]


def case_shape(shape):
    """The ``[[bodies]]`` keys of a normalised shape (``{"kind": "rectangle", "bounds": ...}``,
    polygon ``vertices``, disc ``center, radius, sides``)."""
    kind = shape["kind"]
    if kind == "rectangle":
        return {"rectangle": list(shape["bounds"])}
    if kind == "polygon":
        return {"polygon": [list(v) for v in shape["vertices"]]}
    return {"disc": {k: shape[k] for k in ("center", "radius", "sides") if k in shape}}


def grains(shapes, node_spacing, model="neo-hookean", E=2110.0, nu=0.3, density=8900.0, damping=0.0,
           options=None, velocity=(0.0, 0.0), periodic_x=None, gravity=(0.0, 0.0), loads=(), threads=1):
    """A component holding one grain per shape, all of one material.

    Parameters
    ----------
    shapes : dict or list of dict
        Normalised shapes (``{"kind": "rectangle", "bounds": [...]}`` etc.).
    node_spacing : float, µm
    model, E (MPa), nu, density (kg/m^3), damping (1/µs) : material
    options : dict, optional
        Meshfree options of every body, as a case gives them.
    loads : sequence of dict
        ``[[loads]]`` tables as a case gives them; ``"body"`` names are ``"g0"``, ``"g1"``, ...
    threads : int
        Above 1 (with more than one grain): the threaded kernels.
    """
    if isinstance(shapes, dict):
        shapes = [shapes]
    bodies = [{"name": f"g{k}", "group": "grains", "model": "meshfree", "material": "m",
               **case_shape(s), "node_spacing": node_spacing, "velocity": list(velocity),
               "options": dict(options or {})}
              for k, s in enumerate(shapes)]
    run = {"duration": 1.0, "gravity": list(gravity)}
    if periodic_x is not None:
        run["periodic_x"] = periodic_x
    case = load_case({"run": run, "materials": {"m": {"model": model, "E": E, "nu": nu,
                                                      "density": density, "damping": damping}},
                      "bodies": bodies, "loads": list(loads)})
    return MeshfreeComponent.build(case.run, case.materials, list(enumerate(case.bodies)),
                                   list(enumerate(case.loads)), case.base_dir, threads=threads)


def verlet(comp, st, dt, n_steps, t0=0.0, every=0, callback=None):
    """Velocity Verlet (kick-drift-kick), the lead integrator's scheme, without contacts.

    Parameters
    ----------
    comp : MeshfreeComponent
    st : dict
        State, advanced in place.
    dt : float, µs
    n_steps : int
    every : int
        Call ``callback(step, t, st)`` every this many steps (0: never).

    Returns
    -------
    float
        The final time, µs.
    """
    t = t0
    comp.compute_forces(st, t)
    for k in range(n_steps):
        comp.kick(st, 0.5 * dt, t + 0.5 * dt)
        comp.drift(st, dt, t)
        t += dt
        comp.compute_forces(st, t)
        comp.kick(st, 0.5 * dt, t)
        if every and callback is not None and (k + 1) % every == 0:
            callback(k + 1, t, st)
    return t
