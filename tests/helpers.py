"""Small builders of case dicts shared by the tests."""

import copy

import numpy as np


def rigid_case(bodies, contacts, duration=1e-3, dt="auto", dt_safety=0.1, output_interval=None,
               periodic_x=None, loads=(), density=2700.0, gravity=(0.0, 0.0), output=None):
    run = {"duration": duration, "dt": dt, "dt_safety": dt_safety}
    if output_interval is not None:
        run["output_interval"] = output_interval
    if periodic_x is not None:
        run["periodic_x"] = periodic_x
    if gravity != (0.0, 0.0):
        run["gravity"] = list(gravity)
    case = {
        "run": run,
        "materials": {"rock": {"model": "rigid", "density": density}},
        "bodies": [dict({"model": "rigid", "material": "rock"}, **b) for b in bodies],
        "contacts": list(contacts),
    }
    if loads:
        case["loads"] = list(loads)
    if output:
        case["output"] = output
    return copy.deepcopy(case)


def mc(a, b, k_n=1e6, mu=0.3, **kw):
    return dict({"between": [a, b], "law": "mohr-coulomb", "k_n": k_n, "mu": mu}, **kw)


def crossing_time(t, y, level):
    """Times where y crosses level, linearly interpolated (first axis)."""
    s = np.sign(y - level)
    k = np.flatnonzero(s[1:] != s[:-1])
    return t[k] + (level - y[k]) * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
