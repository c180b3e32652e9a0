"""The grid of ``hybrid study stability``: the base case, the axes, the corners, the points.

A point is a dict of the six values the study varies, ``{"k0", "E", "v_t", "p_n", "h",
"rho_d"}``; :func:`point_case` writes them into the tables of the stability cell
(``cases/stability_cell.toml``, docs/studies/stability.md).  Light imports only.
"""

import copy
import math
import os

__all__ = ["CASE_PATH", "AXES", "BASE", "UNITS", "LABELS", "CORNERS", "read_base", "point_case",
           "grid_points", "point_label", "CZM_DELTA_FACTOR", "BISECTION_CORNERS"]

#: the shipped base scene
CASE_PATH = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "cases", "stability_cell.toml"))

#: the base point: the values of cases/stability_cell.toml
BASE = {"k0": 1e6, "E": 2110.0, "v_t": 50.0, "p_n": 3.4, "h": 0.2, "rho_d": 2700.0}

#: units of the point values (CSV headers, figure axes)
UNITS = {"k0": "MPa/um", "E": "MPa", "v_t": "m/s", "p_n": "MPa", "h": "um", "rho_d": "kg/m^3"}

#: words for the figure axes
LABELS = {"k0": "contact stiffness k0", "E": "Young's modulus E", "v_t": "sliding velocity v_t",
          "p_n": "normal pressure p_n", "h": "node spacing h", "rho_d": "debris density"}

#: the swept values of each axis (the others at BASE), full grid and --quick
AXES = {
    "full": {"k0": [1e5, 1e6, 1e7, 1e8], "E": [100.0, 460.0, 2110.0, 21100.0, 211000.0],
             "v_t": [0.5, 5.0, 50.0, 500.0], "p_n": [0.1, 1.0, 3.4, 10.0, 100.0],
             "h": [0.05, 0.1, 0.2, 0.5], "rho_d": [27.0, 2700.0]},
    "quick": {"k0": [1e5, 1e6, 1e8], "E": [100.0, 2110.0, 211000.0], "v_t": [0.5, 50.0, 500.0],
              "p_n": [0.1, 3.4, 100.0], "h": [0.1, 0.2, 0.5]},
}

#: points that combine extremes (the others at BASE)
CORNERS = {
    "full": {
        "stiff": {"k0": 1e8, "E": 211000.0},
        "stiff-fast": {"k0": 1e8, "E": 211000.0, "v_t": 500.0, "p_n": 100.0},
        "fine-fast": {"h": 0.05, "E": 211000.0, "v_t": 500.0, "p_n": 100.0},
        "soft-loaded": {"k0": 1e5, "E": 100.0, "v_t": 500.0, "p_n": 100.0},
        "bulk": {"k0": 1e5, "E": 211000.0},
        "light-fast": {"rho_d": 27.0, "v_t": 500.0, "E": 211000.0},
    },
    "quick": {"bulk": {"k0": 1e5, "E": 211000.0}},
}

#: the corners where the largest stable step is bisected: one per term that bounds the step
#: (bonds on the meshfree side, bulk waves, contacts on the rigid side)
BISECTION_CORNERS = {"full": ["stiff", "bulk", "light-fast"], "quick": ["bulk"]}

#: delta_res is kept at least this many times p_lim / k0 (the triangle's peak opening)
CZM_DELTA_FACTOR = 2.0


def read_base(path=None):
    """The tables of the base case (a TOML file, default `CASE_PATH`), as a dict."""
    import tomllib

    with open(path or CASE_PATH, "rb") as f:
        return tomllib.load(f)


def _workpiece_loads(tables):
    """(force_table load, damper load, velocity_table load) of the workpiece, by kind."""
    found = {}
    for load in tables.get("loads", []):
        if load.get("body") != "workpiece":
            continue
        for key in ("force_table", "damper", "velocity_table"):
            if key in load:
                found[key] = load
    missing = [k for k in ("force_table", "damper", "velocity_table") if k not in found]
    if missing:
        from ...errors import CaseError

        raise CaseError(f"the stability study needs a [[loads]] entry with {missing[0]} on the "
                        "body 'workpiece' (see cases/stability_cell.toml)", file="<stability base>",
                        table="loads", key=missing[0])
    return found["force_table"], found["damper"], found["velocity_table"]


