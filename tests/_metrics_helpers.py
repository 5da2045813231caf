"""Builders shared by the episode-metrics tests: hand-made gripper paths, series and logs."""

from __future__ import annotations

from typing import Any

import numpy as np

from qp_psdapf.human import Expression
from qp_psdapf.sim.log import EpisodeLog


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


#: The tick of the hand-made series, in seconds (100 Hz).
DT = 0.01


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
