"""DOF-updates per second of the explicit FEM step (P1, P2, Q1 at ~20k, 80k, 320k DOFs).

    python benchmarks/bench_fem.py [--parallel] [--elements P1 ...] [--dofs 80000 ...]

One DOF-update = one DOF advanced by one full velocity-Verlet step (kick, drift, internal
force, kick) of a linear-elastic body with its bottom fixed and gravity on.  Prints, per
element and size, the mean rate over ``--seconds`` and the best 20-step block, and the load
average (the machine is shared: compare runs at similar loads).
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from tests.fem.fem_cases import body, load, step  # noqa: E402
from tests.fem.fem_cases import build as fem_build  # noqa: E402

MAT = {"co": {"model": "linear-elastic", "E": 2110.0, "nu": 0.3, "density": 8900.0}}


def build(element, dofs, parallel):
    # square block; nodes per element edge: 1 (P1, Q1) or 2 (P2)
    per = 2 if element == "P2" else 1
    n = int(round(np.sqrt(dofs / 2))) // per * per
    h = 1.0 * per
    side = n / per * h
    block = body([0, 0, side, side], h, element, options={"parallel": parallel})
    return fem_build([block], [load(0, "bottom", "fix", ["x", "y"])], material=MAT["co"],
                     gravity=(0, -9.81))


def _nnz_per_row(comp):
    """Scalar non-zeros per DOF row of the whole K (stored: half of it when symmetric)."""
    return comp.K.nnz / (2 * comp.n_nodes)


def rate(comp, seconds=1.0, block=20):
    """(mean, best) DOF-updates/s over ``seconds`` of steps timed in blocks of ``block``
    (on a shared machine the best block is the figure of an unloaded core)."""
    st = comp.init_state()
    st["node_v"][:] = 1e-3 * np.random.default_rng(0).standard_normal(st["node_v"].shape)
    dt = 0.5 * 2 / np.sqrt(comp.omega2_bulk())
    comp.compute_forces(st, 0.0)
    t = step(comp, st, dt, 0.0)  # compile
    n, best, t0 = 0, np.inf, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        t1 = time.perf_counter()
        for _ in range(block):
            t = step(comp, st, dt, t)
        best = min(best, time.perf_counter() - t1)
        n += block
    dofs = 2 * comp.n_nodes
    return dofs * n / (time.perf_counter() - t0), dofs * block / best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parallel", action="store_true", help="threaded force kernel")
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--elements", nargs="+", default=["P1", "P2", "Q1"])
    ap.add_argument("--dofs", nargs="+", type=int, default=[20_000, 80_000, 320_000])
    args = ap.parse_args()
    print(f"{'element':8s} {'DOFs':>8s} {'nnz/row':>8s} {'mean /s':>10s} {'best /s':>10s}")
    for element in args.elements:
        for dofs in args.dofs:
            comp = build(element, dofs, args.parallel)
            mean, best = rate(comp, args.seconds)
            print(f"{element:8s} {2 * comp.n_nodes:8d} {_nnz_per_row(comp):8.1f} {mean:10.3e} "
                  f"{best:10.3e}", flush=True)
    with open("/proc/loadavg") as f:
        print("load average:", f.read().split()[:3])


if __name__ == "__main__":
    main()
