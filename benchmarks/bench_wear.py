"""The wear cell's cost: set-up, ms per step by phase, dt and what bounds it, 100 µs projected.

    python benchmarks/bench_wear.py [--steps 200] [--only demo|paper] [--threads 2] [--csv FILE]
                                    [--run KEY=VALUE ...] [--grain KEY=VALUE ...]

``--run`` sets ``[run]`` keys of both cases (``--run dt_estimate=lanczos --run
bond_mass_scaling=1 --run dt_safety=0.8``), ``--grain`` meshfree options of the matrix
grains (``--grain min_node_mass=0.5``): the same benchmark before and after a lever.

For the demo (cases/wear_demo.toml) and the paper's full scene (cases/wear_paper.toml), two
stages each: the compaction as the case starts it, and sliding (the same scene with the
workpiece sliding from t = 0 at its final velocity under its full load, no damper:
`benchmarks/wear_paper_probe.py`'s variant). For each it prints the set-up time (with 5 steps
and the model's one-off eigensolve of the first estimate at a deformed state), the wall
time per step split by phase (`hybrid run --profile`'s table), the step and the critical
step, what bounds the critical step (`hybrid.integrate.limit_text`: bulk waves, bonds or
contact, on which side, which pair of groups, body and boundary point), the squared
frequencies of every component (bulk and contact), and the wall time that 100 µs of
simulated time would take at that cost and step. Nothing here is a test: the figures depend
on the machine and its load; run it on an idle machine and compare rows of one run.
"""

import argparse
import copy
import csv
import os
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from wear_paper_probe import _sliding  # noqa: E402

import hybrid  # noqa: E402
from hybrid.integrate import LIMIT_TERMS, Profile, limit_text  # noqa: E402

CASES = {"demo": "wear_demo.toml", "paper": "wear_paper.toml"}


def _omega2(scene):
    m, st = scene.model, scene.state
    rec = m.interface.contact_records(st.iface) if m.interface.active else {"count": 0}
    return {c.kind: (c.omega2_bulk(), c.omega2_contact(cs, rec)) for c, cs in zip(m.components, st.comp)}


def measure(case, stage, steps):
    t0 = time.perf_counter()
    scene = hybrid.build_scene(case)
    scene.step(5)  # touch every array once
    for c in scene.model.components:  # a one-off of the model, computed at the first estimate
        if hasattr(c, "gram_eigenvalue"):  # at a deformed state (an eigensolve, seconds here)
            c.gram_eigenvalue()
    setup = time.perf_counter() - t0
    prof = Profile()
    counts0 = scene.state.timestep["counts"].copy()
    t_sim0 = scene.state.t
    t1 = time.perf_counter()
    scene.step(steps, profile=prof)
    wall = time.perf_counter() - t1
    per_step = wall / steps
    dt = (scene.state.t - t_sim0) / steps
    counts = scene.state.timestep["counts"] - counts0
    phases = {k: v / steps for k, v in prof.t.items()}
    return {
        "stage": stage, "setup_s": setup, "ms_per_step": 1e3 * per_step, "dt_us": dt,
        "dt_critical_us": float(scene.state.dt_critical),
        "bound": limit_text(scene.model, scene.state.timestep["limit"]),
        "estimates": {LIMIT_TERMS[k]: int(c) for k, c in enumerate(counts) if c},
        "omega2": _omega2(scene),
        "days_per_100us": 100.0 / dt * per_step / 86400.0,
        "phases_ms": {k: 1e3 * v for k, v in sorted(phases.items(), key=lambda kv: -kv[1])},
    }


def _setting(text):
    """``KEY=VALUE`` with VALUE read as TOML (``0.8``, ``"lanczos"`` or a bare word)."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        return key, tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        return key, value


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--only", choices=sorted(CASES))
    ap.add_argument("--csv", help="also write the rows to this CSV file")
    ap.add_argument("--threads", type=int, default=1, help="[run] threads of the cases (default 1)")
    ap.add_argument("--run", action="append", default=[], type=_setting, metavar="KEY=VALUE",
                    help="a [run] key of both cases (repeatable)")
    ap.add_argument("--grain", action="append", default=[], type=_setting, metavar="KEY=VALUE",
                    help="a meshfree option of the generated grains (repeatable)")
    args = ap.parse_args(argv)
    rows = []
    for name, file in CASES.items():
        if args.only and name != args.only:
            continue
        path = os.path.join(os.path.dirname(HERE), "cases", file)
        with open(path, "rb") as fh:
            raw = tomllib.load(fh)
        raw["run"]["threads"] = args.threads
        raw["run"].update(dict(args.run))
        for gen in raw.get("generators", []):
            if gen.get("model") == "meshfree" and args.grain:
                gen.setdefault("options", {}).update(dict(args.grain))
        for stage, case in (("compaction", copy.deepcopy(raw)), ("sliding", _sliding(raw))):
            r = measure(case, stage, args.steps)
            r["case"] = name
            rows.append(r)
            print(f"\n{name} / {stage}: set-up {r['setup_s']:.1f} s, {r['ms_per_step']:.2f} ms per step, "
                  f"dt {r['dt_us']:.3g} us (critical {r['dt_critical_us']:.3g} us)")
            print(f"  bound: {r['bound']}; estimates over the steps: {r['estimates']}")
            print("  omega^2 (1/us^2), bulk / contact: " + ", ".join(
                f"{k} {b:.3g} / {c:.3g}" for k, (b, c) in r["omega2"].items()))
            print(f"  100 us of simulated time: {r['days_per_100us']:.3g} days "
                  f"({r['days_per_100us'] * 24:.3g} h)")
            print("  ms per step by phase: " + ", ".join(f"{k} {v:.2f}" for k, v in r["phases_ms"].items()
                                                         if v >= 0.005))
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["case", "stage", "setup_s", "ms_per_step", "dt_us", "dt_critical_us", "bound",
                        "days_per_100us"])
            for r in rows:
                w.writerow([r["case"], r["stage"], f"{r['setup_s']:.2f}", f"{r['ms_per_step']:.3f}",
                            f"{r['dt_us']:.4g}", f"{r['dt_critical_us']:.4g}", r["bound"],
                            f"{r['days_per_100us']:.4g}"])
        print(f"\n{args.csv}")
    return rows


if __name__ == "__main__":
    main()
