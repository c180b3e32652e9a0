"""Builder: a validated case becomes a frozen Model and an initial State.

Only what the case declares is built: a component kind without bodies is never imported
(a rigid-only case imports neither scikit-fem nor the meshfree code), an interface without
contact laws allocates no candidate lists.
"""

import importlib

import numpy as np

from .errors import CaseError
from .integrate import critical_dt, initialise, step
from .interface import Interface
from .kernels.overlap import point_overlaps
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

    def __init__(self, model, state, runner=None):
        self.model = model
        self.state = state
        #: the runner's position when restored from a checkpoint (``hybrid.io.checkpoint``)
        self.runner = runner or {}

    def critical_dt(self):
        """Current critical-step estimate (µs) from every component and contact law."""
        return critical_dt(self.model, self.state)

    def step(self, n=1, dt=None, profile=None):
        """Advance ``n`` steps (of ``dt`` µs, or the scene's own step); ``profile``: a
        ``hybrid.integrate.Profile`` to time them."""
        for _ in range(n):
            step(self.model, self.state, dt, profile)


def _all_bodies(case):
    """The case's bodies and the generated ones, pre-packed when the case says so; and what
    the pre-packing did (None without ``[prepack]``)."""
    bodies = list(case.bodies)
    if case.generators:
        from .generate import expand

        rng = np.random.default_rng(case.run["seed"])
        for i, gen in enumerate(case.generators):
            # the user's table of a generated body, for the messages of the components
            bodies.extend(dict(b, table=f"generators[{i}] (body {b['name']!r})") for b in expand(gen, case.run, rng))
    if case.prepack is None:
        return bodies, None
    from .generate.prepack import PrepackError, prepack

    try:
        return prepack(bodies, case.prepack, case.run["periodic_x"])
    except PrepackError as e:
        raise CaseError(str(e), file=case.path, table="prepack", key="group",
                        value=case.prepack["group"]) from None


def build_scene(case, extra_components=()):
    """Build the scene of a validated case.

    Parameters
    ----------
    case : hybrid.case.Case
    extra_components : sequence of callables ``make(first_body, point_offset, threads)``
        returning a built Component whose bodies are numbered from ``first_body`` and whose
        boundary points start at ``point_offset`` (tests plug stand-ins here)

    Returns
    -------
    Scene
    """
    bodies, packed = _all_bodies(case)
    names = [b["name"] for b in bodies]  # distinct: load_case refuses what could repeat one
    group_names = sorted({b["group"] for b in bodies} | set(case.groups()))
    gid = {g: k for k, g in enumerate(group_names)}
    by_model = {}
    for gi, b in enumerate(bodies):
        by_model.setdefault(b["model"], []).append((gi, b))
    name_model = {b["name"]: b["model"] for b in bodies}
    loads_by_model = {}
    for li, ld in enumerate(case.loads):
        loads_by_model.setdefault(name_model[ld["body"]], []).append((li, ld))

    threads = _use_threads(case.run["threads"])
    components = []
    body_component = [0] * len(bodies)
    n_points = 0
    for model_name in ("rigid", "fem", "meshfree"):
        if model_name not in by_model:
            continue
        mod, cls = COMPONENTS[model_name].split(":")
        Comp = getattr(importlib.import_module(mod), cls)
        try:
            comp = Comp.build(case.run, case.materials, by_model[model_name],
                              loads_by_model.get(model_name, []), case.base_dir,
                              threads=threads, point_offset=n_points)
        except CaseError as e:
            raise e.with_file(case.path) from None
        for gi, _ in by_model[model_name]:
            body_component[gi] = len(components)
        components.append(comp)
        n_points += comp.n_boundary
    n_bodies = len(bodies)
    body_group = [gid[b["group"]] for b in bodies]
    for make in extra_components:
        comp = make(n_bodies, n_points, threads)
        n_bodies += comp.n_bodies
        n_points += comp.n_boundary
        names.extend(comp.body_names)
        body_group.extend(gid.get(g, 0) for g in comp.body_groups)
        body_component.extend([len(components)] * comp.n_bodies)
        components.append(comp)
    body_group = np.asarray(body_group, np.int64)

    comp_states = [c.init_state() for c in components]
    iface = Interface(components, comp_states, body_group, group_names, case.contacts,
                      case.run["periodic_x"], threads=threads, motion_frame=case.run["motion_frame"])
    load_slots = [None] * len(case.loads)
    for ci, comp in enumerate(components):
        for row, ld in enumerate(comp.loads):
            load_slots[ld["index"]] = (ci, row)

    dt = case.run["dt"]
    model = Model(case=case, components=tuple(components), interface=iface, bodies=tuple(bodies),
                  body_names=tuple(names), body_component=tuple(body_component),
                  group_names=tuple(group_names), load_slots=tuple(load_slots),
                  omega2_bulk=tuple(c.omega2_bulk() for c in components), threads=threads,
                  dt_mode="auto" if dt == "auto" else "fixed",
                  dt_fixed=0.0 if dt == "auto" else float(dt),
                  dt_safety=float(case.run["dt_safety"]), dt_estimate=case.run["dt_estimate"],
                  bond_mass_scaling=float(case.run["bond_mass_scaling"]),
                  # a fixed step is never estimated again: its estimates keep every candidate
                  dt_contact_reach=None if case.run["dt_contact_reach"] == "candidates" or dt != "auto"
                  else float(case.run["dt_contact_reach"]),
                  prepack=packed)
    state = State()
    state.comp = comp_states
    state.iface = iface.init_state(state.comp)
    _check_overlap(model, state)
    initialise(model, state)
    return Scene(model, state)


def _use_threads(threads):
    """``[run] threads``: numba's thread count (at most NUMBA_NUM_THREADS), given to the
    components' construction (above 1 the meshfree bodies-in-parallel kernels: the serial
    kernel's bits whatever the count).  The count is numba's, for the whole process: the
    latest scene built sets it."""
    import numba

    n = max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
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
