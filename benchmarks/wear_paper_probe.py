"""The paper's full wear cell (cases/wear_paper.toml): size, set-up time, cost per step.

    python benchmarks/wear_paper_probe.py [--steps 200] [--case cases/wear_paper.toml]

Prints the node and body counts, the set-up time, the initial roughness of the matrix next
to the paper's Table 2, and the wall time per step (with the step dt and what the run would
cost) for two stages: the compaction as the case starts it, and sliding (the same scene with
the workpiece already sliding at its final velocity and no damper, so that the step is timed
with the debris moving at the sliding speed). The compaction's own duration is the case's
(the time its sliding velocity starts to rise); its wall time is projected from the measured cost per step.
Nothing here is a test: the figures depend on the machine and its load.
"""

import argparse
import copy
import os
import sys
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import hybrid  # noqa: E402
from hybrid.wear import WearProbe  # noqa: E402

TABLE2 = {"Ra": 0.5331, "Rq": 0.6048, "Rsk": 0.5804, "Rku": 2.0864}


def _time_steps(scene, n):
    scene.step(5)  # first steps compile nothing new, but touch every array once
    t0 = time.perf_counter()
    t_sim0 = scene.state.t
    scene.step(n)
    wall = time.perf_counter() - t0
    return wall / n, (scene.state.t - t_sim0) / n


def _sliding(case):
    """The same case with the workpiece sliding from t = 0 under its full load, no damper."""
    c = copy.deepcopy(case)
    loads = []
    for ld in c["loads"]:
        if "damper_table" in ld or "damper" in ld:
            continue
        if "velocity_table" in ld:
            ld = {"body": ld["body"], "velocity": [ld["velocity_table"][-1][1], "free"]}
        if "force_table" in ld:
            ld = {"body": ld["body"], "force": ld["force_table"][-1][1:]}
        loads.append(ld)
    c["loads"] = loads
    return c


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=os.path.join(os.path.dirname(HERE), "cases", "wear_paper.toml"))
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args(argv)
    with open(args.case, "rb") as fh:
        raw = tomllib.load(fh)
    base_dir = os.path.dirname(os.path.abspath(args.case))
    t0 = time.perf_counter()
    scene = hybrid.build_scene(hybrid.load_case(raw, base_dir=base_dir))
    setup = time.perf_counter() - t0
    m, st = scene.model, scene.state
    print(f"case: {args.case}")
    print(f"set-up (generators, discretisation, bonds, first forces): {setup:.1f} s")
    for comp in m.components:
        nodes = getattr(comp, "n_nodes", None)
        print(f"  {comp.kind:9s} bodies {comp.n_bodies:6d}  nodes {nodes if nodes is not None else '-':>8}  "
              f"boundary points {comp.n_boundary:7d}")
    if "bond_pt" in st.iface:
        print(f"  bonds {len(st.iface['bond_pt'])}")
    w = WearProbe(m, st).measure(m, st)
    print("initial roughness of the matrix surface (this sample / paper Table 2):")
    for k, ref in TABLE2.items():
        print(f"  {k:4s} {w[k]:8.4f} / {ref:.4f}")
    duration = float(raw["run"]["duration"])
    from hybrid.report.compaction import sliding_start

    found = sliding_start(raw)
    release = found[1] if found else 0.0
    per, dt = _time_steps(scene, args.steps)
    print(f"compaction: {1e3 * per:.1f} ms/step, dt {dt:.3g} us (critical {st.dt_critical:.3g} us); "
          f"{release:g} us of compaction and load ramp = {release / dt:.3g} steps = {release / dt * per / 3600:.1f} h")
    del scene
    scene = hybrid.build_scene(hybrid.load_case(_sliding(raw), base_dir=base_dir))
    per_s, dt_s = _time_steps(scene, args.steps)
    slide = duration - release
    print(f"sliding: {1e3 * per_s:.1f} ms/step ({1 / per_s:.2f} steps/s), dt {dt_s:.3g} us; "
          f"100 us = {100 / dt_s:.3g} steps = {100 / dt_s * per_s / 86400:.1f} days "
          f"(the case's {slide:g} us of sliding: {slide / dt_s * per_s / 86400:.1f} days)")


if __name__ == "__main__":
    main()
