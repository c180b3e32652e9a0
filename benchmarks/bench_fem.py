"""DOF-updates per second of the explicit FEM step (P1, P2, Q1 at ~20k, 80k, 320k DOFs).

    python benchmarks/bench_fem.py [--parallel]

One DOF-update = one DOF advanced by one full velocity-Verlet step (kick, drift, internal
force, kick) of a linear-elastic body with its bottom fixed.  Prints a table.
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from hybrid.fem import FemComponent  # noqa: E402
from hybrid.fem.solve import step  # noqa: E402

MAT = {"co": {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0}}


def build(element, dofs, parallel):
    # square block; nodes per element edge: 1 (P1, Q1) or 2 (P2)
    per = 2 if element == "P2" else 1
    n = int(round(np.sqrt(dofs / 2))) // per * per
    h = 1.0 * per
    side = n / per * h
    body = {"name": "b", "group": "g", "model": "fem", "material": "co",
            "shape": {"kind": "rectangle", "bounds": [0, 0, side, side]}, "node_spacing": h,
            "element": element, "velocity": [0, 0], "options": {"parallel": parallel}}
    load = (0, {"index": 0, "body": "b", "edge": "bottom", "kind": "fix", "value": ["x", "y"]})
    return FemComponent.build({"periodic_x": None, "gravity": [0, -9.81]}, MAT, [(0, body)],
                              [load], ".")


def rate(comp, seconds=1.0):
    st = comp.init_state()
    st["node_v"][:] = 1e-3 * np.random.default_rng(0).standard_normal(st["node_v"].shape)
    dt = 0.5 * 2 / np.sqrt(comp.omega2_bulk())
    comp.compute_forces(st, 0.0)
    t = step(comp, st, dt, 0.0)  # compile
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(20):
            t = step(comp, st, dt, t)
        n += 20
    return 2 * comp.n_nodes * n / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parallel", action="store_true", help="threaded force kernel")
    ap.add_argument("--seconds", type=float, default=1.0)
    args = ap.parse_args()
    print(f"{'element':8s} {'DOFs':>8s} {'nnz/row':>8s} {'DOF-updates/s':>14s}")
    for element in ("P1", "P2", "Q1"):
        for dofs in (20_000, 80_000, 320_000):
            comp = build(element, dofs, args.parallel)
            nnz = len(comp.bsr_indices) * 4 / (2 * comp.n_nodes)
            print(f"{element:8s} {2 * comp.n_nodes:8d} {nnz:8.1f} {rate(comp, args.seconds):14.3e}",
                  flush=True)


if __name__ == "__main__":
    main()
