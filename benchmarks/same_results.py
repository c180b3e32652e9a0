"""Bit-for-bit guard for refactors: run shipped cases, cut short, and compare result files.

    python benchmarks/same_results.py write DIR [--only NAME ...]    # before the change
    python benchmarks/same_results.py compare DIR [--only NAME ...]  # after it

``write`` runs each cut (a shipped case with a shorter duration, the same everything else)
into ``DIR/NAME.h5``; ``compare`` runs them again into a temporary folder and compares every
group, dataset and attribute with ``tests/helpers.py::assert_same_results`` (the run's wall
time excepted, and what ``--ignore`` names).  The cuts cover the three components, bonds that are damaged and break,
grains that are ejected, Mohr-Coulomb contacts with damping, and the paper scene's first
steps.  To make a baseline of an older commit, run ``write`` from a worktree of it
(``git worktree add /tmp/base COMMIT``, then ``PYTHONPATH=/tmp/base python
/tmp/base/benchmarks/same_results.py write DIR``); ``hybrid.__file__`` is printed so
that you can see which copy ran.
"""

import argparse
import os
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

#: name -> (case file, duration µs, output interval µs or None)
CUTS = {
    "flat_impact": ("cases/flat_impact.toml", None, None),
    "demo": ("cases/demo.toml", None, None),
    "wear_cell_small": ("cases/wear_cell_small.toml", 0.12, 0.01),
    "wear_demo": ("cases/wear_demo.toml", 1.2, 0.02),
    "wear_paper": ("cases/wear_paper.toml", 5e-4, 1e-4),
}


def _case(name):
    path, duration, interval = CUTS[name]
    with open(os.path.join(ROOT, path), "rb") as fh:
        raw = tomllib.load(fh)
    if duration is not None:
        raw["run"]["duration"] = duration
    if interval is not None:
        raw["run"]["output_interval"] = interval
    raw["run"].pop("checkpoint_interval", None)
    return raw, os.path.dirname(os.path.join(ROOT, path))


def _run(name, out):
    import hybrid

    raw, base_dir = _case(name)
    case = hybrid.load_case(raw, base_dir=base_dir)
    t0 = time.perf_counter()
    res = hybrid.run(case, out=out, overwrite=True, progress=False)
    print(f"{name}: {res.stats.get('steps')} steps, {time.perf_counter() - t0:.1f} s", flush=True)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mode", choices=("write", "compare"))
    p.add_argument("dir")
    p.add_argument("--only", nargs="*", choices=sorted(CUTS), default=None)
    p.add_argument("--ignore", nargs="*", default=[], metavar="NAME",
                   help="absolute names not compared besides /stats/wall_time_s, e.g. /case "
                        "(the stored case text) against a baseline written by another TOML writer")
    a = p.parse_args(argv)
    import hybrid

    print("hybrid from", os.path.dirname(hybrid.__file__), flush=True)
    names = a.only or list(CUTS)
    os.makedirs(a.dir, exist_ok=True)
    if a.mode == "write":
        for n in names:
            _run(n, os.path.join(a.dir, f"{n}.h5"))
        return 0
    sys.path.insert(0, ROOT)
    from tests.helpers import assert_same_results

    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for n in names:
            out = os.path.join(tmp, f"{n}.h5")
            _run(n, out)
            try:
                assert_same_results(os.path.join(a.dir, f"{n}.h5"), out,
                                    ignore=("/stats/wall_time_s", *a.ignore))
                print(f"{n}: same bits")
            except AssertionError as e:
                bad += 1
                print(f"{n}: DIFFERENT: {e}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
