"""fourier-debris: no overlap at t = 0, inside the layer, sizes, solid fraction, descriptors."""

import numpy as np
import pytest

from hybrid.case.check import Where
from hybrid.generate import expand, validate_generator
from hybrid.generate import fourier_debris as fd
from hybrid.generate.metrics import (
    equivalent_diameters,
    fourier_descriptors,
    overlapping_pairs,
)
from hybrid.geometry import polygon_area

L = 100.0
RUN = {"periodic_x": L, "seed": 0}


def table(**kw):
    return validate_generator({"kind": "fourier-debris", "group": "debris", "material": "rock",
                               "y": [-27.0, -2.0], **kw}, Where("t.toml", "generators[1]"))


@pytest.fixture(scope="module")
def sample():
    t = table(size={"distribution": "lognormal", "median": 5.0, "cv": 0.3})
    polys, info = fd.generate(t, RUN, np.random.default_rng(2))
    return t, polys, info


def test_fourier_debris_no_overlap_at_t0_and_inside_layer(sample):
    _, polys, _ = sample
    assert len(polys) > 30
    assert overlapping_pairs(polys, period=L) == []
    allv = np.concatenate(polys)
    assert allv[:, 1].min() > -27.0 and allv[:, 1].max() < -2.0


def test_fourier_debris_overlap_check_can_fail(sample):
    _, polys, _ = sample
    moved = list(polys)
    moved[1] = polys[0] + [0.3, 0.2]
    assert (0, 1) in overlapping_pairs(moved, period=L)
    # and across the periodic seam
    p = polys[0] - [polys[0][:, 0].min(), 0.0]  # touching x = 0 from the right
    q = p + [L - 0.5, 0.0]  # its image straddles x = L
    assert overlapping_pairs([p, q], period=L) == [(0, 1)]
    assert overlapping_pairs([p, q], period=None) == []


def test_fourier_debris_sizes_and_solid_fraction(sample):
    t, polys, info = sample
    d = equivalent_diameters(polys)
    assert np.median(d) == pytest.approx(5.0, rel=0.1)
    assert info["solid_fraction"] == pytest.approx(t["solid_fraction"], abs=0.05)
    assert info["shrunk"] <= 0.25 * len(polys)
    for p in polys:
        assert polygon_area(p) > 0


def test_fourier_debris_bodies_deterministic_and_rigid_by_default():
    t = table(size={"distribution": "constant", "value": 6.0}, max_iterations=40)
    a = expand(t, RUN, np.random.default_rng(9))
    assert a == expand(t, RUN, np.random.default_rng(9))
    assert a != expand(t, RUN, np.random.default_rng(10))
    assert a[0]["model"] == "rigid" and a[0]["name"] == "debris_00000" and a[0]["group"] == "debris"


def test_fourier_debris_contour_spectrum_is_the_prescribed_one():
    t = table(D2=0.2, D3=0.05, D8=0.02, a=-1.5, b=-2.5, n_max=32)
    d = fd.spectrum(t)
    assert d[0] == 1 and d[1] == 0 and d[2] == 0.2 and d[3] == 0.05 and d[8] == 0.02
    assert d[6] == pytest.approx(0.05 * 2 ** -1.5) and d[16] == pytest.approx(0.02 * 2 ** -2.5)
    ph = np.random.default_rng(0).uniform(0, 2 * np.pi, d.size)
    theta, r = fd.unit_contour(d, ph, 256)
    c = np.fft.rfft(r) / 256
    np.testing.assert_allclose(2 * np.abs(c[2:33]), d[2:33], atol=1e-12)


def test_fourier_debris_generated_contours_recover_descriptors():
    t = table(size={"distribution": "constant", "value": 5.0}, vertices=256, D2=0.15, D3=0.07, D8=0.03,
              max_iterations=40)
    polys, _ = fd.generate(t, RUN, np.random.default_rng(4))
    got = np.mean([fourier_descriptors(p, 8) for p in polys], axis=0)
    for n, want in ((2, 0.15), (3, 0.07), (8, 0.03)):
        assert got[n] == pytest.approx(want, rel=0.1)


def test_fourier_debris_fixed_orientation_rotates_the_same_shapes():
    kw = dict(size={"distribution": "constant", "value": 5.0}, solid_fraction=0.2, vertices=96, max_iterations=40)
    p0, i0 = fd.generate(table(orientation=0.0, **kw), RUN, np.random.default_rng(1))
    p1, i1 = fd.generate(table(orientation=np.pi / 2, **kw), RUN, np.random.default_rng(1))
    assert i0["shrunk"] == 0 and i1["shrunk"] == 0
    rot = np.array([[0.0, -1.0], [1.0, 0.0]])
    for a, b in zip(p0, p1):
        np.testing.assert_allclose((a - a.mean(0)) @ rot.T, b - b.mean(0), atol=1e-9)
