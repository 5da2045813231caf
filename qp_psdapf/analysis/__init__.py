"""Analysis of the runs: metrics, ``metrics.csv``, summaries, tables, figures and the runners.

The layer above :mod:`qp_psdapf.sim`: it scores what the simulation logged and
draws it, and runs the experiments that do both.

- :mod:`.metrics`: the metric functions, one module per family, and
  :func:`episode_metrics` (one ``metrics.csv`` row of an episode);
- :mod:`.metrics_csv`: the ``metrics.csv`` contract (:data:`METRICS_COLUMNS`,
  :func:`write_metrics_csv`, :func:`read_metrics_csv`);
- :mod:`.summary`: :func:`summarise`, the per-method aggregate (``summary.json``);
- :mod:`.tables`: :func:`format_table`, rows as a text table;
- :mod:`.plots`: the figures, one module per family;
- :mod:`.methods`: the default method lists and :func:`parse_methods`;
- :mod:`.scoring`: :func:`run_and_score`, one method through one episode;
- :mod:`.records`: the JSON files beside ``metrics.csv``;
- :mod:`.comparison`: :func:`run_comparison` (``qp-psdapf compare``);
- :mod:`.montecarlo`: :func:`run_montecarlo` (``qp-psdapf montecarlo``).
"""

from __future__ import annotations

from .comparison import ComparisonResult, comparison_figures, run_comparison
from .methods import DEFAULT_METHODS, MONTECARLO_METHODS, parse_methods
from .metrics import (
    FALL_BACK_RELEASE,
    FALL_BACK_RISE,
    FALL_BACK_WINDOW,
    GOAL_SWITCH_TOLERANCE,
    SHARP_TURN_ANGLE,
    SHARP_TURN_STEP,
    GoalOutcome,
    contact_closing_speed,
    distance_rise,
    distance_to_goal,
    distance_to_person,
    ee_speed,
    episode_metrics,
    fall_back_onsets,
    fall_backs,
    goal_outcome,
    goal_phases,
    mean_speed_abnormal,
    mean_speed_normal,
    min_separation,
    min_step,
    near_abnormal,
    normal_face,
    path_length,
    qp_fallbacks,
    resample_path,
    rms_jerk,
    sharp_turns,
    tick_percentile,
    time_below,
    turning_angles,
)
from .metrics_csv import (
    AVOIDABLE_VALUES,
    EMPTY_WHEN_NAN,
    METRICS_COLUMNS,
    METRICS_TYPES,
    MetricsRow,
    read_metrics_csv,
    write_metrics_csv,
)
from .montecarlo import run_montecarlo
from .plots import (
    DPI,
    FIGURE_SIZE,
    HAND_COLOUR,
    METHOD_COLOURS,
    method_colour,
    plot_hand_speed_sweep,
    plot_montecarlo,
    plot_paper_panels,
    plot_separation,
    plot_trajectories_3d,
)
from .records import verdict_record, write_json
from .scoring import run_and_score
from .summary import SUMMARY_COLUMNS, SummaryRow, summarise
from .tables import format_table, format_value

__all__ = [
    "AVOIDABLE_VALUES",
    "DEFAULT_METHODS",
    "DPI",
    "EMPTY_WHEN_NAN",
    "FALL_BACK_RELEASE",
    "FALL_BACK_RISE",
    "FALL_BACK_WINDOW",
    "FIGURE_SIZE",
    "GOAL_SWITCH_TOLERANCE",
    "HAND_COLOUR",
    "METHOD_COLOURS",
    "METRICS_COLUMNS",
    "METRICS_TYPES",
    "MONTECARLO_METHODS",
    "SHARP_TURN_ANGLE",
    "SHARP_TURN_STEP",
    "SUMMARY_COLUMNS",
    "ComparisonResult",
    "GoalOutcome",
    "MetricsRow",
    "SummaryRow",
    "comparison_figures",
    "contact_closing_speed",
    "distance_rise",
    "distance_to_goal",
    "distance_to_person",
    "ee_speed",
    "episode_metrics",
    "fall_back_onsets",
    "fall_backs",
    "format_table",
    "format_value",
    "goal_outcome",
    "goal_phases",
    "mean_speed_abnormal",
    "mean_speed_normal",
    "method_colour",
    "min_separation",
    "min_step",
    "near_abnormal",
    "normal_face",
    "parse_methods",
    "path_length",
    "plot_hand_speed_sweep",
    "plot_montecarlo",
    "plot_paper_panels",
    "plot_separation",
    "plot_trajectories_3d",
    "qp_fallbacks",
    "read_metrics_csv",
    "resample_path",
    "rms_jerk",
    "run_and_score",
    "run_comparison",
    "run_montecarlo",
    "sharp_turns",
    "summarise",
    "tick_percentile",
    "time_below",
    "turning_angles",
    "verdict_record",
    "write_json",
    "write_metrics_csv",
]
