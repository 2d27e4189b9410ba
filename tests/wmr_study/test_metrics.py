"""Tracking-error statistics on arrays with known answers."""
import math

import numpy as np
import pytest

from wmr_study.metrics import error_stats, loglog_slope, tracking_error


def _poses(xy):
    xy = np.asarray(xy, dtype=float)
    return np.column_stack([xy, np.zeros(len(xy))])


def test_error_is_reference_minus_robot():
    ref = _poses([[1.0, 2.0], [3.0, 4.0]])
    plant = _poses([[0.5, 2.5], [3.0, 3.0]])
    ex, ey = tracking_error(ref, plant)
    assert ex.tolist() == [0.5, 0.0]
    assert ey.tolist() == [-0.5, 1.0]


def test_max_and_rms_of_known_errors():
    ref = np.zeros((3, 3))
    plant = _poses([[0.0, -1.0], [-3.0, 2.0], [4.0, -2.0]])   # e = -plant
    s = error_stats(ref, plant)
    assert s.max_x == 4.0 and s.max_y == 2.0
    assert s.rms_x == pytest.approx(math.sqrt(25.0 / 3.0), rel=1e-12)
    assert s.rms_y == pytest.approx(math.sqrt(9.0 / 3.0), rel=1e-12)
    assert s.n == 3
    mm = s.as_mm()
    assert mm["max_x"] == pytest.approx(4000.0) and mm["rms_y"] == pytest.approx(1000 * math.sqrt(3))


def test_sine_error_rms_is_amplitude_over_root_two():
    t = np.linspace(0.0, 2 * np.pi, 100001)
    ref = np.column_stack([0.003 * np.sin(t), 0.002 * np.cos(t), t])
    s = error_stats(ref, np.zeros_like(ref))
    assert s.max_x == pytest.approx(0.003, rel=1e-9)
    assert s.rms_x == pytest.approx(0.003 / math.sqrt(2), rel=1e-4)
    assert s.rms_y == pytest.approx(0.002 / math.sqrt(2), rel=1e-4)


def test_non_finite_samples_are_left_out():
    ref = np.zeros((4, 3))
    plant = _poses([[1.0, 1.0], [np.nan, 2.0], [-2.0, np.inf], [0.0, 0.0]])
    s = error_stats(ref, plant)
    assert s.max_x == 2.0 and s.max_y == 2.0
    assert s.n == 2                       # rows with both errors finite
    empty = error_stats(np.zeros((2, 3)), np.full((2, 3), np.nan))
    assert math.isnan(empty.max_x) and empty.n == 0


def test_mismatched_arrays_are_refused():
    with pytest.raises(ValueError, match="equal length"):
        tracking_error(np.zeros((3, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError):
        tracking_error(np.zeros(3), np.zeros(3))


def test_loglog_slope():
    h = np.array([1e-3, 5e-4, 2.5e-4])
    assert loglog_slope(h, 7.0 * h) == pytest.approx(1.0, abs=1e-12)
    assert loglog_slope(h, 3.0 * h ** 3) == pytest.approx(3.0, abs=1e-12)
    assert loglog_slope(h, [2.0, 2.0, 2.0]) == pytest.approx(0.0, abs=1e-12)
    assert math.isnan(loglog_slope(h, [1.0, np.nan, 0.0]))
