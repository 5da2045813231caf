"""3D paths of the gripper and the hand, the paper's Fig. 3(a, b) and 4(a, b)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ...sim.log import EpisodeLog
from .common import (
    HAND_COLOUR,
    FloatArray,
    log_colours,
    log_method,
    new_figure,
    phase_goals,
    require_logs,
    scenario_and_seed,
)

__all__ = ["plot_trajectories_3d"]


def _unique_rows(rows: FloatArray, decimals: int = 6) -> FloatArray:
    """The distinct rows, in order of first appearance."""
    if len(rows) == 0:
        return np.zeros((0, 3))
    _, first = np.unique(np.round(rows, decimals), axis=0, return_index=True)
    return np.asarray(rows[np.sort(first)])


def _equal_3d(ax: Any, points: FloatArray) -> None:
    """Equal scale on the three axes of a 3D plot, around the data."""
    finite = points[np.all(np.isfinite(points), axis=1)]
    if len(finite) == 0:
        return
    low, high = finite.min(axis=0), finite.max(axis=0)
    centre = (low + high) / 2.0
    half = max(float(np.max(high - low)) / 2.0, 0.05) * 1.05
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0), zoom=0.95)


def _draw_3d(ax: Any, logs: Sequence[EpisodeLog], colours: Sequence[str], single: bool) -> None:
    points = []
    hand_drawn: list[FloatArray] = []
    for log, colour in zip(logs, colours, strict=True):
        ee = np.asarray(log.ee, dtype=float)
        hand = np.asarray(log.hand, dtype=float)
        method = log_method(log)
        ax.plot(ee[:, 0], ee[:, 1], ee[:, 2], color=colour, lw=2.0, label=f"gripper ({method})")
        if len(ee):
            ax.scatter(*ee[0], color=colour, edgecolor="black", s=60, marker="o", depthshade=False)
        if not any(
            h.shape == hand.shape and np.allclose(h, hand, equal_nan=True) for h in hand_drawn
        ):
            ax.plot(
                hand[:, 0],
                hand[:, 1],
                hand[:, 2],
                color=HAND_COLOUR,
                lw=2.0,
                label="hand" if not hand_drawn else None,
            )
            if len(hand):
                ax.scatter(*hand[0], color=HAND_COLOUR, edgecolor="black", s=60, depthshade=False)
            hand_drawn.append(hand)
        predicted = np.asarray(log.predicted_hand, dtype=float)
        finite = np.all(np.isfinite(predicted), axis=1)
        if single and finite.any():
            p = predicted[finite][:: max(1, int(finite.sum()) // 150)]
            ax.scatter(
                p[:, 0],
                p[:, 1],
                p[:, 2],
                color=HAND_COLOUR,
                s=6,
                alpha=0.35,
                label="predicted hand",
                depthshade=False,
            )
        points += [ee, hand]
    goals = _unique_rows(np.vstack([phase_goals(log) for log in logs]))
    if len(goals):
        ax.scatter(
            goals[:, 0],
            goals[:, 1],
            goals[:, 2],
            color="black",
            marker="*",
            s=250,
            label="goals (numbered in order)",
            depthshade=False,
        )
        for number, g in enumerate(goals, 1):
            ax.text(g[0], g[1], g[2], f"  {number}", fontsize=12, fontweight="bold")
        points.append(goals)
    # proxies so the legend explains the start markers
    ax.scatter([], [], [], color="white", edgecolor="black", s=60, label="start (circle)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    _equal_3d(ax, np.vstack(points))
    ax.legend(loc="upper left", fontsize=9)


def plot_trajectories_3d(logs: Sequence[EpisodeLog], path: str | Path) -> Path:
    """3D paths of the gripper (one colour per method) and the hand (green).

    The paper's Fig. 3(a, b) and 4(a, b): one panel per method with its
    gripper path, the true hand path and, where the method predicts it, the
    predicted hand (faint green dots); with several methods, a last panel
    overlays all grippers. Circles mark the starts, black stars the goals (one
    per phase). Axes are equally scaled.

    Args:
        logs: One or more episodes, normally the methods on one scenario and seed.
        path: The PNG file to write.

    Returns:
        ``path``.

    Raises:
        MissingDependencyError: matplotlib is not installed (an ImportError).
        DataError: ``logs`` is empty (a ValueError).
    """
    require_logs(logs)
    with new_figure(path) as figure:
        colours = log_colours(logs)
        panels = len(logs) + (1 if len(logs) > 1 else 0)
        cols = panels if panels <= 3 else math.ceil(panels / 2)
        rows = math.ceil(panels / cols)
        for i, (log, colour) in enumerate(zip(logs, colours, strict=True)):
            ax = figure.add_subplot(rows, cols, i + 1, projection="3d")
            _draw_3d(ax, [log], [colour], single=True)
            ax.set_title(log_method(log), fontsize=13)
        if len(logs) > 1:
            ax = figure.add_subplot(rows, cols, panels, projection="3d")
            _draw_3d(ax, logs, colours, single=False)
            ax.set_title("all methods", fontsize=13)
        figure.suptitle(f"Gripper and hand trajectories — {scenario_and_seed(logs)}", fontsize=15)
    return Path(path)
