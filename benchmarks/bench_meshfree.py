"""Throughput of the meshfree component: node-steps/s for 100, 1 000, 10 000 grains.

Each grain is a hexagon of about 100 field nodes (radius 1.3 um, node_spacing 0.25 um);
a step is what the lead's integrator calls: kick, drift, compute_forces, kick. Prints, per
variant of the Gauss-point table and per grain count, the node-steps/s, the bytes streamed
per node-step by the internal-force kernel and the slope of log(step time) vs log(N).

    python benchmarks/bench_meshfree.py [--counts 100 1000 10000] [--steps 20]
"""

import argparse
import os
import sys
import time

import numba
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from tests.meshfree.meshfree_cases import grains  # noqa: E402

VARIANTS = {
    "1 gp/tri, float64 (default)": {"gauss_points": 1},
    "3 gp/tri, float64": {"gauss_points": 3},
    "1 gp/tri, float32": {"gauss_points": 1, "table_dtype": "float32"},
    "1 gp/tri, f32, par": {"gauss_points": 1, "table_dtype": "float32", "_parallel": True},
}


def hexagons(n, radius=1.3):
    side = int(np.ceil(np.sqrt(n)))
    a = np.pi / 3 * np.arange(6) + np.pi / 6
    out = []
    for k in range(n):
        c = 3.0 * radius * np.array([k % side, k // side], dtype=float)
        out.append({"kind": "polygon", "vertices": (c + radius * np.column_stack([np.cos(a), np.sin(a)])).tolist()})
    return out


def bench(n, options, steps):
    t0 = time.perf_counter()
    options = dict(options)
    par = options.pop("_parallel", False)
    comp = grains(hexagons(n), 0.25, options=options, threads=2 if par else 1)
    setup = time.perf_counter() - t0
    st = comp.init_state()
    st["node_v"][:] = 1e-3 * np.random.default_rng(0).standard_normal(st["node_v"].shape)
    dt = 1e-5
    t = 0.0
    comp.compute_forces(st, t)
    def one():
        nonlocal t
        comp.kick(st, 0.5 * dt, t + 0.5 * dt)
        comp.drift(st, dt, t)
        t += dt
        comp.compute_forces(st, t)
        comp.kick(st, 0.5 * dt, t)
    one()  # compile / warm
    best = np.inf
    for _ in range(3):
        t1 = time.perf_counter()
        for _ in range(steps):
            one()
        best = min(best, (time.perf_counter() - t1) / steps)
    entry = comp.gp_nbr.itemsize + comp.gp_dphi.itemsize * 2
    bytes_per_node = (comp.gp_ptr[-1] * (entry + 32) + len(comp.gp_w) * 16) / comp.n_nodes
    return comp.n_nodes, best, setup, bytes_per_node, comp.gp_ptr[-1] / len(comp.gp_w), len(comp.gp_w) / comp.n_nodes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--counts", type=int, nargs="+", default=[100, 1000, 10000])
    ap.add_argument("--steps", type=int, default=20)
    args = ap.parse_args()
    print(f"numba threads: {numba.get_num_threads()}")
    for name, opts in VARIANTS.items():
        times, nodes = [], []
        for n in args.counts:
            nn, dt, setup, bpn, nbr, gpn = bench(n, opts, args.steps)
            times.append(dt)
            nodes.append(nn)
            print(f"{name:20s} {n:6d} grains {nn:8d} nodes  {nn / dt:9.3e} node-steps/s  "
                  f"step {dt * 1e3:8.3f} ms  set-up {setup:6.1f} s  {gpn:.2f} gp/node  {nbr:.1f} nbr/gp  "
                  f"~{bpn:.0f} B/node-step", flush=True)
        if len(times) > 1:
            slope = np.polyfit(np.log(nodes), np.log(times), 1)[0]
            print(f"{name:20s} slope of log(step time) vs log(N): {slope:.3f}")


if __name__ == "__main__":
    main()
