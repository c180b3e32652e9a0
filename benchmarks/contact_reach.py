"""What ``[run] dt_contact_reach`` gives on the wear demo: the critical step at saved states
estimated with every candidate and with the reach, then the same span stepped both ways.

    python benchmarks/contact_reach.py [--times 0.35 0.8] [--span 0.02] [--reach 0.5 0.25 0.1]
                                       [--case cases/wear_demo.toml] [--keep DIR]

The demo is stepped (as its case says, every candidate counted) to each of ``--times`` µs
and saved there (``--keep DIR`` keeps the checkpoints and reuses them on the next call). At
each state it prints the candidate records, how many are closed, and the critical-step
estimate and its limiter with every candidate and at each reach; then it steps ``--span`` µs
from the state with every candidate and at each reach and prints the steps, the mean step,
the wall time per step, the share of it spent in the estimates, the number of estimates and
the change of the energy balance over the span. Nothing here is a test: run it on an idle
machine (the demo to 0.8 µs is about 4 minutes of one core).
"""

import argparse
import dataclasses
import os
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import hybrid  # noqa: E402
from hybrid.integrate import Profile, _choose_dt, _estimate, energies, limit_text  # noqa: E402
from hybrid.io.checkpoint import load_checkpoint, save_checkpoint  # noqa: E402


def _states(case, times, folder):
    paths = [os.path.join(folder, f"state_{t:g}.checkpoint") for t in times]
    if all(os.path.exists(p) for p in paths):
        return paths
    scene = hybrid.build_scene(case)
    for t, p in zip(times, paths):
        while scene.state.t < t:
            scene.step(200)
        save_checkpoint(p, scene)
        print(f"state saved at t = {scene.state.t:.4f} µs (step {scene.state.step})", flush=True)
    return paths


def _with_reach(scene, f):
    scene.model = dataclasses.replace(scene.model, dt_contact_reach=f)
    return scene.model


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default=os.path.join(os.path.dirname(HERE), "cases", "wear_demo.toml"))
    ap.add_argument("--times", type=float, nargs="+", default=[0.35, 0.8])
    ap.add_argument("--span", type=float, default=0.02, help="µs stepped from each state")
    ap.add_argument("--reach", type=float, nargs="+", default=[0.5, 0.25, 0.1])
    ap.add_argument("--keep", help="folder for the saved states (reused when present)")
    a = ap.parse_args(argv)
    folder = a.keep or tempfile.mkdtemp(prefix="contact_reach_")
    os.makedirs(folder, exist_ok=True)
    variants = [None, *a.reach]
    for path in _states(a.case, sorted(a.times), folder):
        sc = load_checkpoint(path)
        m, st = sc.model, sc.state
        rec = m.interface.contact_records(st.iface)
        print(f"\nt = {st.t:.4f} µs: {rec['count']} candidate records, {int(np.sum(rec['gap'] < 0))} "
              f"closed, skin {m.interface.skin:.4g} µm")
        for f in variants:
            mm = dataclasses.replace(m, dt_contact_reach=f)
            dtc, lim = _estimate(mm, st)
            print(f"  {'every candidate' if f is None else f'reach {f:g}':>16}: critical step "
                  f"{dtc:.4e} µs  ({limit_text(mm, lim)})")
        for f in variants:
            sc = load_checkpoint(path)
            m = _with_reach(sc, f)
            st = sc.state
            _choose_dt(m, st)
            t0, s0, e0 = st.t, st.step, energies(m, st)["total"]
            n_est0 = int(st.timestep["counts"].sum())
            prof = Profile()
            w0 = time.perf_counter()
            while st.t < t0 + a.span:
                sc.step(100, profile=prof)
            wall = time.perf_counter() - w0
            n = st.step - s0
            est = dict((k, v) for k, v, *_ in prof.report()).get("time step estimate", 0.0)
            print(f"  {'every candidate' if f is None else f'reach {f:g}':>16}: {n} steps over "
                  f"{st.t - t0:.4f} µs, mean step {(st.t - t0) / n:.3e} µs, {1e3 * wall / n:.3f} ms "
                  f"per step ({1e3 * est / n:.3f} in estimates, {int(st.timestep['counts'].sum()) - n_est0} "
                  f"estimates), balance change {energies(m, st)['total'] - e0:+.3e} µJ/m", flush=True)


if __name__ == "__main__":
    main()