def point_case(point, base=None, *, duration=None, dt=None, dt_estimate=None):
    """The case tables of one point.

    Parameters
    ----------
    point : dict
        Values of ``k0`` (MPa/µm: ``k0`` of every cohesive law and ``k_n`` of every
        Mohr-Coulomb law, ``k_t`` = ``k_n``), ``E`` (MPa, every non-rigid material),
        ``v_t`` (m/s, the last row of the workpiece's velocity table), ``p_n`` (MPa: the
        workpiece's force table ends at ``p_n * periodic_x``), ``h`` (µm, the node spacing of
        every body and generator), ``rho_d`` (kg/m^3, the debris' and workpiece's rigid
        material); a key left out keeps the base case's value.
    base : dict, optional
        Tables of the base case (default: :func:`read_base`).
    duration : float, optional
        µs, a shorter run (the output interval is scaled with it).
    dt : float, optional
        µs, a fixed step instead of ``"auto"``.
    dt_estimate : str, optional
        ``[run] dt_estimate`` (``"bounds"``, ``"lanczos"``); default: the base case's.

    Returns
    -------
    dict of case tables; ``delta_res`` of each cohesive law is raised to
    ``CZM_DELTA_FACTOR * p_lim / k0`` where the base value would make the triangle invalid.
    """
    t = copy.deepcopy(read_base() if base is None else base)
    run = t["run"]
    if duration is not None:
        frames = run["duration"] / run.get("output_interval", run["duration"] / 100)
        run["duration"] = float(duration)
        run["output_interval"] = float(duration) / max(round(frames), 1)
    if dt is not None:
        run["dt"] = float(dt)
    if dt_estimate is not None:
        run["dt_estimate"] = dt_estimate
    if "k0" in point:
        k0 = float(point["k0"])
        for c in t.get("contacts", []):
            if c["law"] == "mohr-coulomb":
                c["k_n"] = k0
                c.pop("k_t", None)
            else:
                c["k0"] = k0
                c["delta_res"] = max(float(c["delta_res"]), CZM_DELTA_FACTOR * float(c["p_lim"]) / k0)
    if "E" in point:
        for m in t["materials"].values():
            if m["model"] != "rigid":
                m["E"] = float(point["E"])
    if "h" in point:
        for b in t.get("bodies", []) + t.get("generators", []):
            b["node_spacing"] = float(point["h"])
    if "rho_d" in point:
        groups = {b["group"]: b for b in t.get("bodies", []) + t.get("generators", [])}
        for g in ("debris", "workpiece"):
            t["materials"][groups[g]["material"]]["density"] = float(point["rho_d"])
    force, damper, vel = _workpiece_loads(t)
    if "p_n" in point:
        f_end = float(point["p_n"]) * float(run["periodic_x"])
        force["force_table"][-1][2] = f_end
    if "v_t" in point:
        vel["velocity_table"][-1][1] = float(point["v_t"])
    return t


def _fmt(v):
    """A value for a file name: 1e+06 -> 1e6, 2110.0 -> 2110, 0.05 -> 0.05."""
    s = f"{v:.4g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")
    return s


def point_label(point):
    """File-safe name of a point from the values that differ from `BASE`, ``base`` if none."""
    diff = [f"{k}_{_fmt(point[k])}" for k in BASE if k in point and not math.isclose(point[k], BASE[k])]
    return "+".join(diff) if diff else "base"


def grid_points(design="full"):
    """The grid: one row per point, axis sweeps first then the corners.

    Returns
    -------
    list of dict: ``name`` (file-safe), ``role`` (``"base"``, ``"axis:<key>"``,
    ``"corner:<name>"``) and the six values (``BASE`` where not swept).  A point on several
    axes (the base point) appears once, with the first role.
    """
    rows, seen = [], {}
    base = dict(BASE)
    rows.append(dict(base, name="base", role="base"))
    seen["base"] = 0
    for key, values in AXES[design].items():
        for v in values:
            p = dict(base, **{key: float(v)})
            name = point_label(p)
            if name in seen:
                continue
            seen[name] = len(rows)
            rows.append(dict(p, name=name, role=f"axis:{key}"))
    for cname, over in CORNERS[design].items():
        p = dict(base, **over)
        name = f"corner-{cname}"
        rows.append(dict(p, name=name, role=f"corner:{cname}"))
    return rows
