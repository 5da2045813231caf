"""Fall-backs and the distance rise (qp_psdapf.analysis) on hand-made 1-D motions."""

from __future__ import annotations

import numpy as np
import pytest
from _metrics_helpers import DT, from_velocity, series_1d
from numpy.testing import assert_allclose

from qp_psdapf import analysis as mt

# --- fall-backs --------------------------------------------------------------------------


def fall_back_count(v: np.ndarray, goal: np.ndarray | None = None) -> int:
    """Fall-backs of a 1-D motion along x with the goal at the origin (distance = x)."""
    t = np.arange(len(v)) * DT
    ee = series_1d(from_velocity(v, DT))
    g = np.zeros_like(ee) if goal is None else goal
    return mt.fall_backs(t, ee, g)


def approach(duration: float, speed: float = 0.1) -> np.ndarray:
    return np.full(round(duration / DT), -speed)


def retreat(duration: float, speed: float) -> np.ndarray:
    return np.full(round(duration / DT), speed)


def test_quick_reversal_is_one_fall_back() -> None:
    v = np.concatenate([approach(1.0), retreat(0.1, 0.15), approach(1.0)])  # 1.5 cm in 0.1 s
    assert fall_back_count(v) == 1
    t = np.arange(len(v)) * DT
    onsets = mt.fall_back_onsets(t, series_1d(from_velocity(v, DT)), np.zeros((len(v), 3)))
    assert onsets.size == 1
    assert 1.0 < t[onsets[0]] <= 1.1 + 1e-9


def test_long_retreat_counts_once_not_once_per_tick() -> None:
    v = np.concatenate([approach(0.5), retreat(1.0, 0.1), approach(2.0)])  # 10 cm over 1 s
    assert fall_back_count(v) == 1


def test_jerky_retreat_counts_once() -> None:
    # fast (2 cm in 0.2 s), slow (2 mm in 0.15 s), fast: the rise over 0.2 s dips
    # under 1 cm in the middle but stays above the 5 mm release.
    v = np.concatenate(
        [approach(0.5), retreat(0.2, 0.1), retreat(0.15, 0.2 / 15), retreat(0.2, 0.1), approach(1)]
    )
    t = np.arange(len(v)) * DT
    ee = series_1d(from_velocity(v, DT))
    rise = mt.distance_rise(t, ee[:, 0])
    middle = rise[round(0.85 / DT) : round(0.9 / DT)]
    assert np.all((middle > mt.FALL_BACK_RELEASE) & (middle <= mt.FALL_BACK_RISE))
    assert fall_back_count(v) == 1


def test_two_retreats_separated_by_a_pause_or_progress_count_twice() -> None:
    pause = np.zeros(50)
    v = np.concatenate([approach(0.5), retreat(0.2, 0.1), pause, retreat(0.2, 0.1), approach(1)])
    assert fall_back_count(v) == 2
    v = np.concatenate([approach(0.5), retreat(0.2, 0.1), approach(0.3), retreat(0.2, 0.1)])
    assert fall_back_count(v) == 2


def test_slow_drift_away_is_not_a_fall_back() -> None:
    # 4 cm away over 1 s: far more than 1 cm in total, 8 mm in any 0.2 s
    v = np.concatenate([approach(0.5), retreat(1.0, 0.04), approach(1.0)])
    assert fall_back_count(v) == 0


def test_fall_back_threshold_and_window() -> None:
    assert fall_back_count(np.concatenate([approach(0.5), retreat(0.2, 0.045)])) == 0  # 9 mm
    assert fall_back_count(np.concatenate([approach(0.5), retreat(0.2, 0.055)])) == 1  # 11 mm
    # 11 mm over 0.25 s is 8.8 mm in any 0.2 s
    assert fall_back_count(np.concatenate([approach(0.5), retreat(0.25, 0.044)])) == 0


def test_goal_switch_is_not_a_fall_back() -> None:
    n1, n2 = 100, 150
    v = np.concatenate([approach(n1 * DT), approach(n2 * DT)])
    ee = series_1d(from_velocity(v, DT))
    goal = np.zeros((n1 + n2, 3))
    goal[n1:] = [-0.3, 0.0, 0.0]  # the place goal lies beyond: distance jumps by 30 cm
    t = np.arange(n1 + n2) * DT
    d = mt.distance_to_goal(ee, goal)
    assert d[n1] - d[n1 - 1] > 0.25
    assert_allclose(mt.goal_phases(goal), np.r_[np.zeros(n1), np.ones(n2)])
    assert mt.fall_backs(t, ee, goal) == 0
    # the reset does not blind it: a genuine reversal right after the switch still counts
    v2 = np.concatenate([approach(n1 * DT), retreat(0.2, 0.1), approach((n2 - 20) * DT)])
    ee2 = series_1d(from_velocity(v2, DT))
    assert mt.fall_backs(t, ee2, goal) == 1


def test_distance_rise_is_zero_on_approach_and_at_phase_starts() -> None:
    v = approach(1.0)
    t = np.arange(len(v)) * DT
    assert_allclose(mt.distance_rise(t, from_velocity(v, DT)), 0.0, atol=1e-15)
    d = np.r_[np.linspace(0.2, 0.1, 50), np.linspace(0.1, 0.3, 50)]
    phases = np.r_[np.zeros(60), np.ones(40)].astype(np.int64)
    r = mt.distance_rise(np.arange(100) * DT, d, phases)
    assert r[60] == 0.0
    assert r[59] == pytest.approx(d[59] - d[49])
    with pytest.raises(ValueError, match="strictly increasing"):
        mt.distance_rise(np.zeros(3), np.zeros(3))
