"""Verification of the sample generators against their targets (issue 6, item 4).

* matrix grain sizes: mean and coefficient of variation of the equivalent diameters of the
  generated grains within 5 % of the target lognormal;
* debris shapes: the Fourier spectrum of 200 generated contours recovers D2, D3, D8 within
  10 % on average;
* the paper-like matrix (200 x 20 µm, mean grain 2.3 µm): its initial Ra, Rq, Rsk, Rku are
  printed next to Table 2 (see benchmarks/generate_report.py for the threshold scan).
"""

import numpy as np
import pytest

from hybrid.case.check import Where
from hybrid.generate import fourier_debris as fd
from hybrid.generate import validate_generator
from hybrid.generate import voronoi_matrix as vm
from hybrid.generate.metrics import (
    bonded_fraction,
    equivalent_diameters,
    fourier_descriptors,
)
from hybrid.roughness import moments, profile

TABLE2 = {"Ra": 0.5331, "Rq": 0.6048, "Rsk": 0.5804, "Rku": 2.0864}


@pytest.mark.parametrize("cv", [0.2, 0.35, 0.5])
def test_generators_matrix_grain_sizes_match_target(cv):
    t = validate_generator({"kind": "voronoi-matrix", "group": "grains", "material": "cobalt",
                            "y": [0.0, 20.0], "size": {"mean": 2.3, "cv": cv}}, Where("<test>"))
    polys, _ = vm.generate(t, {"periodic_x": 100.0}, np.random.default_rng(11))
    d = equivalent_diameters(polys)
    print(f"cv target {cv}: {len(d)} grains, mean {d.mean():.4f} µm, cv {d.std() / d.mean():.4f}")
    assert d.mean() == pytest.approx(2.3, rel=0.05)
    assert d.std() / d.mean() == pytest.approx(cv, rel=0.05)


def test_generators_debris_spectrum_recovers_descriptors():
    want = {2: 0.18, 3: 0.06, 8: 0.025}
    t = validate_generator({"kind": "fourier-debris", "group": "debris", "material": "rock",
                            "y": [-60.0, 0.0], "size": {"distribution": "constant", "value": 4.0},
                            "D2": want[2], "D3": want[3], "D8": want[8], "vertices": 256,
                            "max_iterations": 30}, Where("<test>"))
    polys, _ = fd.generate(t, {"periodic_x": 100.0}, np.random.default_rng(5))
    assert len(polys) >= 200
    got = np.mean([fourier_descriptors(p, 8) for p in polys[:200]], axis=0)
    print("recovered D2, D3, D8:", got[2], got[3], got[8])
    for n, w in want.items():
        assert got[n] == pytest.approx(w, rel=0.1)


@pytest.mark.slow
def test_generators_paper_like_matrix_roughness_next_to_table2():
    t = validate_generator({"kind": "voronoi-matrix", "group": "grains", "material": "cobalt",
                            "y": [0.0, 20.0]}, Where("<test>"))
    polys, info = vm.generate(t, {"periodic_x": 200.0}, np.random.default_rng(0))
    x, z = profile(polys, 200.0, 0.05)
    m = moments(z)
    frac = bonded_fraction(polys, 0.01, 200.0, y_top=20.0)["fraction"]
    print("\n          " + "".join(f"{k:>9s}" for k in TABLE2))
    print("Table 2   " + "".join(f"{v:9.4f}" for v in TABLE2.values()))
    print("generated " + "".join(f"{m[k]:9.4f}" for k in TABLE2))
    print(f"bonded fraction {frac:.4f}, {len(polys)} grains")
    assert frac >= 0.95
    # same order of magnitude as the paper: a rough bottom of whole grains, a fraction of a grain
    assert 0.1 * TABLE2["Ra"] < m["Ra"] < 3 * TABLE2["Ra"]
