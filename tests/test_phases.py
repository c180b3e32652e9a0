"""The wear-phase detector (hybrid.phases) on synthetic h_w(t) curves."""

import numpy as np
import pytest

from hybrid.phases import detect_phases, piecewise_fit

T = np.linspace(0.0, 10.0, 201)


def test_phases_three_phase_curve_with_noise():
    """Run-in to 2 µs (rate 0.025), steady to 7 µs (rate 1), plateau (rate 0.08), noise
    0.02 µm: every phase found within one sample spacing, the rate within 1 %."""
    h = np.interp(T, [0, 2, 7, 10], [0, 0.05, 5.05, 5.3])
    h += 0.02 * np.random.default_rng(1).standard_normal(len(T))
    ph = detect_phases(T, h)
    dt = T[1] - T[0]
    assert ph["run_in"][0] == 0.0 and abs(ph["run_in"][1] - 2.0) <= dt
    assert abs(ph["steady"][0] - 2.0) <= dt and abs(ph["steady"][1] - 7.0) <= dt
    assert abs(ph["plateau"][0] - 7.0) <= dt and ph["plateau"][1] == 10.0
    assert ph["rate"] == pytest.approx(1.0, rel=0.01)
    assert ph["notes"] == []


def test_phases_straight_line_is_all_steady():
    ph = detect_phases(T, 0.3 * T + 0.1)
    assert ph["run_in"] is None and ph["plateau"] is None
    assert ph["steady"] == (0.0, 10.0)
    assert ph["rate"] == pytest.approx(0.3, rel=1e-9)
    assert any("run-in not detected" in n for n in ph["notes"])
    assert any("plateau not detected" in n for n in ph["notes"])


def test_phases_run_too_short_for_the_plateau():
    """Run-in to 3 µs, then steady wear to the end: no plateau, said so."""
    ph = detect_phases(T, np.interp(T, [0, 3, 10], [0, 0.05, 7.05]))
    assert ph["run_in"] == (0.0, pytest.approx(3.0))
    assert ph["plateau"] is None and any("plateau not detected" in n for n in ph["notes"])
    assert ph["steady"] == (pytest.approx(3.0), 10.0)
    assert ph["rate"] == pytest.approx(1.0, rel=1e-9)


def test_phases_nothing_without_wear():
    for h in (np.zeros_like(T), -0.1 * T):
        ph = detect_phases(T, h)
        assert ph["steady"] is None and ph["rate"] is None and ph["notes"]


def test_phases_fit_recovers_breakpoints_exactly():
    h = np.interp(T, [0, 4, 6, 10], [1.0, 1.2, 3.2, 3.0])
    bps, slopes, sse = piecewise_fit(T, h, 2)
    assert bps == [pytest.approx(4.0), pytest.approx(6.0)]
    assert slopes == [pytest.approx(0.05), pytest.approx(1.0), pytest.approx(-0.05)]
    assert sse < 1e-20
