"""The tick benchmark (``qp-psdapf bench``): the controller against stock mink, in one run.

:mod:`.run` times the controllers; :mod:`.stream` is what they are handed.
"""

from __future__ import annotations

from .run import BenchResult, StockMink, realtime_factors, run_benchmark, timed_episode
from .stream import DT, goal_at, hand_path, other_parts, tracked_observation

__all__ = [
    "DT",
    "BenchResult",
    "StockMink",
    "goal_at",
    "hand_path",
    "other_parts",
    "realtime_factors",
    "run_benchmark",
    "timed_episode",
    "tracked_observation",
]
