"""Error against run time of the meshfree grains: node_spacing sweep, free square vibration.

For each node_spacing: the first angular frequency of a free 10 um cobalt square from the
eigenproblem of the grain's own stiffness, against a fine scikit-fem P2 reference, and the
wall time of one simulated period of explicit stepping (dt = 0.5 x critical). Writes a CSV
and a log-log work-precision PNG. (The Hertz case joins once run through hybrid.run; see
docs/physics/meshfree.md.)

    python benchmarks/meshfree_work_precision.py [--out out/meshfree_wp] [--gp 3 1]
"""

import argparse
import csv
import os
import time

import numpy as np
import scipy.linalg as sl

from hybrid.meshfree.quick import grains, verlet
from hybrid.meshfree.stability import linear_stiffness

SIDE = 10.0


def reference():
    import importlib.util
    import sys

    here = os.path.join(os.path.dirname(__file__), "..", "tests", "verification", "test_meshfree_vibration.py")
    spec = importlib.util.spec_from_file_location("vib", here)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["vib"] = mod
    spec.loader.exec_module(mod)
    return mod._p2_reference(41)


def case(h, gp):
    comp = grains({"kind": "rectangle", "bounds": [0.0, 0.0, SIDE, SIDE]}, h, options={"gauss_points": gp})
    K = linear_stiffness(comp)
    M = np.repeat(comp.node_m, 2)
    if K.shape[0] <= 3000:
        w = sl.eigh(K.toarray(), np.diag(M), eigvals_only=True, subset_by_index=[0, 5])
    else:
        from scipy.sparse.linalg import eigsh
        import scipy.sparse as sp

        w = np.sort(eigsh(K, k=6, M=sp.diags(M), sigma=-1.0, return_eigenvectors=False))
    omega = np.sqrt(w[3])
    st = comp.init_state()
    st["node_v"][:] = 1e-3 * np.random.default_rng(0).standard_normal(st["node_v"].shape)
    dt = 0.5 * 2 / np.sqrt(comp.omega2_bulk())
    n = int(np.ceil(2 * np.pi / omega / dt))
    verlet(comp, st, dt, 2)  # compile
    t0 = time.perf_counter()
    verlet(comp, st, dt, n)
    return comp.n_nodes, omega, time.perf_counter() - t0, n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="out/meshfree_wp")
    ap.add_argument("--spacings", type=float, nargs="+", default=[2.0, 1.0, 0.5, 0.25])
    ap.add_argument("--gp", type=int, nargs="+", default=[3, 1])
    args = ap.parse_args()
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    ref = reference()
    rows = []
    for gp in args.gp:
        for h in args.spacings:
            n, omega, wall, steps = case(h, gp)
            err = abs(omega / ref - 1)
            rows.append({"case": "vibration", "model": f"meshfree-{gp}gp", "node_spacing": h, "nodes": n,
                         "omega": omega, "reference": ref, "rel_error": err, "wall_s_per_period": wall, "steps": steps})
            print(f"gp {gp}  h {h:6.3f}  nodes {n:6d}  omega {omega:9.4f}  ref {ref:9.4f}  "
                  f"error {err:.2e}  wall/period {wall:.3e} s ({steps} steps)", flush=True)
    with open(args.out + ".csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 4))
    for model in sorted({r["model"] for r in rows}):
        rr = [r for r in rows if r["model"] == model]
        ax.loglog([r["wall_s_per_period"] for r in rr], [r["rel_error"] for r in rr], "o-", label=model)
    ax.set_xlabel("wall time per simulated period (s)")
    ax.set_ylabel("relative error of the first frequency")
    ax.set_title("meshfree square, free vibration")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out + ".png", dpi=120)
    print("wrote", args.out + ".csv", args.out + ".png")


if __name__ == "__main__":
    main()
