"""200 angular polygons compacted by a rigid piston in a periodic box (foundation issue)."""

import numpy as np
import pytest

import hybrid
from hybrid.integrate import energies
from tests.helpers import mc


def compaction_case(L=36.0, p=3.4):
    return {
        "run": {"duration": 1.0, "dt_safety": 0.25, "periodic_x": L, "seed": 3},
        "materials": {"rock": {"model": "rigid", "density": 2700.0, "damping": 2.0}},
        "bodies": [
            {"name": "floor", "group": "wall", "model": "rigid", "material": "rock",
             "rectangle": [0.0, -2.0, L, 0.0], "node_spacing": 0.2, "fixed": True},
            {"name": "piston", "group": "wall", "model": "rigid", "material": "rock",
             "rectangle": [0.0, 33.0, L, 35.0], "node_spacing": 0.2},
        ],
        "generators": [{"kind": "fourier-debris", "group": "debris", "material": "rock",
                        "node_spacing": 0.2, "y": [0.2, 32.8],
                        "size": {"distribution": "lognormal", "median": 1.6, "cv": 0.25},
                        "solid_fraction": 0.4}],
        "loads": [{"body": "piston", "velocity": [0.0, "free"]},
                  {"body": "piston", "force": [0.0, -p * L]}],
        "contacts": [mc("debris", "debris", damping=0.5), mc("debris", "wall", damping=0.5)],
    }


def compact(case, max_time=3.0, rest=1e-7):
    sc = hybrid.build_scene(case)
    m, s = sc.model, sc.state
    rig = m.component("rigid")
    debris = np.flatnonzero(np.array([n.startswith("debris") for n in m.body_names]))
    while s.t < max_time:
        sc.step(200)
        e = energies(m, s)
        if s.t > 0.1 and e["kinetic"] < rest * e["external_work"]:
            break
    e = energies(m, s)
    q = s.comp[0]["q"]
    gap_h = (q[1, 1] - 1.0) - 0.0  # piston bottom minus floor top
    L = case["run"]["periodic_x"]
    phi = rig.area[debris].sum() / (L * gap_h)
    act = s.iface["grp_fn"] > 0
    pairs = {tuple(sorted(p)) for p in zip(m.interface.pt_body[s.iface["grp_pt"][act]], s.iface["grp_body"][act])}
    dset = set(debris.tolist())
    z = 2 * sum(1 for a, b in pairs if a in dset and b in dset) / len(debris)
    z_all = sum((a in dset) + (b in dset) for a, b in pairs) / len(debris)
    return {"n": len(debris), "phi": phi, "z": z, "z_walls": z_all, "energy": e, "t": s.t,
            "steps": s.step, "balance": abs(e["error"])}


@pytest.mark.slow
def test_packing_200_polygons_compacted_at_rest():
    r = compact(compaction_case())
    print(f"\n{r['n']} polygons at rest after {r['t']:.3f} us ({r['steps']} steps): packing fraction "
          f"{r['phi']:.3f}, coordination {r['z']:.2f} (with walls {r['z_walls']:.2f}), "
          f"energy balance error {r['balance']:.2e}")
    assert r["n"] >= 200
    assert r["energy"]["kinetic"] < 1e-7 * r["energy"]["external_work"]
    assert r["balance"] < 0.01
    assert 0.6 < r["phi"] < 0.95
    assert r["z"] > 2.0
