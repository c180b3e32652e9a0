"""Roughness profile and moments on analytic profiles (PHYSICS.md section 6)."""

import numpy as np
import pytest

from hybrid.roughness import moments, profile


def test_moments_sine_exact():
    a = 0.7
    x = np.arange(100000) / 100000 * 4.0  # four whole periods
    m = moments(3.0 + a * np.sin(2 * np.pi * x))
    assert m["Ra"] == pytest.approx(2 * a / np.pi, rel=1e-6)
    assert m["Rq"] == pytest.approx(a / np.sqrt(2), rel=1e-6)
    assert abs(m["Rsk"]) < 1e-6
    assert m["Rku"] == pytest.approx(1.5, abs=1e-6)


def test_moments_square_wave():
    a = 0.4
    z = np.where(np.arange(1000) % 100 < 50, a, -a)
    m = moments(z)
    assert m["Ra"] == pytest.approx(a, rel=1e-12)
    assert m["Rq"] == pytest.approx(a, rel=1e-12)
    assert abs(m["Rsk"]) < 1e-12
    assert m["Rku"] == pytest.approx(1.0, rel=1e-12)


def test_moments_asymmetric_square_wave_skew():
    # high a fraction p of the time: two-point distribution, skewness (1 - 2p) / sqrt(p (1 - p))
    p = 0.2
    z = np.where(np.arange(1000) % 10 < 2, 1.0, 0.0)
    m = moments(z)
    assert m["Rq"] == pytest.approx(np.sqrt(p * (1 - p)), rel=1e-12)
    assert m["Rsk"] == pytest.approx((1 - 2 * p) / np.sqrt(p * (1 - p)), rel=1e-12)
    assert m["Rku"] == pytest.approx((1 - 3 * p + 3 * p * p) / (p * (1 - p)), rel=1e-12)


def test_moments_gaussian_random_profile_statistics():
    rng = np.random.default_rng(12)
    n, lc = 2 ** 18, 16.0  # samples, correlation length in samples
    k = np.fft.rfftfreq(n)
    amp = np.exp(-((np.pi * k * lc) ** 2) / 4)  # Gaussian autocorrelation of length lc
    spec = amp * (rng.normal(size=k.size) + 1j * rng.normal(size=k.size))
    z = np.fft.irfft(spec, n)
    m = moments(z)
    n_eff = n / lc
    assert abs(m["Rsk"]) < 3 * np.sqrt(6 / n_eff)
    assert abs(m["Rku"] - 3) < 3 * np.sqrt(24 / n_eff)
    assert m["Ra"] / m["Rq"] == pytest.approx(np.sqrt(2 / np.pi), rel=0.02)


def test_moments_flat_profile_has_undefined_shape_moments():
    m = moments(np.full(50, 2.0))
    assert m["Ra"] == 0.0 and m["Rq"] == 0.0
    assert np.isnan(m["Rsk"]) and np.isnan(m["Rku"])


def test_profile_sine_polygon_recovers_moments():
    # a periodic body whose lower boundary is y = -A sin(2 pi x / L) (so z = +A sin), 4000 edges
    L, a, n = 10.0, 0.3, 4000
    xb = np.arange(n + 1) / n * L
    bottom = np.column_stack([xb, -a * np.sin(2 * np.pi * xb / L)])
    poly = np.vstack([bottom, [[L, 2.0], [0.0, 2.0]]])
    x, z = profile([poly], L, 0.001)
    assert x.size == 10000 and x[1] - x[0] == pytest.approx(0.001)
    np.testing.assert_allclose(z, a * np.sin(2 * np.pi * x / L), atol=1e-6)
    m = moments(z)
    assert m["Ra"] == pytest.approx(2 * a / np.pi, rel=1e-5)
    assert m["Rku"] == pytest.approx(1.5, abs=1e-5)


def test_profile_square_wave_of_blocks_and_periodic_wrap():
    # blocks of width 1 alternating heights, the last one straddling the seam x = L
    L = 4.0
    polys = [
        np.array([[-0.5, 0.0], [0.5, 0.0], [0.5, 3.0], [-0.5, 3.0]]),  # x in [3.5, 4) U [0, 0.5)
        np.array([[0.5, -1.0], [1.5, -1.0], [1.5, 3.0], [0.5, 3.0]]),
        np.array([[1.5, 0.0], [2.5, 0.0], [2.5, 3.0], [1.5, 3.0]]),
        np.array([[2.5, -1.0], [3.5, -1.0], [3.5, 3.0], [2.5, 3.0]]),
    ]
    x, z = profile(polys, L, 0.01)
    inside = np.abs(np.mod(x - 0.5, 1.0)) > 1e-9  # away from the block edges
    expect = np.where(np.mod(np.floor(x - 0.5), 2) == 0, 1.0, 0.0)
    np.testing.assert_allclose(z[inside], expect[inside])
    m = moments(z)
    assert m["Rku"] == pytest.approx(1.0, abs=1e-3)


def test_profile_top_side_and_holes():
    sq = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.5], [0.0, 1.5]])
    x, z = profile([sq], 2.0, 0.1, side="top")
    np.testing.assert_allclose(z, 1.5)
    with pytest.raises(ValueError):
        profile([sq], 3.0, 0.1)
