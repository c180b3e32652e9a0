"""Analytic impact problems of the rigid DEM, as functions a test or a study can call.

Each returns the measured quantities, the analytic ones and the wall time, so that the same
driver serves the verification tests and the error-against-run-time study.
"""

import time

import numpy as np

__all__ = ["flat_impact", "oblique_impact", "crossing_time"]


def crossing_time(t, y, level):
    """Times where ``y`` crosses ``level``, linearly interpolated."""
    t = np.asarray(t)
    y = np.asarray(y)
    s = np.sign(y - level)
    k = np.flatnonzero(s[1:] != s[:-1])
    return t[k] + (level - y[k]) * (t[k + 1] - t[k]) / (y[k + 1] - y[k])


def _rigid(bodies, contacts, rho, dt_safety, period=None):
    run = {"duration": 1.0, "dt_safety": dt_safety}
    if period:
        run["periodic_x"] = period
    return {"run": run, "materials": {"rock": {"model": "rigid", "density": rho}},
            "bodies": [dict({"model": "rigid", "material": "rock"}, **b) for b in bodies],
            "contacts": contacts}


def flat_impact(a=10.0, rho=2700.0, k_n=1e6, v0=1.0, dt_safety=0.05, spacing=None, x0=0.0, period=None):
    """A square of side ``a`` falls flat on a fixed wall at ``v0`` (elastic contact).

    Returns
    -------
    dict: duration, duration_exact (pi sqrt(m / (k_n a))), rebound, v0, ke_drift, wall_s, steps
    """
    import hybrid
    from hybrid.integrate import energies

    spacing = spacing or a / 10
    m = rho * 1e-6 * a * a
    t_c = np.pi * np.sqrt(m / (k_n * a))
    gap0 = min(0.05 * spacing, 0.5 * v0 * t_c)
    wall_x = (x0 - a, x0 + 2 * a) if period is None else (0.0, period)
    case = _rigid([
        {"name": "wall", "group": "wall", "rectangle": [wall_x[0], -a / 2, wall_x[1], 0.0],
         "node_spacing": spacing, "fixed": True},
        {"name": "block", "group": "debris", "rectangle": [x0, gap0, x0 + a, gap0 + a],
         "node_spacing": spacing, "velocity": [0.0, -v0]}],
        [{"between": ["debris", "wall"], "law": "mohr-coulomb", "k_n": k_n, "mu": 0.3}], rho, dt_safety, period)
    w0 = time.perf_counter()
    sc = hybrid.build_scene(case)
    s = sc.state
    e0 = energies(sc.model, s)["kinetic"]
    ts, ys = [0.0], [s.comp[0]["q"][1, 1] - a / 2]
    while True:
        sc.step()
        ts.append(s.t)
        ys.append(s.comp[0]["q"][1, 1] - a / 2)
        if ys[-1] > gap0 and s.comp[0]["u"][1, 1] > 0:
            break
        if s.step > 10_000_000:
            raise RuntimeError("no rebound")
    wall = time.perf_counter() - w0
    cross = crossing_time(ts, ys, 0.0)
    e = energies(sc.model, s)
    return {"duration": cross[1] - cross[0], "duration_exact": t_c, "rebound": s.comp[0]["u"][1, 1],
            "v0": v0, "ke_drift": abs(e["kinetic"] - e0) / e0, "ledger_error": abs(e["error"]),
            "mass": m, "wall_s": wall, "steps": s.step}


def oblique_impact(theta_deg, mu, x0=50.0, period=None, v=1.0, radius=5.0, spacing=0.1, dt_safety=0.05,
                   k_n=1e6, rho=2700.0):
    """A 64-gon disc hits a fixed wall at incidence ``theta_deg`` from the normal (elastic).

    In gross sliding (tan theta >= 3 mu (1 + e)) the tangential restitution is
    1 - mu (1 + e) / tan theta and the rebound spin 2 mu (1 + e) v_n / R (Chung & Ooi 2011,
    test 4, in 2D).

    Returns
    -------
    dict: vn, vt, u (rebound vx, vy, omega), e, et, spin, et_exact, spin_exact, wall_s, steps
    """
    import hybrid

    th = np.radians(theta_deg)
    vn, vt = v * np.cos(th), v * np.sin(th)
    gap0 = 0.02
    wall = [0.0, -2.0, period, 0.0] if period else [x0 - 30.0, -2.0, x0 + 30.0, 0.0]
    case = _rigid([
        {"name": "wall", "group": "wall", "rectangle": wall, "node_spacing": spacing, "fixed": True},
        {"name": "disc", "group": "debris", "disc": {"center": [x0, radius + gap0], "radius": radius, "sides": 64},
         "node_spacing": spacing, "velocity": [vt, -vn]}],
        [{"between": ["debris", "wall"], "law": "mohr-coulomb", "k_n": k_n, "mu": mu}], rho, dt_safety, period)
    w0 = time.perf_counter()
    sc = hybrid.build_scene(case)
    s = sc.state
    r_face = radius * np.cos(np.pi / 64)
    while True:
        sc.step()
        if s.comp[0]["q"][1, 1] > r_face + gap0 and s.comp[0]["u"][1, 1] > 0:
            break
        if s.step > 10_000_000:
            raise RuntimeError("no rebound")
    wall_s = time.perf_counter() - w0
    u = s.comp[0]["u"][1].copy()
    e = u[1] / vn
    mass, inertia = sc.model.component("rigid").mass[1, [0, 2]]
    out = {"vn": vn, "vt": vt, "u": u, "e": e, "et": u[0] / vt, "spin": -u[2],
           "et_exact": 1 - mu * (1 + e) / np.tan(th), "spin_exact": 2 * mu * (1 + e) * vn / radius,
           # the same for the 64-gon itself: a vertex touches (lever arm R), I of the polygon
           "spin_exact_polygon": mu * (1 + e) * vn * mass * radius / inertia,
           "gross_sliding": bool(np.tan(th) >= 3 * mu * (1 + e)), "radius": radius,
           "wall_s": wall_s, "steps": s.step}
    return out
