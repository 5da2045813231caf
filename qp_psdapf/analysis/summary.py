"""Aggregation of metrics rows per method: the ``summary.json`` of a Monte Carlo run."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any, TypedDict

import numpy as np

from .metrics.arrays import FloatArray, nanmax, nanmean, nanmedian, nanmin

__all__ = ["SUMMARY_COLUMNS", "SummaryRow", "summarise"]


class SummaryRow(TypedDict):
    """The schema of one method's aggregate over many episodes (:func:`summarise`).

    Attributes:
        method: Method name.
        episodes: Number of episodes (rows) of this method.
        success_rate: Fraction of episodes with ``success`` [0–1].
        episodes_below_dmin: Episodes that spent any time below ``d_min``.
        median_time_to_goal_s: Median ``time_to_goal_s`` over successful episodes [s].
        median_sharp_turns: Median ``sharp_turns``.
        median_fall_backs: Median ``fall_backs``.
        mean_sharp_turns: Mean ``sharp_turns``.
        mean_fall_backs: Mean ``fall_backs``.
        min_separation_m: Smallest ``min_separation_m`` over the episodes [m].
        episodes_avoidable: Episodes below ``d_min`` that the oracle found avoidable.
        max_contact_closing_speed: Largest ``contact_closing_speed`` [m/s] (NaN: none).
        mean_near_abnormal_s: Mean ``near_abnormal_s`` per episode [s].
        near_abnormal_mean_speed: The end effector's mean speed near the person while
            their face was abnormal, over every episode's such time (weighted by
            it) [m/s]; NaN when there was none.
    """

    method: str
    episodes: int
    success_rate: float
    episodes_below_dmin: int
    median_time_to_goal_s: float
    median_sharp_turns: float
    median_fall_backs: float
    mean_sharp_turns: float
    mean_fall_backs: float
    min_separation_m: float
    episodes_avoidable: int
    max_contact_closing_speed: float
    mean_near_abnormal_s: float
    near_abnormal_mean_speed: float


SUMMARY_COLUMNS: tuple[str, ...] = tuple(SummaryRow.__annotations__)
"""The columns of :func:`summarise` rows, in order."""


def summarise(rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Aggregate metrics rows per method, methods in order of first appearance.

    Args:
        rows: Metrics rows (:func:`episode_metrics` or :func:`read_metrics_csv`).

    Returns:
        One row per method, keys :data:`SUMMARY_COLUMNS` (see :class:`SummaryRow`):
        the episode count, the success rate, the episodes with any time below
        ``d_min``, the median time to goal over the successful episodes (NaN if
        none), the medians and means of sharp turns and fall-backs, and the
        smallest minimum separation.
    """
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for row in rows:
        groups.setdefault(str(row["method"]), []).append(row)
    summary: list[dict[str, Any]] = []
    for method, group in groups.items():

        def column(name: str, group: list[Mapping[str, Any]] = group) -> FloatArray:
            return np.asarray([float(r[name]) for r in group], dtype=float)

        success = np.asarray([bool(r["success"]) for r in group])
        times = column("time_to_goal_s")[success]
        with np.errstate(invalid="ignore"):
            below = column("below_dmin_s") > 0.0
        summary.append(
            dict(
                method=method,
                episodes=len(group),
                success_rate=float(success.mean()),
                episodes_below_dmin=int(np.count_nonzero(below)),
                median_time_to_goal_s=nanmedian(times),
                median_sharp_turns=nanmedian(column("sharp_turns")),
                median_fall_backs=nanmedian(column("fall_backs")),
                mean_sharp_turns=nanmean(column("sharp_turns")),
                mean_fall_backs=nanmean(column("fall_backs")),
                min_separation_m=nanmin(column("min_separation_m")),
                episodes_avoidable=sum(str(r.get("avoidable", "")) == "true" for r in group),
                max_contact_closing_speed=nanmax(column("contact_closing_speed")),
                **_near_abnormal(group),
            )
        )
    return summary


def _near_abnormal(group: list[Mapping[str, Any]]) -> dict[str, float]:
    """The near-abnormal columns of one method (NaN for rows without them)."""
    seconds = np.asarray([float(r.get("near_abnormal_s", np.nan)) for r in group])
    speed = np.asarray([float(r.get("near_abnormal_mean_speed", np.nan)) for r in group])
    timed = np.isfinite(seconds) & np.isfinite(speed) & (seconds > 0.0)
    total = float(seconds[timed].sum())
    weighted = float((seconds[timed] * speed[timed]).sum() / total) if total > 0.0 else np.nan
    return {"mean_near_abnormal_s": nanmean(seconds), "near_abnormal_mean_speed": weighted}
