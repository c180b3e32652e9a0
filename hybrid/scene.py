"""Builder: a validated case becomes a frozen Model and an initial State.

Only what the case declares is built: a component kind without bodies is never imported
(a rigid-only case imports neither scikit-fem nor the meshfree code), an interface without
contact laws allocates no candidate lists.
"""

import importlib

import numpy as np

from .errors import CaseError
from .interface import Interface
from .model import Model
from .state import State

__all__ = ["build_scene", "Scene", "COMPONENTS"]

#: model name -> "module:class", imported only when a body of that model exists
COMPONENTS = {
    "rigid": "hybrid.rigid:RigidComponent",
    "fem": "hybrid.fem:FemComponent",
    "meshfree": "hybrid.meshfree:MeshfreeComponent",
}


class Scene:
    """A model and its state, with the step loop helpers of ``hybrid.integrate``."""

    def __init__(self, model, state):
        self.model = model
        self.state = state

    def critical_dt(self):
        """Current critical-step estimate (µs) from every component and contact law."""
        from .integrate import critical_dt

        return critical_dt(self.model, self.state)

    def step(self, n=1, dt=None):
        """Advance ``n`` steps (of ``dt`` µs, or the scene's own step)."""
        from .integrate import step

        for _ in range(n):
            step(self.model, self.state, dt)


def _all_bodies(case):
    bodies = list(case.bodies)
    if case.generators:
        from .generate import expand

        rng = np.random.default_rng(case.run.get("seed", 0))
        for gen in case.generators:
            bodies.extend(expand(gen, case.run, rng))
    return bodies


def build_scene(case, extra_components=()):
    """Build the scene of a validated case.

    Parameters
    ----------
    case : hybrid.case.Case
    extra_components : sequence of Component, already built (tests plug stand-ins here)

    Returns
    -------
    Scene
    """
    bodies = _all_bodies(case)
    names = [b["name"] for b in bodies]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})[0]
        raise CaseError("duplicate body name (generated names are <group>_<number>)",
                        file=case.path, table="bodies", key="name", value=dup)
    group_names = sorted({b["group"] for b in bodies} | set(case.groups()))
    gid = {g: k for k, g in enumerate(group_names)}
    by_model = {}
    for gi, b in enumerate(bodies):
        by_model.setdefault(b["model"], []).append((gi, b))
    name_model = {b["name"]: b["model"] for b in bodies}
    loads_by_model = {}
    for li, ld in enumerate(case.loads):
        loads_by_model.setdefault(name_model[ld["body"]], []).append((li, ld))

    components = []
    body_component = [0] * len(bodies)
    for model_name in ("rigid", "fem", "meshfree"):
        if model_name not in by_model:
            continue
        mod, cls = COMPONENTS[model_name].split(":")
        Comp = getattr(importlib.import_module(mod), cls)
        try:
            comp = Comp.build(case.run, case.materials, by_model[model_name],
                              loads_by_model.get(model_name, []), case.base_dir)
        except CaseError as e:
            raise e.with_file(case.path) from None
        for gi, _ in by_model[model_name]:
            body_component[gi] = len(components)
        components.append(comp)
    n_bodies = len(bodies)
    for comp in extra_components:
        comp.body_index = comp.body_index + n_bodies
        comp.boundary_body = comp.boundary_body + n_bodies
        n_bodies += comp.n_bodies
        names.extend(getattr(comp, "names", [f"extra_{k}" for k in range(comp.n_bodies)]))
        body_component.extend([len(components)] * comp.n_bodies)
        components.append(comp)
    body_group = np.zeros(n_bodies, np.int64)
    for gi, b in enumerate(bodies):
        body_group[gi] = gid[b["group"]]
    for comp in extra_components:
        body_group[comp.body_index] = gid.get(getattr(comp, "group", ""), 0)

    threads = _use_threads(case.run.get("threads", 1), components)
    iface = Interface(components, body_group, group_names, case.contacts, case.run.get("periodic_x"),
                      threads=threads)
    load_slots = [None] * len(case.loads)
    for ci, comp in enumerate(components):
        for row, ld in enumerate(getattr(comp, "loads", [])):
            load_slots[ld["index"]] = (ci, row)

    dt = case.run.get("dt", "auto")
    model = Model(case=case, components=components, interface=iface, body_names=names,
                  body_component=body_component, group_names=group_names, load_slots=load_slots,
                  dt_mode="auto" if dt == "auto" else "fixed",
                  dt_fixed=0.0 if dt == "auto" else float(dt),
                  dt_safety=float(case.run.get("dt_safety", 0.5)))
    model.extras["bodies"] = bodies
    state = State()
    state.comp = [c.init_state() for c in components]
    state.iface = iface.init_state(state.comp)
    _check_overlap(model, state)
    from .integrate import initialise

    initialise(model, state)
    return Scene(model, state)


def _use_threads(threads, components):
    """``[run] threads``: numba's thread count (at most NUMBA_NUM_THREADS) and the threaded
    meshfree force kernel (bodies in parallel: the serial kernel's bits whatever the count).
    The count is numba's, for the whole process: the latest scene built sets it."""
    import numba

    n = max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    for comp in components:
        if comp.kind == "meshfree":
            comp.set_parallel(n > 1)
    return n


def _check_overlap(model, state):
    """Refuse bodies that interpenetrate at t = 0 (pairs of groups that interact).

    Every boundary point is tested against every other body its group interacts with (any
    law, bonded pairs included), however deep it lies (``hybrid.kernels.overlap``); a point
    deeper than 1 % of the contact skin is an overlap, a shallower one a preload
    (docs/physics.md, "Overlap at t = 0").
    """
    iface = model.interface
    if not iface.active or len(iface.seg) == 0:
        return
    from .kernels.overlap import point_overlaps

    x = state.iface["x"]
    other = np.empty(len(x), np.int64)
    depth = np.empty(len(x))
    point_overlaps(x, iface.seg, iface.pt_body, iface.body_group, iface.pair_law, iface.period, other, depth)
    tol = 0.01 * iface.skin  # deeper than 1 % of the skin: a real overlap, not a preload
    k = int(np.argmax(depth))
    if depth[k] > tol:
        body = iface.pt_body[k]
        a = model.body_names[body]
        b = model.body_names[other[k]]
        node = int(np.count_nonzero(iface.pt_body[:k] == body))
        raise CaseError(f"bodies {a!r} and {b!r} overlap at t = 0 by {depth[k]:.3g} um (node {node} of {a!r}, "
                        f"at ({x[k, 0]:.6g}, {x[k, 1]:.6g}), is inside {b!r})",
                        file=model.case.path, table="bodies", key="name", value=a)
