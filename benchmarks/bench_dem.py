"""Throughput of the rigid polygon DEM on dense periodic packings, and pymunk on the same N.

Prints body-steps/s, contact node checks/s (candidate point-segment pairs evaluated per
second) and the slope of log(step time) against log(N).  Usage:

    python benchmarks/bench_dem.py [--sizes 100 1000 10000] [--steps 200]
"""

import argparse
import time

import numpy as np

import hybrid
from hybrid.integrate import step


def packing_case(n, radius=1.0, spacing_frac=0.25, sides=8):
    """~n octagons on a square lattice, faces touching, periodic in x, floor and pressed lid."""
    nx = int(np.ceil(np.sqrt(n)))
    ny = int(np.ceil(n / nx))
    apothem = radius * np.cos(np.pi / sides)
    pitch = 2 * apothem
    L = nx * pitch
    rng = np.random.default_rng(0)
    bodies = [
        {"name": "floor", "group": "wall", "model": "rigid", "material": "rock",
         "rectangle": [0.0, -1.0, L, 0.0], "node_spacing": radius * spacing_frac, "fixed": True},
        {"name": "lid", "group": "wall", "model": "rigid", "material": "rock",
         "rectangle": [0.0, ny * pitch, L, ny * pitch + 1.0], "node_spacing": radius * spacing_frac},
    ]
    k = 0
    for j in range(ny):
        for i in range(nx):
            if k >= n:
                break
            bodies.append({"name": f"p{k}", "group": "debris", "model": "rigid", "material": "rock",
                           "disc": {"center": [(i + 0.5) * pitch, (j + 0.5) * pitch], "radius": radius, "sides": sides},
                           "node_spacing": radius * spacing_frac,
                           "velocity": list(rng.normal(scale=0.05, size=2)), "angular_velocity": 0.0})
            k += 1
    # rotate the octagons so that flats face the neighbours: shift phase by pi/8
    for b in bodies[2:]:
        c = np.array(b["disc"]["center"])
        a = 2 * np.pi * (np.arange(sides) + 0.5) / sides
        b.pop("disc")
        b["polygon"] = (c + radius * np.column_stack([np.cos(a), np.sin(a)])).tolist()
    return {
        "run": {"duration": 1.0, "dt_safety": 0.5, "periodic_x": L},
        "materials": {"rock": {"model": "rigid", "density": 2700.0}},
        "bodies": bodies,
        "loads": [{"body": "lid", "velocity": [0.0, "free"]}, {"body": "lid", "force": [0.0, -3.4 * L]}],
        "contacts": [{"between": ["debris", "debris"], "law": "mohr-coulomb", "k_n": 1e6, "mu": 0.3},
                     {"between": ["debris", "wall"], "law": "mohr-coulomb", "k_n": 1e6, "mu": 0.3}],
    }


def bench_hybrid(n, steps):
    sc = hybrid.build_scene(packing_case(n))
    m, s = sc.model, sc.state
    for _ in range(20):  # warm-up (and JIT on the first size)
        step(m, s)
    best = np.inf
    for _ in range(3):  # the best of three blocks: small sizes are noisy on a shared machine
        t0 = time.perf_counter()
        checks = 0
        for _ in range(steps):
            step(m, s)
            checks += len(s.iface["cand_seg"])
        best = min(best, (time.perf_counter() - t0) / steps)
    dt = best
    nb = len(m.body_names) - 2
    return {"n": nb, "points": m.interface.n_points, "step_s": dt, "body_steps": nb / dt,
            "checks": checks / steps / dt, "contacts": int(np.count_nonzero(s.iface["grp_fn"]))}


def bench_pymunk(n, steps, radius=1.0, sides=8):
    import pymunk

    nx = int(np.ceil(np.sqrt(n)))
    pitch = 2 * radius * np.cos(np.pi / sides)
    space = pymunk.Space()
    space.gravity = (0.0, -10.0)
    floor = pymunk.Segment(space.static_body, (-1e3, 0.0), (nx * pitch + 1e3, 0.0), 0.0)
    space.add(floor)
    a = 2 * np.pi * (np.arange(sides) + 0.5) / sides
    verts = [(radius * np.cos(t), radius * np.sin(t)) for t in a]
    for k in range(n):
        i, j = k % nx, k // nx
        mass = 2700e-6 * pymunk.area_for_poly(verts)
        body = pymunk.Body(mass, pymunk.moment_for_poly(mass, verts))
        body.position = ((i + 0.5) * pitch, (j + 0.5) * pitch)
        shape = pymunk.Poly(body, verts)
        shape.friction = 0.3
        space.add(body, shape)
    for _ in range(20):
        space.step(1e-3)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(steps):
            space.step(1e-3)
        best = min(best, (time.perf_counter() - t0) / steps)
    dt = best
    return {"n": n, "step_s": dt, "body_steps": n / dt}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000])
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args()
    rows = []
    print(f"{'N':>7} {'points':>8} {'step (ms)':>10} {'body-steps/s':>13} {'checks/s':>10} {'contacts':>9} "
          f"{'pymunk body-steps/s':>20} {'ratio':>7}")
    for n in args.sizes:
        h = bench_hybrid(n, args.steps)
        p = bench_pymunk(n, max(20, args.steps // 2))
        rows.append((h, p))
        print(f"{h['n']:>7} {h['points']:>8} {1e3 * h['step_s']:>10.3f} {h['body_steps']:>13.3e} {h['checks']:>10.3e} "
              f"{h['contacts']:>9} {p['body_steps']:>20.3e} {p['body_steps'] / h['body_steps']:>7.1f}")
    if len(rows) >= 2:
        n = np.log([r[0]["n"] for r in rows])
        t = np.log([r[0]["step_s"] for r in rows])
        slope = np.polyfit(n, t, 1)[0]
        print(f"slope of log(step time) vs log(N): {slope:.3f}  (linear scaling: 1)")
    print("pymunk uses an impulse solver at its own step (1e-3 here); a penalty DEM resolves each "
          "contact in ~30 steps of a much smaller dt, so compare per-step costs, not simulated time.")


if __name__ == "__main__":
    main()
