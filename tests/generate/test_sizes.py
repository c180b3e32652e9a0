"""Size distributions: quantiles invert the CDF, stratified draws match the moments."""

import numpy as np
import pytest

from hybrid.case.check import Where
from hybrid.generate.sizes import (
    cdf,
    mean_size,
    normalize_size,
    quantile,
    stratified_sizes,
)

SIZE = Where("<test>", "generators[0].size")


@pytest.mark.parametrize(
    "spec",
    [
        {"distribution": "lognormal", "mean": 2.3, "cv": 0.4},
        {"distribution": "lognormal", "median": 10.0, "sigma": 0.5},
        {"distribution": "bimodal", "modes": [2.0, 20.0], "weights": [0.3, 0.7]},
        {"distribution": "table", "sizes": [1.0, 5.0, 10.0, 100.0], "passing": [0.0, 0.3, 0.5, 1.0]},
    ],
)
def test_sizes_quantile_inverts_cdf(spec):
    s = normalize_size(spec, SIZE, 0.3)
    p = np.linspace(0.01, 0.99, 50)
    np.testing.assert_allclose(cdf(s, quantile(s, p)), p, atol=1e-6)


def test_sizes_lognormal_mean_and_cv():
    s = normalize_size({"mean": 2.3, "cv": 0.4}, SIZE, 0.3)
    d = stratified_sizes(s, 4000, np.random.default_rng(0))
    assert d.mean() == pytest.approx(2.3, rel=0.01)
    assert d.std() / d.mean() == pytest.approx(0.4, rel=0.03)
    assert mean_size(s) == pytest.approx(2.3, rel=1e-3)


def test_sizes_default_cv_used_when_absent():
    s = normalize_size({"mean": 1.0}, SIZE, 0.25)
    assert s["sigma"] == pytest.approx(np.sqrt(np.log1p(0.25 ** 2)))
