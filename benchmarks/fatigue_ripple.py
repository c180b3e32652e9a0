"""What the fatigue law counts in the wear cell: the ripple of the bond tractions.

    python benchmarks/fatigue_ripple.py [--out docs/figures/fatigue_ripple.csv]

The wear demo's cut (cases/wear_demo.toml) with the paper's Table 4 bonds (p_lim 800 MPa,
dD_f 0.05 / MPa, magnitude mode) and no contact damping is run through its quasi-static
compaction to t = 0.36 µs (the layer has jammed, the load ramp has begun); from that state
each variant runs the same 0.12 µs of the ramp. For each it prints the mean damage of the
bonds, the number broken, h_d, the median peak traction of the loaded bonds, and their
median number of effective cycles (the sum of the rises of a bond's traction magnitude,
normal and tangential, over its peak: 1 for a monotonic load). About 10 minutes on 2 cores.
docs/physics.md section 8 discusses the table.
"""

import argparse
import copy
import csv
import os
import sys
import tempfile
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import hybrid  # noqa: E402
from hybrid.laws.czm import HIST_BROKEN  # noqa: E402
from hybrid.io.checkpoint import load_checkpoint, save_checkpoint  # noqa: E402
from hybrid.wear import WearProbe  # noqa: E402

VARIANTS = ("reference", "tension", "no fatigue", "contact damping 0.3", "grain damping 50/us", "dt/2")


def table4_case():
    with open(os.path.join(os.path.dirname(HERE), "cases", "wear_demo.toml"), "rb") as f:
        c = tomllib.load(f)
    c = copy.deepcopy(c)
    for ct in c["contacts"]:
        if ct["law"] == "czm-fatigue":
            ct.update(p_lim=800.0, dD_f=0.05, delta_res=0.002, fatigue_mode="magnitude")
            ct["after_break"] = {"mu": 0.3}
        else:
            ct.pop("damping", None)
    return c


def run_variant(ckpt, name, duration):
    scene = load_checkpoint(ckpt)
    m, st = scene.model, scene.state
    iface, si = m.interface, st.iface
    h = None
    if name == "tension":
        iface.czm_magnitude[:] = False
    elif name == "no fatigue":
        iface.czm_dD_f[:] = 0.0
    elif name == "contact damping 0.3":
        iface.law_zeta[:] = 0.3
        iface.max_zeta = 0.3
    elif name == "grain damping 50/us":
        mf = m.component("meshfree")
        mf.body_damp[:] = 50.0
        mf.node_damping[:] = 50.0
    elif name == "dt/2":
        h = 0.5 * st.dt
    t_end = st.t + duration
    prev = np.abs(si["bond_pn"]), np.abs(si["bond_ptan"])
    rise = np.zeros(len(prev[0]))
    peak = np.maximum(*prev)
    while st.t < t_end:
        scene.step(1, h)
        now = np.abs(si["bond_pn"]), np.abs(si["bond_ptan"])
        rise += np.maximum(now[0] - prev[0], 0) + np.maximum(now[1] - prev[1], 0)
        peak = np.maximum(peak, np.maximum(*now))
        prev = now
    live = peak > 1.0
    w = WearProbe(m, st).measure(m, st)
    return {"variant": name, "mean_D": float(si["bond_hist"][:, 0].mean()),
            "broken": int(np.sum(si["bond_hist"][:, HIST_BROKEN] > 0)), "bonds": len(rise),
            "h_d_um": w["h_d"], "median_peak_MPa": float(np.median(peak[live])),
            "median_cycles": float(np.median(rise[live] / peak[live]))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="CSV of the table")
    ap.add_argument("--start", type=float, default=0.36)
    ap.add_argument("--duration", type=float, default=0.12)
    args = ap.parse_args(argv)
    scene = hybrid.build_scene(hybrid.load_case(table4_case(), base_dir=os.path.dirname(HERE)))
    t0 = time.perf_counter()
    while scene.state.t < args.start:
        scene.step(500)
    ckpt = os.path.join(tempfile.mkdtemp(), "start.h5")
    save_checkpoint(ckpt, scene)
    print(f"checkpoint at t = {scene.state.t:.3f} us ({time.perf_counter() - t0:.0f} s): mean D "
          f"{scene.state.iface['bond_hist'][:, 0].mean():.3f}", flush=True)
    rows = []
    for name in VARIANTS:
        r = run_variant(ckpt, name, args.duration)
        rows.append(r)
        print(f"{name:24s} mean D {r['mean_D']:.3f}  broken {r['broken']}/{r['bonds']}  h_d {r['h_d_um']:.2f} um  "
              f"median peak {r['median_peak_MPa']:.3g} MPa  cycles {r['median_cycles']:.0f}", flush=True)
    if args.out:
        with open(args.out, "w", newline="") as f:
            wr = csv.DictWriter(f, fieldnames=list(rows[0]))
            wr.writeheader()
            wr.writerows(rows)
        print(args.out)


if __name__ == "__main__":
    main()
