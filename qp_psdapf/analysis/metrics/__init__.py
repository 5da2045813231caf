r"""Episode metrics: the numbers of one ``metrics.csv`` row, from an episode's log.

Every metric is a pure numpy function of the per-tick series of an
:class:`~qp_psdapf.sim.log.EpisodeLog`, named after the ``metrics.csv`` column it
fills (DESIGN.md, "Metrics (exact definitions)"); :func:`episode_metrics` calls
them all and returns the contract row. The modules, by family:

- :mod:`.separation`: ``min_separation_m``, ``below_dmin_s``,
  ``below_protective_s``, ``contact_closing_speed``;
- :mod:`.path`: ``path_length_m``, ``sharp_turns``;
- :mod:`.progress`: goal phases, ``fall_backs``, ``success``, ``time_to_goal_s``;
- :mod:`.motion`: ``rms_jerk``, ``mean_speed_normal``, ``mean_speed_abnormal``,
  ``near_abnormal`` (``near_abnormal_s``, ``near_abnormal_mean_speed``);
- :mod:`.method_series`: ``min_step``, ``tick_median_us``, ``tick_p99_us``,
  ``qp_fallbacks``;
- :mod:`.episode`: :func:`episode_metrics`, the whole row;
- :mod:`.arrays`: the NaN-aware statistics and input checks they share.

Conventions shared by all metrics:

- **Ticks are zero-order holds.** Row ``k`` of a log is the state at ``t[k]`` and
  stands for one control period ``dt`` (``[t_k, t_k + dt)``), so "time with X" is
  the number of ticks with X times ``dt``.
- **Velocities are forward differences.** The motion produced by the command of
  tick ``k`` is ``ee[k+1] - ee[k]``, so the speed of tick ``k`` is that
  difference over ``t[k+1] - t[k]``; the last tick has none (NaN).
- **Goal phases.** The ``goal`` column switches between phases (pick, then
  place); a tick starts a new phase when the goal moved by more than
  :data:`GOAL_SWITCH_TOLERANCE` since the previous tick (:func:`goal_phases`).
- **NaN.** A NaN sample never counts as below a threshold, and the NaN-aware
  statistics (minimum, median, mean) ignore NaN samples; a statistic with no
  finite sample is NaN. No metric raises a warning on an empty or all-NaN input.
"""

from __future__ import annotations

from .episode import episode_metrics
from .method_series import min_step, qp_fallbacks, tick_percentile
from .motion import (
    NEAR_RADIUS,
    distance_to_person,
    ee_speed,
    mean_speed_abnormal,
    mean_speed_normal,
    near_abnormal,
    normal_face,
    rms_jerk,
)
from .path import (
    SHARP_TURN_ANGLE,
    SHARP_TURN_STEP,
    path_length,
    resample_path,
    sharp_turns,
    turning_angles,
)
from .progress import (
    FALL_BACK_RELEASE,
    FALL_BACK_RISE,
    FALL_BACK_WINDOW,
    GOAL_SWITCH_TOLERANCE,
    GoalOutcome,
    distance_rise,
    distance_to_goal,
    fall_back_onsets,
    fall_backs,
    goal_outcome,
    goal_phases,
)
from .separation import contact_closing_speed, min_separation, time_below

__all__ = [
    "FALL_BACK_RELEASE",
    "FALL_BACK_RISE",
    "FALL_BACK_WINDOW",
    "GOAL_SWITCH_TOLERANCE",
    "NEAR_RADIUS",
    "SHARP_TURN_ANGLE",
    "SHARP_TURN_STEP",
    "GoalOutcome",
    "contact_closing_speed",
    "distance_rise",
    "distance_to_goal",
    "distance_to_person",
    "ee_speed",
    "episode_metrics",
    "fall_back_onsets",
    "fall_backs",
    "goal_outcome",
    "goal_phases",
    "mean_speed_abnormal",
    "mean_speed_normal",
    "min_separation",
    "min_step",
    "near_abnormal",
    "normal_face",
    "path_length",
    "qp_fallbacks",
    "resample_path",
    "rms_jerk",
    "sharp_turns",
    "tick_percentile",
    "time_below",
    "turning_angles",
]
