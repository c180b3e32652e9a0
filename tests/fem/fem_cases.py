"""Small builders shared by the FEM tests (not a test module).

The bodies and loads are written as a case gives them; :func:`build` normalises them with
:func:`hybrid.load_case` and hands its tables to the component, as a scene does.
"""

import numpy as np

from hybrid.case import load_case
from hybrid.fem import FemComponent

COBALT = {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0, "damping": 0.0}


def body(bounds, h, element="P1", name="b", options=None, velocity=(0.0, 0.0), mesh=None):
    """A ``[[bodies]]`` table of an FEM body: a rectangle ``bounds`` or a mesh file."""
    shape = {"mesh": mesh} if mesh else {"rectangle": list(bounds)}
    return {"name": name, "group": "base", "model": "fem", "material": "co", **shape,
            "node_spacing": h, "element": element, "velocity": list(velocity),
            "options": dict(options or {})}


def load(k, edge, kind, value, name="b"):
    """``(k, table)``: the ``[[loads]]`` table number ``k`` of the case."""
    return (k, {"body": name, "edge": edge, kind: value})


def case(bodies, loads=(), material=None, periodic_x=None, gravity=(0.0, 0.0)):
    """The normalised case of these bodies and loads (one material ``co``)."""
    assert [k for k, _ in loads] == list(range(len(loads))), "loads numbered in order"
    run = {"duration": 1.0, "gravity": list(gravity)}
    if periodic_x is not None:
        run["periodic_x"] = periodic_x
    return load_case({"run": run, "materials": {"co": dict(material or COBALT)},
                      "bodies": list(bodies), "loads": [t for _, t in loads]})


def build(bodies, loads=(), material=None, periodic_x=None, gravity=(0.0, 0.0)):
    """The FEM component of these bodies and loads, built from the normalised case."""
    c = case(bodies, loads, material, periodic_x, gravity)
    return FemComponent.build(c.run, c.materials, list(enumerate(c.bodies)),
                              list(enumerate(c.loads)), c.base_dir)


def lame(E=2110.0, nu=0.3):
    return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))


def lowest_omega(comp):
    """Lowest non-zero angular frequency (1/µs) of the component (test helper, scipy)."""
    K = comp.K.toarray()
    m = np.repeat(comp.node_mass, 2)
    d = 1 / np.sqrt(m)
    ev = np.linalg.eigvalsh(d[:, None] * K * d[None, :])
    return float(np.sqrt(ev[ev > 1e-8 * ev[-1]][0]))


def step(comp, st, dt, t):
    """One velocity-Verlet step of a standalone component (no interface); returns t + dt."""
    comp.kick(st, 0.5 * dt, t)
    comp.drift(st, dt, t)
    t += dt
    comp.compute_forces(st, t)
    comp.kick(st, 0.5 * dt, t)
    return t


def kernel_run(steps=5):
    """A few explicit steps of small P1, P2, Q1 and neo-Hookean bodies with damping, gravity,
    a fixed edge, a velocity ramp and a pressure: every FEM kernel of a step runs.  Returns
    the arrays to compare (positions, velocities, forces, reactions, ledger, energies,
    nodal stresses).  Run in-process and under NUMBA_DISABLE_JIT=1 by test_fem_kernels.py."""
    nh = dict(COBALT, model="neo-hookean", damping=0.05)
    out = {}
    for element in ("P1", "P2", "Q1"):
        for mat in (dict(COBALT, damping=0.05), nh):
            loads = [load(0, "bottom", "fix", ["x", "y"]),
                     load(1, "top", "velocity_table", [[0.0, 0.0, -2.0], [0.01, 1.0, -2.0]]),
                     load(2, "left", "pressure", 50.0)]
            c = build([body([0, 0, 2, 1], 0.5, element)], loads, material=mat,
                      gravity=(0.0, -1e8))
            st = c.init_state()
            dt = 0.5 * 2 / np.sqrt(c.omega2_bulk())
            t = 0.0
            c.compute_forces(st, t)
            for _ in range(steps):
                t = step(c, st, dt, t)
            key = f"{element}_{mat['model']}"
            for name in ("node_x", "node_v", "node_f", "load_reaction", "work"):
                out[f"{key}_{name}"] = st[name].copy()
            out[f"{key}_energies"] = np.array(c.energies(st))
            out[f"{key}_stress"] = c.node_stress(st)
    return out
