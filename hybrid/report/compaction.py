"""The state of a wear cell when sliding starts: is the compacted layer at rest?

The compaction of a wear case (docs/physics.md section 8) ends when the workpiece's sliding
velocity starts to ramp up; the layer should then be jammed and at rest.  This reads, at
the last frame before that time, the workpiece's normal speed, the kinetic energy of the
rigid bodies of the debris group against the external work done so far, and the damage
and wear levels, all from the result file (its case text, rigid body geometry and frames).
"""

import tomllib

import numpy as np

from ..geometry import polygon_mass_properties
from ..units import density_to_internal

__all__ = ["sliding_start", "compaction_check"]


def sliding_start(case, body=None):
    """(workpiece body, time µs at which its imposed x velocity starts to rise) or None.

    ``body`` given (the workpiece ``hybrid.scaling.find_workpiece`` chose when the run was
    set up, in ``/scaling``): that body's loads only.  Otherwise the first body whose
    ``velocity`` or ``velocity_table`` load imposes a non-zero x component, the same rule
    for a file without ``/scaling``.  With a constant ``velocity`` sliding starts at t = 0.
    """
    for ld in case.get("loads", []):
        if body is not None and ld["body"] != body:
            continue
        if "velocity" in ld and not isinstance(ld["velocity"][0], str) and ld["velocity"][0] != 0:
            return ld["body"], 0.0
        rows = ld.get("velocity_table")
        if rows and not isinstance(rows[0][1], str) and any(r[1] != 0 for r in rows):
            t0 = 0.0
            for r in rows:
                if r[1] != 0:
                    break
                t0 = float(r[0])
            return ld["body"], t0
    return None


def compaction_check(res):
    """dict of the state at the last frame at or before the start of sliding, or None.

    The workpiece and the debris group are those the run's scaling numbers used
    (``/scaling`` attributes, ``hybrid.scaling``); a file without them takes the first
    sliding body and the group "debris".

    Keys: ``t_us`` (the frame's time), ``sliding_starts_us``, ``workpiece_normal_speed``
    (m/s), ``debris_kinetic_energy`` and ``external_work`` (µJ/m), ``ke_over_work``,
    ``h_d``, ``h_w`` (µm, when the file has /wear).
    """
    f = res.f
    case = tomllib.loads(str(f.attrs["case"]))
    sc = dict(f["scaling"].attrs) if "scaling" in f else {}
    debris_group = str(sc.get("debris_group", "debris"))
    found = sliding_start(case, sc.get("workpiece"))
    if found is None or f"bodies/{found[0]}/velocity" not in f:
        return None
    wp, t_s = found
    t = res.time
    k = int(np.searchsorted(t, t_s + 1e-9 * max(1.0, t_s), side="right")) - 1
    if k < 0:
        return None
    mats = case.get("materials", {})
    dens = {}
    for b in case.get("bodies", []):
        dens[b["name"]] = mats.get(b["material"], {}).get("density")
    for g in case.get("generators", []):
        dens[("group", g["group"])] = mats.get(g.get("material"), {}).get("density")
    ke = 0.0
    for name in f.get("bodies", {}):
        g = f[f"bodies/{name}"]
        if "vertices" not in g or g["vertices"].attrs.get("group") != debris_group:
            continue
        rho = dens.get(name, dens.get(("group", debris_group)))
        if rho is None:
            continue
        area, _, j = polygon_mass_properties(np.asarray(g["vertices"][:], float))
        m = density_to_internal(rho) * area
        v = g["velocity"][k]
        w = g["angular_velocity"][k]
        ke += 0.5 * m * float(v @ v) + 0.5 * density_to_internal(rho) * j * float(w * w)
    work = float(f["energy/external_work"][k])
    out = {"t_us": float(t[k]), "sliding_starts_us": t_s,
           "workpiece_normal_speed": float(abs(f[f"bodies/{wp}/velocity"][k, 1])),
           "debris_kinetic_energy": ke, "external_work": work,
           "ke_over_work": ke / work if work > 0 else float("nan")}
    if "wear/h_d" in f:
        out["h_d"] = float(f["wear/h_d"][k])
        out["h_w"] = float(f["wear/h_w"][k])
    return out
