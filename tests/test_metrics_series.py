"""Jerk, speed, separation, goal outcome and the method's own series (qp_psdapf.analysis)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _metrics_helpers import DT, from_velocity, series_1d
from numpy.testing import assert_allclose

from qp_psdapf import analysis as mt
from qp_psdapf.human import Expression

# --- jerk and speed ----------------------------------------------------------------------


def test_rms_jerk_of_constant_velocity_is_zero() -> None:
    t = np.arange(200) * DT
    ee = np.array([0.3, 0.1, 0.8]) + t[:, None] * np.array([0.1, -0.2, 0.05])
    assert mt.rms_jerk(t, ee) == pytest.approx(0.0, abs=1e-6)


def test_rms_jerk_of_t_cubed_is_six() -> None:
    t = np.arange(100) * DT
    ee = np.column_stack([t**3, np.zeros_like(t), np.zeros_like(t)])
    assert mt.rms_jerk(t, ee) == pytest.approx(6.0, rel=1e-6)
    # exact for cubics at any sampling
    rng = np.random.default_rng(3)
    tu = np.cumsum(rng.uniform(0.005, 0.02, 100))
    assert mt.rms_jerk(tu, np.column_stack([tu**3, tu**3, tu**3])) == pytest.approx(
        6.0 * math.sqrt(3.0), rel=1e-5
    )
    assert math.isnan(mt.rms_jerk(t[:3], ee[:3]))
    # a velocity step of 0.1 m/s: Δ²x is one spike of 0.1 dt, so Δ³x/dt³ is the
    # pair ±0.1/dt² among the 97 stencils
    v = np.r_[np.zeros(50), np.full(50, 0.1)]
    x = series_1d(from_velocity(v, DT))
    spikes = np.array([1.0, -1.0]) * 0.1 / DT**2
    assert mt.rms_jerk(t, x) == pytest.approx(math.sqrt(np.sum(spikes**2) / 97))


def test_ee_speed_is_the_forward_difference() -> None:
    t = np.arange(5) * 0.5
    ee = series_1d(np.array([0.0, 0.1, 0.1, 0.4, 0.2]))
    assert_allclose(mt.ee_speed(t, ee), [0.2, 0.0, 0.6, 0.4, np.nan])


def test_mean_speed_normal_and_abnormal_split() -> None:
    n = 300
    expression = np.zeros(n, dtype=np.int64)
    attentive = np.ones(n, dtype=bool)
    expression[100:150] = Expression.SAD
    expression[150:180] = Expression.HAPPY
    attentive[220:250] = False  # neutral but looking away: abnormal too
    normal = (expression == 0) & attentive
    v = np.where(normal, 0.2, 0.05)
    t = np.arange(n) * DT
    ee = series_1d(from_velocity(v, DT))
    assert mt.mean_speed_normal(t, ee, expression, attentive) == pytest.approx(0.2)
    assert mt.mean_speed_abnormal(t, ee, expression, attentive) == pytest.approx(0.05)
    # no abnormal tick at all → NaN (not 0, and no warning)
    assert math.isnan(mt.mean_speed_abnormal(t, ee, np.zeros(n), np.ones(n, dtype=bool)))
    # surprise counts as abnormal as well
    assert not mt.normal_face([Expression.SURPRISE], [True])[0]


# --- separation thresholds ---------------------------------------------------------------


def test_time_below_dmin_and_protective() -> None:
    separation = np.array([0.10, 0.04, 0.03, 0.06, 0.049, 0.05, np.nan, 0.01])
    # strictly below; NaN never counts; each tick is one dt
    assert mt.time_below(separation, 0.05, 0.01) == pytest.approx(0.04)
    protective = np.array([0.05, 0.05, 0.02, 0.08, 0.04, 0.06, 0.1, np.nan])
    assert mt.time_below(separation, protective, 0.02) == pytest.approx(0.02 * 3)
    assert mt.min_separation(separation) == pytest.approx(0.01)
    assert math.isnan(mt.min_separation([np.nan, np.nan]))


# --- goal outcome ------------------------------------------------------------------------


def test_success_and_time_to_goal_in_the_last_phase_only() -> None:
    pick, place = np.array([0.5, 0.0, 0.8]), np.array([0.5, 0.3, 0.8])
    n = 200
    t = 2.0 + np.arange(n) * DT  # the episode clock need not start at 0
    ee = np.zeros((n, 3))
    goal = np.zeros((n, 3))
    # phase 1 (ticks 0..99): goal = pick; the gripper passes through the place point,
    # then reaches the pick point: neither is reaching the final goal
    goal[:100] = pick
    ee[:50] = place
    ee[50:100] = pick
    # phase 2: goal = place; the gripper comes within 5 mm at tick 150
    goal[100:] = place
    ee[100:150] = place + np.array([0.0, 0.0, 0.05])
    ee[150:] = place + np.array([0.0, 0.0, 0.005])
    out = mt.goal_outcome(t, ee, goal, tolerance=0.01)
    assert out.success
    assert out.tick == 150
    assert out.time_to_goal == pytest.approx(1.5)
    never = mt.goal_outcome(t, ee, goal, tolerance=0.001)
    assert not never.success
    assert math.isnan(never.time_to_goal)


def test_a_method_stuck_on_an_earlier_goal_fails() -> None:
    pick, place = np.array([0.5, 0.0, 0.8]), np.array([0.5, 0.3, 0.8])
    n = 100
    t = np.arange(n) * DT
    goal = np.tile(pick, (n, 1))  # the episode ended before the goal switched to place
    ee = np.tile(pick, (n, 1))  # at the pick point all along
    assert mt.goal_outcome(t, ee, goal, tolerance=0.01).success  # without the task's goals
    stuck = mt.goal_outcome(t, ee, goal, tolerance=0.01, final_goal=place)
    assert not stuck.success
    assert math.isnan(stuck.time_to_goal)
    assert mt.goal_outcome(t, ee, goal, tolerance=0.01, final_goal=pick).success


# --- the method's own series -------------------------------------------------------------


def test_min_step_ticks_and_fallbacks() -> None:
    assert mt.min_step([0.05, np.nan, 0.02, 0.03]) == pytest.approx(0.02)
    assert math.isnan(mt.min_step([np.nan]))
    ticks = np.arange(1, 101, dtype=float)
    assert mt.tick_percentile(ticks, 50) == pytest.approx(50.5)
    assert mt.tick_percentile(ticks, 99) == pytest.approx(99.01)
    assert mt.qp_fallbacks([False, True, True, False, True]) == 3
