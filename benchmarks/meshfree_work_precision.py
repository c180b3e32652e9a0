"""Error against run time of the meshfree grains, and the first substrate-model comparison.

Vibration: for each node_spacing, the first angular frequency of a free 10 um cobalt
square from the eigenproblem of the grain's own stiffness, against a fine scikit-fem P2
reference, and the wall time of one simulated period of explicit stepping (dt = 0.5 x
critical).

Hertz 2D: a rigid 2000-sided cylinder (R = 10 um) pressed on a 16 x 8 um block to a Hertz
half-width of 1 um, run to rest through the scene (`hybrid.verify.meshfree.hertz`); error =
max(|a / a_H - 1|, |p_max / p_0 - 1|), work = wall time of set-up and run.  The FEM block's
Hertz results (P1, P2, Q1) join the same table and plot when `hybrid.verify.fem.hertz`
exists (its own case: 20 x 10 um block graded from the top, P = 100 N/m).

Writes a CSV and a log-log work-precision PNG (one panel per case).

    python benchmarks/meshfree_work_precision.py [--out out/meshfree_wp] [--gp 3 1]
        [--cases vibration hertz] [--hertz-spacings 0.4 0.25 0.2 0.1] [--fem-spacings ...]
"""

import argparse
import csv
import os
import sys
import time

import numpy as np
import scipy.linalg as sl

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from hybrid.meshfree.stability import linear_stiffness  # noqa: E402
from tests.meshfree.meshfree_cases import grains, verlet  # noqa: E402

SIDE = 10.0


def reference():
    import importlib.util

    here = os.path.join(os.path.dirname(__file__), "..", "tests", "verification", "test_meshfree_vibration.py")
    spec = importlib.util.spec_from_file_location("vib", here)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["vib"] = mod
    spec.loader.exec_module(mod)
    return mod._p2_reference(41)


def case(h, gp):
    comp = grains({"kind": "rectangle", "bounds": [0.0, 0.0, SIDE, SIDE]}, h, options={"gauss_points": gp})
    K = linear_stiffness(comp)
    M = np.repeat(comp.node_mass, 2)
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


def hertz_rows(spacings, fem_spacings):
    """Hertz rows: meshfree at each spacing, FEM P1 / Q1 / P2 if hybrid.fem exposes the case."""
    from hybrid.verify.meshfree import hertz

    rows = []
    for h in spacings:
        r = hertz(h)
        rows.append({"case": "hertz", "model": "meshfree-3gp", "node_spacing": h, "nodes": r["nodes"],
                     "a_ratio": r["a_ratio"], "p_ratio": r["p_ratio"], "rel_error": r["error"],
                     "wall_s": r["wall_s"], "steps": r["steps"]})
        print(f"hertz meshfree h {h:6.3f} nodes {r['nodes']:6d} a/aH {r['a_ratio']:.4f} p/p0 {r['p_ratio']:.4f} "
              f"F/P {r['force_ratio']:.4f} error {r['error']:.2e} wall {r['wall_s']:.1f} s ({r['steps']} steps)", flush=True)
    try:
        from hybrid.verify.fem import hertz as fem_hertz
    except ImportError:
        print("hybrid.verify.fem.hertz not available: no FEM rows")
        return rows
    for el in ("P1", "Q1", "P2"):
        for h in fem_spacings:
            hh = 2 * h if el == "P2" else h
            r = fem_hertz(el, hh)
            rows.append({"case": "hertz", "model": f"fem-{el}", "node_spacing": hh, "nodes": r["dofs"] // 2,
                         "a_ratio": r["a_ratio"], "p_ratio": r["p_ratio"], "rel_error": r["error"],
                         "wall_s": r["wall_s"], "steps": r.get("steps", "")})
            print(f"hertz fem {el} h {hh:6.3f} nodes {r['dofs'] // 2:6d} a/aH {r['a_ratio']:.4f} p/p0 {r['p_ratio']:.4f} "
                  f"error {r['error']:.2e} wall {r['wall_s']:.1f} s", flush=True)
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="out/meshfree_wp")
    ap.add_argument("--spacings", type=float, nargs="+", default=[2.0, 1.0, 0.5, 0.25])
    ap.add_argument("--gp", type=int, nargs="+", default=[3, 1])
    ap.add_argument("--cases", nargs="+", default=["vibration", "hertz"])
    ap.add_argument("--hertz-spacings", type=float, nargs="+", default=[0.4, 0.25, 0.2, 0.1])
    ap.add_argument("--fem-spacings", type=float, nargs="+", default=[0.16, 0.08, 0.04])
    args = ap.parse_args()
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    rows = []
    ref = reference() if "vibration" in args.cases else None
    for gp in (args.gp if "vibration" in args.cases else []):
        for h in args.spacings:
            n, omega, wall, steps = case(h, gp)
            err = abs(omega / ref - 1)
            rows.append({"case": "vibration", "model": f"meshfree-{gp}gp", "node_spacing": h, "nodes": n,
                         "omega": omega, "reference": ref, "rel_error": err, "wall_s_per_period": wall, "steps": steps})
            print(f"gp {gp}  h {h:6.3f}  nodes {n:6d}  omega {omega:9.4f}  ref {ref:9.4f}  "
                  f"error {err:.2e}  wall/period {wall:.3e} s ({steps} steps)", flush=True)
    if "hertz" in args.cases:
        rows += hertz_rows(args.hertz_spacings, args.fem_spacings)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(args.out + ".csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=keys, restval="")
        wr.writeheader()
        wr.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter

    cases = [c for c in ("vibration", "hertz") if any(r["case"] == c for r in rows)]
    fig, axes = plt.subplots(1, len(cases), figsize=(5 * len(cases), 4), squeeze=False)
    labels = {"vibration": ("wall time per simulated period (s)", "relative error of the first frequency",
                            "meshfree square, free vibration"),
              "hertz": ("wall time, set-up + run to rest (s)", "max(|a/a_H - 1|, |p/p_0 - 1|)",
                        "Hertz 2D: rigid cylinder on a block")}
    for ax, cname in zip(axes[0], cases):
        cr = [r for r in rows if r["case"] == cname]
        for model in sorted({r["model"] for r in cr}):
            rr = [r for r in cr if r["model"] == model]
            wall = "wall_s_per_period" if cname == "vibration" else "wall_s"
            ax.loglog([r[wall] for r in rr], [max(r["rel_error"], 1e-6) for r in rr], "o-", label=model)
        ax.xaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(LogFormatterSciNotation(labelOnlyBase=False))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(labels[cname][0])
        ax.set_ylabel(labels[cname][1])
        ax.set_title(labels[cname][2])
        ax.legend()
    fig.tight_layout()
    fig.savefig(args.out + ".png", dpi=120)
    print("wrote", args.out + ".csv", args.out + ".png")


if __name__ == "__main__":
    main()
