"""Load tables: the Python evaluator (hybrid/tables.py) and the kernels' (hybrid/kernels/tables.py)."""

import numpy as np
import pytest

from hybrid.kernels.tables import table_integral, table_value
from hybrid.tables import eval_table, table_arrays

ROWS = [[0.0, 0.0, None], [1.0, 2.0, None], [3.0, -2.0, None]]


def test_eval_table_interpolates_and_holds_the_ends():
    v, s = eval_table(ROWS, 0.5)
    assert v[0] == 1.0 and s[0] == 2.0 and np.isnan(v[1])
    v, s = eval_table(table_arrays(ROWS), 2.0)
    assert v[0] == 0.0 and s[0] == -2.0
    for t, want in ((-1.0, 0.0), (0.0, 0.0), (3.0, -2.0), (9.0, -2.0)):
        v, s = eval_table(ROWS, t)
        assert v[0] == want and s[0] == 0.0


def _flat(rows):
    return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])


def test_kernel_table_value_is_right_continuous_with_the_row_values():
    t, v = _flat(ROWS)
    assert table_value(t, v, 0, 3, 0.5) == (1.0, 2.0)
    assert table_value(t, v, 0, 3, 1.0) == (2.0, -2.0)  # at a row time: its value, the slope after
    assert table_value(t, v, 0, 3, 0.0) == (0.0, 0.0)
    assert table_value(t, v, 0, 3, 5.0) == (-2.0, 0.0)
    assert table_value(t, v, 1, 2, 0.0) == (2.0, 0.0)  # a table of one row is constant


def test_kernel_table_value_has_the_bits_of_numpy_interp():
    rng = np.random.default_rng(3)
    for _ in range(200):
        n = int(rng.integers(1, 6))
        t = np.cumsum(rng.uniform(0.01, 1.0, n))
        v = rng.normal(size=n)
        for x in (*rng.uniform(-0.5, t[-1] + 0.5, 5), *t):
            assert table_value(t, v, 0, n, x)[0] == np.interp(x, t, v)


def test_kernel_and_python_evaluators_agree_to_rounding():
    t, v = _flat(ROWS)
    for x in np.linspace(-1.0, 4.0, 41):
        assert table_value(t, v, 0, 3, x)[0] == pytest.approx(eval_table(ROWS, x)[0][0], abs=1e-15)


def test_kernel_table_integral_is_exact_across_rows():
    t, v = _flat(ROWS)
    # from -1 to 4: 0 (before), 1 (ramp up), 0 (ramp down, 2 -> -2), -2 (after)
    assert table_integral(t, v, 0, 3, -1.0, 4.0) == pytest.approx(-1.0, abs=1e-15)
    assert table_integral(t, v, 0, 3, 0.25, 0.75) == pytest.approx(0.5, abs=1e-15)
