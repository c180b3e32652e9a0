"""Stability of the cohesive interface on stiff cases: k0 from 1e5 to 1e8 MPa/um, dt = "auto".

A bonded FEM pair (tests/verification/czm_cases.py) is thrown apart and rings for a fixed
time.  Printed and written to CSV: k0, the step chosen, the critical step, the number of
steps, the largest damage, NaN check and the energy-ledger error.  Once the bond stiffness
dominates the bulk, dt falls as k0^-1/2.

    python benchmarks/czm_stability.py [out.csv]
"""

import csv
import sys
import time

import numpy as np

sys.path.insert(0, ".")
from hybrid.integrate import energies  # noqa: E402
from tests.verification.czm_cases import build, pair_case  # noqa: E402


def run(k0, duration=2e-3):
    sc = build(pair_case("fem", "fem", "czm", v_hi=(4.0, 8.0), duration=duration, dt_safety=0.5,
                         k0=k0, p_lim=100.0, delta_res=4e-3))
    t0 = time.perf_counter()
    n = 0
    worst = 0.0
    while sc.state.t < duration:
        sc.step()
        n += 1
        worst = max(worst, abs(energies(sc.model, sc.state)["error"]))
    st = sc.state.iface
    finite = all(np.all(np.isfinite(a)) for a in (st["x"], st["f"], st["bond_hist"]))
    return {"k0": k0, "dt": sc.state.dt, "dt_critical": sc.state.dt_critical, "steps": n,
            "D_max": float(st["bond_hist"][:, 0].max()), "finite": finite, "energy_error": worst,
            "wall_s": time.perf_counter() - t0}


def main(out="czm_stability.csv"):
    rows = [run(k0) for k0 in (1e5, 3e5, 1e6, 3e6, 1e7, 3e7, 1e8)]
    print(f"{'k0 MPa/um':>10} {'dt us':>10} {'dt*sqrt(k0)':>12} {'steps':>7} {'D_max':>7} {'finite':>6} {'|E err|':>9}")
    for r in rows:
        print(f"{r['k0']:10.0e} {r['dt']:10.3e} {r['dt'] * np.sqrt(r['k0']):12.4e} {r['steps']:7d} "
              f"{r['D_max']:7.4f} {str(r['finite']):>6} {r['energy_error']:9.2e}")
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    ok = all(r["finite"] and r["energy_error"] < 0.01 for r in rows)
    print("all finite, energy error < 1 %:", ok, "->", out)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
