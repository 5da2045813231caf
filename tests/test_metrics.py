"""Episode metrics (qp_psdapf.analysis) on hand-made paths and series, and metrics.csv I/O."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose

from qp_psdapf import analysis as mt
from qp_psdapf.core.exceptions import InputFileError
from qp_psdapf.human import Expression
from qp_psdapf.sim.log import EpisodeLog

DEG45 = math.radians(45.0)

# --- helpers -----------------------------------------------------------------------------


def make_log(ee: np.ndarray, dt: float = 0.01, **overrides: Any) -> EpisodeLog:
    """An EpisodeLog around a gripper path, every other series at a harmless default."""
    n = len(ee)
    meta = {
        "scenario": "facial",
        "seed": 7,
        "method": "qp_psdapf",
        "dt": dt,
        "d_min": 0.05,
        "goal_tolerance": 0.01,
    }
    meta.update(overrides.pop("meta", {}))
    values: dict[str, Any] = {
        "t": np.arange(n) * dt,
        "q": np.zeros((n, 8)),
        "ee": np.asarray(ee, dtype=float),
        "goal": np.tile(ee[-1], (n, 1)),
        "hand": np.tile([0.6, -0.2, 0.8], (n, 1)),
        "hand_measured": np.tile([0.6, -0.2, 0.8], (n, 1)),
        "predicted_hand": np.full((n, 3), np.nan),
        "head": np.tile([0.9, 0.0, 1.4], (n, 1)),
        "separation": np.full(n, 0.3),
        "protective": np.full(n, 0.1),
        "face_valid": np.ones(n, dtype=bool),
        "expression": np.zeros(n, dtype=np.int64),
        "true_expression": np.zeros(n, dtype=np.int64),
        "true_attentive": np.ones(n, dtype=bool),
        "e_x": np.zeros(n, dtype=np.int64),
        "attention": np.zeros(n, dtype=np.int64),
        "turn_angle": np.zeros(n),
        "speed": np.full(n, 0.2),
        "velocity_scale": np.ones(n),
        "step_size": np.full(n, 0.05),
        "slack": np.zeros(n),
        "elastic": np.zeros(n, dtype=bool),
        "active": np.zeros(n, dtype=np.int64),
        "fallback": np.zeros(n, dtype=bool),
        "tick_us": np.full(n, 50.0),
        "qvel": np.zeros((n, 8)),
        "reference": np.zeros((n, 8)),
        "elbow": np.tile([0.86, -0.2, 0.8], (n, 1)),
        "hand_measured_t": np.arange(n) * dt,
        "hand_velocity_measured": np.zeros((n, 3)),
        "closing_speed": np.zeros(n),
    }
    values.update(overrides)
    return EpisodeLog(**values, meta=meta)


def polygon_path(corners: list[list[float]], points_per_edge: int, start: float) -> np.ndarray:
    """A closed polygon traversed once, starting (and ending) ``start`` of the way along edge 0.

    Every edge is sampled with ``points_per_edge`` points including its corners, so the
    corners are vertices of the path at any density.
    """
    c = np.asarray(corners, dtype=float)
    k = len(c)
    u = np.linspace(0.0, 1.0, points_per_edge)[:, None]

    def edge(a: np.ndarray, b: np.ndarray, frac: np.ndarray) -> np.ndarray:
        return np.asarray(a + frac * (b - a))

    first = edge(c[0], c[1], np.array([[start]]))
    parts = [first, edge(first[0], c[1], u)]  # the rest of edge 0
    parts += [edge(c[i], c[(i + 1) % k], u) for i in range(1, k)]  # the full edges
    parts.append(edge(c[0], first[0], u))  # back along edge 0 to the start
    path = np.vstack(parts)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-15])
    return path[keep]


SQUARE = [[0.0, 0.0, 0.8], [0.1, 0.0, 0.8], [0.1, 0.1, 0.8], [0.0, 0.1, 0.8]]
TRIANGLE = [[0.0, 0.0, 0.8], [0.1, 0.0, 0.8], [0.05, 0.05 * math.sqrt(3), 0.8]]


def line_path(n: int, length: float = 0.3) -> np.ndarray:
    s = np.linspace(0.0, length, n)[:, None]
    return np.array([0.3, -0.1, 0.7]) + s * np.array([0.6, 0.8, 0.0])


def series_1d(positions: np.ndarray) -> np.ndarray:
    """A path along x with the goal at the origin: distance to goal = x."""
    x = np.asarray(positions, dtype=float)
    return np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])


def from_velocity(v: np.ndarray, dt: float, x0: float = 0.5) -> np.ndarray:
    """Positions x_k with x_{k+1} = x_k + v_k dt."""
    return x0 + np.concatenate([[0.0], np.cumsum(v[:-1]) * dt])


# --- sharp turns -------------------------------------------------------------------------


@pytest.mark.parametrize("points_per_edge", [2, 3, 7, 41, 333, 2000])
@pytest.mark.parametrize("start", [0.5, 0.27, 0.813])
def test_square_has_four_sharp_turns_at_any_density(points_per_edge: int, start: float) -> None:
    path = polygon_path(SQUARE, points_per_edge, start)
    assert mt.sharp_turns(path) == 4


def test_square_started_at_a_corner_has_three() -> None:
    # The ends of a path are not vertices: the start/end corner has no turn.
    path = polygon_path(SQUARE, 50, 0.0)
    assert mt.sharp_turns(path) == 3


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_square_with_noise_below_the_step_still_has_four(seed: int) -> None:
    rng = np.random.default_rng(seed)
    path = polygon_path(SQUARE, 4000, 0.5 + 0.3 * rng.random())  # 25 µm spacing
    noisy = path + rng.uniform(-5e-4, 5e-4, path.shape)
    # The jitter dominates the polyline's own arc length (arc-length resampling
    # would see a random walk); the distance-gated resampling must not.
    assert mt.path_length(noisy) > 5 * mt.path_length(path)
    assert mt.sharp_turns(noisy) == 4


def test_straight_line_has_none_clean_or_noisy() -> None:
    assert mt.sharp_turns(line_path(2)) == 0
    assert mt.sharp_turns(line_path(5000)) == 0
    rng = np.random.default_rng(5)
    noisy = line_path(5000) + rng.uniform(-5e-4, 5e-4, (5000, 3))
    assert mt.sharp_turns(noisy) == 0


def test_circle_of_five_centimetres_has_none_but_a_tight_turn_counts() -> None:
    a = np.linspace(0.0, 2.0 * math.pi, 2000)
    circle = np.column_stack([0.05 * np.cos(a), 0.05 * np.sin(a), np.zeros_like(a)])
    angles = mt.turning_angles(mt.resample_path(circle))
    assert_allclose(angles, 0.1, atol=2e-3)  # 5 mm chord on r = 5 cm: 0.1 rad per vertex
    assert mt.sharp_turns(circle) == 0
    # a radius of 5 mm turns 1 rad (57°) per 5 mm chord: one long sharp turn, counted once
    small = circle / 10.0 + np.array([0.2, 0.0, 0.0])
    lead_in = np.column_stack([np.linspace(0.0, 0.2 + 0.005, 50), np.zeros(50), np.zeros(50)])
    assert mt.sharp_turns(np.vstack([lead_in, small])) == 1


def test_triangle_corners_split_over_two_vertices_count_once() -> None:
    # 120° turns: a chord that cuts a corner splits it into two angles that can
    # both exceed 45°. The count is by runs, so each corner counts once.
    split_found = False
    for start in np.linspace(0.3, 0.7, 9):
        path = polygon_path(TRIANGLE, 200, float(start))
        over = mt.turning_angles(mt.resample_path(path)) > DEG45
        split_found |= bool(np.any(over[1:] & over[:-1]))
        assert mt.sharp_turns(path) == 3
    assert split_found, "no offset straddled a corner: the test would not test the merge"


def test_hairpin_is_one_turn_and_zigzag_counts_each_corner() -> None:
    out = line_path(100, 0.1)
    assert mt.sharp_turns(np.vstack([out, out[::-1]])) == 1
    # zigzag: 5 legs of 3 cm at ±60° → 4 corners of 120°
    legs = [np.array([0.0, 0.0, 0.0])]
    for i in range(5):
        angle = math.radians(60.0 if i % 2 == 0 else -60.0)
        legs.append(legs[-1] + 0.03 * np.array([math.cos(angle), math.sin(angle), 0.0]))
    assert mt.sharp_turns(np.array(legs)) == 4


def test_sharp_turns_per_phase_drops_the_turn_at_a_goal_switch() -> None:
    # to the pick point along x, then to the place point along y: one 90° corner
    to_pick = np.column_stack([np.linspace(0, 0.1, 50), np.zeros(50), np.zeros(50)])
    to_place = np.column_stack([np.full(50, 0.1), np.linspace(0, 0.1, 50), np.zeros(50)])
    path = np.vstack([to_pick, to_place])
    phases = np.r_[np.zeros(50), np.ones(50)]
    assert mt.sharp_turns(path) == 1
    assert mt.sharp_turns(path, phases=phases) == 0
    with pytest.raises(ValueError, match="phases"):
        mt.sharp_turns(path, phases=phases[:10])


def test_resample_path_points_are_one_step_apart() -> None:
    path = polygon_path(SQUARE, 37, 0.4)
    r = mt.resample_path(path)
    assert_allclose(np.linalg.norm(np.diff(r, axis=0), axis=1), mt.SHARP_TURN_STEP, rtol=1e-9)
    assert len(r) == pytest.approx(0.4 / mt.SHARP_TURN_STEP, abs=3)  # corners cut a little
    # on a straight line: exactly every 5 mm of arc length, the last partial one dropped
    line = mt.resample_path(line_path(7, 0.0123))
    assert len(line) == 3
    assert_allclose(line[1] - line[0], 0.005 * np.array([0.6, 0.8, 0.0]), atol=1e-12)
    # a robot holding still with jitter below 5 mm has no segment at all
    rng = np.random.default_rng(0)
    assert len(mt.resample_path(rng.uniform(-1e-3, 1e-3, (3000, 3)))) == 1
    # 2-D paths and NaN rows
    assert mt.sharp_turns(polygon_path(SQUARE, 9, 0.5)[:, :2]) == 4
    with_nan = polygon_path(SQUARE, 20, 0.5)
    with_nan[10] = np.nan
    assert mt.sharp_turns(with_nan) == 4
    with pytest.raises(ValueError):
        mt.resample_path(line_path(5), step=0.0)


def test_path_length() -> None:
    assert mt.path_length(polygon_path(SQUARE, 13, 0.5)) == pytest.approx(0.4)
    assert mt.path_length(line_path(1)) == 0.0


# --- fall-backs --------------------------------------------------------------------------

DT = 0.01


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


# --- one episode -------------------------------------------------------------------------


def episode_log() -> EpisodeLog:
    n = 200
    path = line_path(n, 0.3)
    separation = np.full(n, 0.2)
    separation[50:60] = 0.04  # 10 ticks below d_min
    protective = np.full(n, 0.1)  # 10 ticks below the protective distance too, + 5 more
    separation[60:65] = 0.08
    true_expression = np.zeros(n, dtype=np.int64)
    true_expression[100:] = Expression.SURPRISE
    fallback = np.zeros(n, dtype=bool)
    fallback[[3, 4]] = True
    return make_log(
        path,
        separation=separation,
        protective=protective,
        true_expression=true_expression,
        fallback=fallback,
        step_size=np.linspace(0.05, 0.02, n),
    )


def test_episode_metrics_row() -> None:
    row = mt.episode_metrics(episode_log())
    assert tuple(row) == mt.METRICS_COLUMNS
    assert mt.METRICS_COLUMNS[:4] == ("scenario", "seed", "method", "success")
    assert len(mt.METRICS_COLUMNS) == 22
    assert mt.METRICS_COLUMNS[-2:] == ("near_abnormal_s", "near_abnormal_mean_speed")
    assert (row["scenario"], row["seed"], row["method"]) == ("facial", 7, "qp_psdapf")
    assert row["success"] is True
    # the goal is the last point; within 1 cm from the tick ~1 cm before it
    assert row["time_to_goal_s"] == pytest.approx(1.92, abs=0.011)
    assert row["min_separation_m"] == pytest.approx(0.04)
    assert row["below_dmin_s"] == pytest.approx(0.10)
    assert row["below_protective_s"] == pytest.approx(0.15)
    assert row["path_length_m"] == pytest.approx(0.3)
    assert row["sharp_turns"] == 0
    assert row["fall_backs"] == 0
    assert row["rms_jerk"] == pytest.approx(0.0, abs=1e-6)
    speed = 0.3 / 199 / 0.01
    assert row["mean_speed_normal"] == pytest.approx(speed)
    assert row["mean_speed_abnormal"] == pytest.approx(speed)
    assert row["min_step"] == pytest.approx(0.02)
    assert row["tick_median_us"] == pytest.approx(50.0)
    assert row["tick_p99_us"] == pytest.approx(50.0)
    assert row["qp_fallbacks"] == 2
    assert row["avoidable"] == "unknown"  # below d_min, oracle not run
    assert row["contact_closing_speed"] == 0.0
    for name, kind in mt.METRICS_TYPES.items():
        assert isinstance(row[name], kind), name


def test_contact_closing_speed_is_taken_at_the_smallest_separation_below_dmin() -> None:
    separation = np.array([0.3, 0.06, 0.04, 0.02, 0.03, 0.2])
    closing = np.array([0.5, 0.4, 0.1, -0.3, 0.2, 0.0])
    assert mt.contact_closing_speed(separation, closing, 0.05) == pytest.approx(-0.3)
    # the floor held: no value
    assert math.isnan(mt.contact_closing_speed(separation + 0.1, closing, 0.05))
    assert math.isnan(mt.contact_closing_speed(np.full(3, np.nan), np.zeros(3), 0.05))
    with pytest.raises(ValueError):
        mt.contact_closing_speed(separation, closing[:3], 0.05)


def test_avoidable_column_follows_the_verdict_and_the_floor() -> None:
    below = episode_log()  # goes to 0.04 m
    assert mt.episode_metrics(below, True)["avoidable"] == "true"
    assert mt.episode_metrics(below, False)["avoidable"] == "false"
    assert mt.episode_metrics(below)["avoidable"] == "unknown"
    held = episode_log()
    held.separation = np.full(len(below.t), 0.3)
    row = mt.episode_metrics(held, True)
    assert row["avoidable"] == ""
    assert math.isnan(row["contact_closing_speed"])


def test_empty_cells_when_the_floor_held_round_trip(tmp_path: Path) -> None:
    log = episode_log()
    log.separation = np.full(len(log.t), 0.3)
    held = mt.episode_metrics(log)
    path = mt.write_metrics_csv([held], tmp_path / "m.csv")
    header, line = path.read_text().splitlines()
    cells = dict(zip(header.split(","), line.split(","), strict=True))
    assert cells["avoidable"] == "" and cells["contact_closing_speed"] == ""
    back = mt.read_metrics_csv(path)[0]
    assert back["avoidable"] == "" and math.isnan(back["contact_closing_speed"])
    with pytest.raises(ValueError, match="avoidable"):
        mt.write_metrics_csv([dict(held, avoidable="maybe")], tmp_path / "bad.csv")


def test_episode_metrics_needs_the_meta_it_uses() -> None:
    log = episode_log()
    del log.meta["goal_tolerance"]
    with pytest.raises(ValueError, match="goal_tolerance"):
        mt.episode_metrics(log)


# --- metrics.csv -------------------------------------------------------------------------


def sample_rows() -> list[dict[str, Any]]:
    a = mt.episode_metrics(episode_log())
    b = dict(a, method="sdapf", success=False, time_to_goal_s=math.nan, rms_jerk=0.1 + 0.2)
    c = dict(a, scenario='odd, "quoted" name', seed=2**63 - 25, min_separation_m=-1e-17)
    c["tick_p99_us"] = math.inf
    return [a, b, c]


def same(x: Any, y: Any) -> bool:
    if isinstance(x, float) and math.isnan(x):
        return isinstance(y, float) and math.isnan(y)
    return bool(x == y) and type(x) is type(y)


def test_csv_round_trip_exact(tmp_path: Path) -> None:
    rows = sample_rows()
    path = mt.write_metrics_csv(rows, tmp_path / "out" / "metrics.csv")
    assert path == tmp_path / "out" / "metrics.csv"
    text = path.read_text()
    assert text.splitlines()[0] == ",".join(mt.METRICS_COLUMNS)
    assert ",nan," in text
    back = mt.read_metrics_csv(path)
    assert len(back) == len(rows)
    for row, got in zip(rows, back, strict=True):
        assert tuple(got) == mt.METRICS_COLUMNS
        for name in mt.METRICS_COLUMNS:
            assert same(row[name], got[name]), (name, row[name], got[name])
    assert back[1]["rms_jerk"] == 0.1 + 0.2  # full precision, not 0.3


def test_csv_write_is_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "metrics.csv"
    mt.write_metrics_csv(sample_rows(), path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.csv"]
    before = path.read_bytes()
    # a row with a bad value: nothing written, the old file intact
    bad = dict(sample_rows()[0], sharp_turns=2.5)
    with pytest.raises(ValueError, match="sharp_turns"):
        mt.write_metrics_csv([bad], path)
    with pytest.raises(ValueError, match="lacks"):
        mt.write_metrics_csv([{"scenario": "x"}], path)

    # a failure at the rename: the temporary file is removed, the old file intact
    def failing_replace(src: Any, dst: Any) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk full"):
        mt.write_metrics_csv(sample_rows()[:1], path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.csv"]


def test_csv_extra_keys_are_ignored_and_empty_is_header_only(tmp_path: Path) -> None:
    row = dict(sample_rows()[0], log_path="x.npz")
    path = mt.write_metrics_csv([row], tmp_path / "m.csv")
    assert "log_path" not in path.read_text()
    empty = mt.write_metrics_csv([], tmp_path / "e.csv")
    assert empty.read_text() == ",".join(mt.METRICS_COLUMNS) + "\n"
    assert mt.read_metrics_csv(empty) == []


def write_text(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "metrics.csv"
    path.write_text(text)
    return path


def good_lines(tmp_path: Path) -> list[str]:
    return mt.write_metrics_csv(sample_rows()[:2], tmp_path / "good.csv").read_text().splitlines()


def test_malformed_csv_names_line_and_column(tmp_path: Path) -> None:
    lines = good_lines(tmp_path)
    cells = lines[2].split(",")
    column = mt.METRICS_COLUMNS.index("min_separation_m")
    cells[column] = "close"
    path = write_text(tmp_path, "\n".join([*lines[:2], ",".join(cells)]) + "\n")
    with pytest.raises(InputFileError) as info:
        mt.read_metrics_csv(path)
    assert info.value.line == 3
    assert info.value.column == column + 1
    assert f"metrics.csv:3:{column + 1}:" in str(info.value)
    assert "min_separation_m" in str(info.value)
    assert "'close' is not a number" in str(info.value)


@pytest.mark.parametrize(
    ("edit", "line", "match"),
    [
        (lambda ls: [ls[0].replace("fall_backs", "fallbacks"), *ls[1:]], 1, "missing column"),
        (lambda ls: [ls[0] + ",extra", *ls[1:]], 1, "unknown column"),
        (lambda ls: [ls[0], ls[1] + ",1"], 2, "expected 22 cells, found 23"),
        (lambda ls: [ls[0], ls[1].replace(",True,", ",maybe,", 1)], 2, "not a boolean"),
        (lambda ls: [ls[0], ls[1].replace(",7,", ",7.5,", 1)], 2, "not an integer"),
        (lambda ls: [], None, "empty file"),
    ],
)
def test_malformed_csv_variants(tmp_path: Path, edit: Any, line: int | None, match: str) -> None:
    lines = good_lines(tmp_path)
    path = write_text(tmp_path, "\n".join(edit(lines)) + "\n" if edit(lines) else "")
    with pytest.raises(InputFileError, match=match) as info:
        mt.read_metrics_csv(path)
    assert info.value.line == line
    assert info.value.path == path


def test_missing_csv_is_an_input_file_error(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match="cannot read"):
        mt.read_metrics_csv(tmp_path / "absent.csv")


def test_read_tolerates_column_order_and_blank_lines(tmp_path: Path) -> None:
    lines = [line.split(",") for line in good_lines(tmp_path)]
    swapped = [[cells[1], cells[0], *cells[2:]] for cells in lines]
    path = write_text(tmp_path, "\n".join(",".join(c) for c in swapped) + "\n\n")
    rows = mt.read_metrics_csv(path)
    assert len(rows) == 2
    assert tuple(rows[0]) == mt.METRICS_COLUMNS
    assert rows[0]["seed"] == 7


# --- summary and table -------------------------------------------------------------------


def hand_rows() -> list[dict[str, Any]]:
    base = mt.episode_metrics(episode_log())
    spec = [
        # method, success, time, below_dmin, sharp, falls, min_sep
        ("sdapf", True, 10.0, 0.0, 3, 2, 0.06),
        ("qp_psdapf", True, 8.0, 0.0, 0, 0, 0.07),
        ("sdapf", False, math.nan, 0.2, 5, 1, 0.03),
        ("qp_psdapf", True, 9.0, 0.0, 1, 0, 0.08),
        ("sdapf", True, 12.0, 0.01, 4, 3, 0.05),
        ("qp_psdapf", True, 13.0, 0.0, 0, 1, 0.065),
    ]
    return [
        dict(
            base,
            method=m,
            success=s,
            time_to_goal_s=t,
            below_dmin_s=b,
            sharp_turns=st,
            fall_backs=f,
            min_separation_m=d,
        )
        for m, s, t, b, st, f, d in spec
    ]


def test_summarise_hand_made_rows() -> None:
    summary = mt.summarise(hand_rows())
    assert [s["method"] for s in summary] == ["sdapf", "qp_psdapf"]  # first appearance
    for s in summary:
        assert tuple(s) == mt.SUMMARY_COLUMNS
    sd, qp = summary
    assert sd["episodes"] == 3
    assert sd["success_rate"] == pytest.approx(2 / 3)
    assert sd["episodes_below_dmin"] == 2
    assert sd["median_time_to_goal_s"] == pytest.approx(11.0)  # successful episodes only
    assert sd["median_sharp_turns"] == 4
    assert sd["median_fall_backs"] == 2
    assert sd["mean_sharp_turns"] == pytest.approx(4.0)
    assert sd["mean_fall_backs"] == pytest.approx(2.0)
    assert sd["min_separation_m"] == pytest.approx(0.03)
    assert qp["success_rate"] == 1.0
    assert qp["episodes_below_dmin"] == 0
    assert qp["median_time_to_goal_s"] == pytest.approx(9.0)
    assert qp["mean_sharp_turns"] == pytest.approx(1 / 3)
    assert qp["min_separation_m"] == pytest.approx(0.065)
    # a method that never succeeded has no median time (NaN), without a warning
    failed = mt.summarise([dict(hand_rows()[2])])
    assert math.isnan(failed[0]["median_time_to_goal_s"])
    assert mt.summarise([]) == []


def test_format_table_is_fixed_width() -> None:
    summary = mt.summarise(hand_rows())
    table = mt.format_table(summary, ["method", "episodes", "success_rate", "min_separation_m"])
    lines = table.splitlines()
    assert len(lines) == 4
    assert lines[0].split() == ["method", "episodes", "success_rate", "min_separation_m"]
    assert set(lines[1]) <= {"-", " "}
    assert len({len(line) for line in lines}) == 1  # numbers right-aligned to one edge
    assert lines[2].startswith("sdapf ")
    assert "0.6667" in lines[2]
    assert lines[3].rstrip().endswith("0.065")
    row_table = mt.format_table(hand_rows()[:1])
    assert "yes" in row_table  # booleans
    assert "nan" in mt.format_table([{"x": math.nan}])
    assert mt.format_table([], ["a", "b"]).splitlines()[0].split() == ["a", "b"]


def test_near_abnormal_counts_only_the_abnormal_ticks_within_half_a_metre() -> None:
    t = np.arange(0.0, 1.0, 0.1)  # 10 ticks, 9 intervals
    ee = np.c_[0.1 * np.arange(10), np.zeros(10), np.zeros(10)]  # 1 m/s along x
    person = np.zeros((10, 3))
    elbow, head = person + np.array([0.0, 0.0, -0.3]), person + np.array([5.0, 5.0, 5.0])
    distance = mt.distance_to_person(ee, person, elbow, head)
    np.testing.assert_allclose(distance, ee[:, 0])  # the hand is the nearest part
    expression = np.full(10, int(Expression.NEUTRAL))
    attentive = np.ones(10, dtype=bool)
    assert mt.near_abnormal(t, ee, distance, expression, attentive)[0] == 0.0
    expression[:] = int(Expression.SURPRISE)
    seconds, speed = mt.near_abnormal(t, ee, distance, expression, attentive)
    assert seconds == pytest.approx(0.6)  # ticks at 0.0 ... 0.5 m
    assert speed == pytest.approx(1.0)
    attentive[:] = False
    expression[:] = int(Expression.NEUTRAL)  # looking away is abnormal too
    assert mt.near_abnormal(t, ee, distance, expression, attentive)[0] == pytest.approx(0.6)
    far = mt.near_abnormal(t, ee, distance + 1.0, expression, attentive)
    assert far[0] == 0.0 and np.isnan(far[1])


def test_the_summary_weights_the_near_abnormal_speed_by_its_time() -> None:
    base = mt.episode_metrics(episode_log())
    rows = [
        {**base, "near_abnormal_s": 1.0, "near_abnormal_mean_speed": 0.1},
        {**base, "near_abnormal_s": 3.0, "near_abnormal_mean_speed": 0.3},
        {**base, "near_abnormal_s": 0.0, "near_abnormal_mean_speed": float("nan")},
    ]
    summary = mt.summarise(rows)[0]
    assert summary["mean_near_abnormal_s"] == pytest.approx(4.0 / 3.0)
    assert summary["near_abnormal_mean_speed"] == pytest.approx((0.1 + 0.9) / 4.0)


def test_run_json_records_what_produced_the_run(tmp_path) -> None:
    import json

    from qp_psdapf import __version__
    from qp_psdapf.qp import ControllerConfig

    config = ControllerConfig(psych="paper")
    mt.run_montecarlo(1, tmp_path, jobs=1, methods=["mink_ca"], oracle=False, config=config)
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["qp_psdapf"] == __version__
    assert record["packages"]["mujoco"] and record["packages"]["mink"]
    assert record["config"]["psych"] == "paper"
    assert record["config"]["separation"]["d_min"] == config.separation.d_min
    commit = record["commit"]
    assert commit is None or len(commit.split("+")[0]) == 40


def test_a_table_fits_the_terminal_and_says_what_it_left_out() -> None:
    rows = [mt.episode_metrics(episode_log())]
    full = mt.format_table(rows)
    assert max(len(line) for line in full.splitlines()) > 80
    narrow = mt.format_table(rows, width=80)
    lines = narrow.splitlines()
    assert all(len(line) <= 80 for line in lines[:-1])
    assert lines[-1].startswith("(") and "more column" in lines[-1]
    assert lines[0].split()[0] == "scenario"


def test_an_interrupted_montecarlo_keeps_the_episodes_it_finished(tmp_path) -> None:
    calls: list[int] = []

    def interrupt_after_two(done: int, total: int) -> None:
        calls.append(done)
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        mt.run_montecarlo(
            5, tmp_path, jobs=1, methods=["mink_ca"], oracle=False, progress=interrupt_after_two
        )
    kept = mt.read_metrics_csv(tmp_path / "metrics.csv")
    assert [r["seed"] for r in kept] == [0, 1] and calls == [1, 2]


def test_montecarlo_across_processes_reports_every_episode(tmp_path) -> None:
    seen: list[int] = []
    rows, _, _ = mt.run_montecarlo(
        4, tmp_path, jobs=2, methods=["mink_ca"], oracle=False,
        progress=lambda done, total: seen.append(done),
    )  # fmt: skip
    assert seen == [1, 2, 3, 4]
    assert [r["seed"] for r in rows] == [0, 1, 2, 3]
