"""Small builders shared by the FEM tests (not a test module)."""

import numpy as np

from hybrid.fem import FemComponent

COBALT = {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0, "damping": 0.0}


def body(bounds, h, element="P1", name="b", options=None, velocity=(0.0, 0.0), mesh=None):
    shape = {"kind": "mesh", "path": mesh} if mesh else {"kind": "rectangle", "bounds": list(bounds)}
    return {"name": name, "group": "base", "model": "fem", "material": "co", "shape": shape,
            "node_spacing": h, "element": element, "velocity": list(velocity),
            "options": dict(options or {})}


def load(k, edge, kind, value, name="b"):
    return (k, {"index": k, "body": name, "edge": edge, "kind": kind, "value": value})


def build(bodies, loads=(), material=None, periodic_x=None, gravity=(0.0, 0.0)):
    mats = {"co": dict(material or COBALT)}
    return FemComponent.build({"periodic_x": periodic_x, "gravity": list(gravity)}, mats,
                              list(enumerate(bodies)), list(loads), ".")


def lame(E=2110.0, nu=0.3):
    return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))


def lowest_omega(comp):
    """Lowest non-zero angular frequency (1/µs) of the component (test helper, scipy)."""
    K = comp.K.toarray()
    m = np.repeat(comp.node_mass, 2)
    d = 1 / np.sqrt(m)
    ev = np.linalg.eigvalsh(d[:, None] * K * d[None, :])
    return float(np.sqrt(ev[ev > 1e-8 * ev[-1]][0]))
