"""One episode's ``metrics.csv`` row: every metric of its log, in contract order."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from ...core.exceptions import DataError
from ...sim.log import EpisodeLog
from .arrays import as_points, as_times
from .method_series import min_step, qp_fallbacks, tick_percentile
from .motion import (
    distance_to_person,
    mean_speed_abnormal,
    mean_speed_normal,
    near_abnormal,
    rms_jerk,
)
from .path import path_length, sharp_turns
from .progress import fall_backs, goal_outcome
from .separation import contact_closing_speed, min_separation, time_below

__all__ = ["REQUIRED_META", "avoidable_label", "episode_metrics"]

REQUIRED_META = ("scenario", "seed", "method", "d_min", "goal_tolerance")
"""The keys :func:`episode_metrics` needs in ``EpisodeLog.meta``."""


def episode_metrics(log: EpisodeLog, avoidable: bool | str | None = "unknown") -> dict[str, Any]:
    """All the ``metrics.csv`` columns of one episode, in contract order.

    Args:
        log: The episode; its ``meta`` must hold ``scenario``, ``seed``,
            ``method``, ``d_min`` [m] and ``goal_tolerance`` [m] (``dt`` [s]
            too, else the median tick spacing is used).
        avoidable: The evasion oracle's verdict for the episode (``True``,
            ``False``), or ``"unknown"`` when it was not run; ignored (empty) when
            the floor held.

    Returns:
        The row, keys in :data:`~qp_psdapf.analysis.metrics_csv.METRICS_COLUMNS` order.

    Raises:
        DataError: A series has the wrong length or width, ``t`` is not
            strictly increasing, or ``meta`` lacks a required key.
    """
    log.validate()
    missing = [key for key in REQUIRED_META if key not in log.meta]
    if missing:
        raise DataError(f"EpisodeLog.meta lacks {', '.join(missing)}")
    meta = log.meta
    t = as_times(log.t)
    ee = as_points(log.ee, "ee")
    goal = as_points(log.goal, "goal")
    dt = log.dt
    goals = meta.get("goals")
    final_goal = goals[-1] if goals else None
    outcome = goal_outcome(t, ee, goal, float(meta["goal_tolerance"]), final_goal=final_goal)
    near_s, near_speed = near_abnormal(
        t,
        ee,
        distance_to_person(ee, log.hand, log.elbow, log.head),
        log.true_expression,
        log.true_attentive,
    )
    return dict(
        scenario=str(meta["scenario"]),
        seed=int(meta["seed"]),
        method=str(meta["method"]),
        success=outcome.success,
        time_to_goal_s=outcome.time_to_goal,
        min_separation_m=min_separation(log.separation),
        below_dmin_s=time_below(log.separation, float(meta["d_min"]), dt),
        below_protective_s=time_below(log.separation, log.protective, dt),
        path_length_m=path_length(ee),
        sharp_turns=sharp_turns(ee),
        fall_backs=fall_backs(t, ee, goal),
        rms_jerk=rms_jerk(t, ee),
        mean_speed_normal=mean_speed_normal(t, ee, log.true_expression, log.true_attentive),
        mean_speed_abnormal=mean_speed_abnormal(t, ee, log.true_expression, log.true_attentive),
        min_step=min_step(log.step_size),
        tick_median_us=tick_percentile(log.tick_us, 50.0),
        tick_p99_us=tick_percentile(log.tick_us, 99.0),
        qp_fallbacks=qp_fallbacks(log.fallback),
        avoidable=avoidable_label(log.separation, float(meta["d_min"]), avoidable),
        contact_closing_speed=contact_closing_speed(
            log.separation, log.closing_speed, float(meta["d_min"])
        ),
        near_abnormal_s=near_s,
        near_abnormal_mean_speed=near_speed,
    )


def avoidable_label(separation: npt.ArrayLike, d_min: float, verdict: bool | str | None) -> str:
    """The ``avoidable`` cell of an episode.

    Args:
        separation: The separation at each tick [m], shape (N,).
        d_min: The separation floor [m].
        verdict: The evasion oracle's verdict (``True``, ``False``, ``"true"``,
            ``"false"``), or ``"unknown"`` / ``None`` when it was not run.

    Returns:
        ``""`` when the floor held, else ``"true"``, ``"false"`` or ``"unknown"``.
    """
    below = bool(np.any(np.asarray(separation, dtype=float) < d_min))
    if not below:
        return ""
    if isinstance(verdict, (bool, np.bool_)):
        return "true" if verdict else "false"
    if verdict in ("true", "false", "unknown"):
        return str(verdict)
    return "unknown"
