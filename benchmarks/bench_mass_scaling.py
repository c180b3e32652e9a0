"""What ``[run] bond_mass_scaling`` costs on the paper's scene: building the factor, the kick's
correction, and a broken bond (dropped from the factor, or the factor made anew).

    python benchmarks/bench_mass_scaling.py [--threads 2] [--breaks 9]

The scene is `bench_wear.py`'s sliding stage of cases/wear_paper.toml (about a minute to set
up). The bonds are broken by hand, one at a time, spread over the matrix; each break is
followed by what the next step does (`hybrid.integrate.mass_scaler`), until the factor is
made anew. Nothing here is a test: the figures depend on the machine and its load.
"""

import argparse
import os
import sys
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from wear_paper_probe import _sliding  # noqa: E402

import hybrid  # noqa: E402
from hybrid.integrate import mass_scaler  # noqa: E402
from hybrid.laws.czm import HIST_BROKEN  # noqa: E402
from hybrid.kernels.sparse_solve import dense_cholesky, drop_rows  # noqa: E402
from hybrid.mass_scaling import MAX_DROPPED_ROWS, BondMassScaling  # noqa: E402


def _ms(f, *args):
    t = time.perf_counter()
    out = f(*args)
    return out, 1e3 * (time.perf_counter() - t)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--breaks", type=int, default=MAX_DROPPED_ROWS // 2 + 1,
                    help="bonds to break (one more than the factor drops: the last is made anew)")
    args = ap.parse_args(argv)
    with open(os.path.join(os.path.dirname(HERE), "cases", "wear_paper.toml"), "rb") as fh:
        raw = tomllib.load(fh)
    raw["run"].update(threads=args.threads, bond_mass_scaling=1.0)
    os.chdir(os.path.join(os.path.dirname(HERE), "cases"))
    t0 = time.perf_counter()
    sc = hybrid.build_scene(_sliding(raw))
    print(f"set-up {time.perf_counter() - t0:.1f} s")
    m, st = sc.model, sc.state
    L = dense_cholesky(np.eye(2))  # compiled (or loaded from the cache) before any timing
    drop_rows(np.ones(3), np.arange(2), np.ones((3, 2)), L)
    sc.step(1)
    builds = [_ms(BondMassScaling, m, st)[1] for _ in range(3)]
    st.scratch.clear()
    sms = mass_scaler(m, st)
    print(f"factor of S ({2 * sms.n_bonds} rows, {len(sms.free)} DOFs) with its set-up: "
          + ", ".join(f"{b / 1e3:.2f}" for b in builds) + " s")
    kicks = [_ms(sms.kick_correction)[1] for _ in range(3)]
    print("kick correction, no row dropped: " + ", ".join(f"{k:.1f}" for k in kicks) + " ms")
    step = max(1, sms.n_bonds // (args.breaks + 1))
    for j in range(args.breaks):
        st.iface["bond_hist"][sms.bond_index[step * j + step // 2], HIST_BROKEN] = 1.0
        now, t = _ms(mass_scaler, m, st)
        what = f"dropped, {len(now._rows)} rows" if now is sms else "factor made anew"
        print(f"break {j + 1}: {t:.1f} ms ({what})")
        if now is sms and j == args.breaks - 2:
            kicks = [_ms(sms.kick_correction)[1] for _ in range(3)]
            print(f"kick correction, {len(sms._rows)} rows dropped: " + ", ".join(f"{k:.1f}" for k in kicks) + " ms")


if __name__ == "__main__":
    main()
