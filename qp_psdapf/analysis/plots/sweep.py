"""Minimum separation against the person's hand speed, one panel per scenario."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .common import method_colour, new_figure, require_rows

__all__ = ["plot_hand_speed_sweep"]


def plot_hand_speed_sweep(
    rows: Sequence[Mapping[str, Any]],
    path: str | Path,
    d_min: float | None = None,
) -> Path:
    """Minimum separation against the person's hand speed, one panel per scenario.

    Args:
        rows: Records with ``scenario``, ``hand_speed`` [m/s], ``method`` and
            ``min_separation_m`` [m] (the worst over the seeds run).
        path: The PNG file to write.
        d_min: The separation floor to draw [m], if any.

    Returns:
        ``path``.

    Raises:
        MissingDependencyError: matplotlib is not installed (an ImportError).
        DataError: ``rows`` is empty (a ValueError).
    """
    require_rows(rows, "sweep row")
    scenarios = list(dict.fromkeys(str(r["scenario"]) for r in rows))
    methods = list(dict.fromkeys(str(r["method"]) for r in rows))
    with new_figure(path) as figure:
        axes = figure.subplots(1, len(scenarios), sharey=True, squeeze=False)[0]
        for ax, scenario in zip(axes, scenarios, strict=True):
            for index, method in enumerate(methods):
                points = sorted(
                    (float(r["hand_speed"]), float(r["min_separation_m"]))
                    for r in rows
                    if r["scenario"] == scenario and r["method"] == method
                )
                if not points:
                    continue
                speed, separation = np.array(points).T
                ax.plot(
                    speed,
                    separation,
                    "o-",
                    color=method_colour(method, index),
                    lw=2,
                    label=method,
                )
            if d_min is not None:
                ax.axhline(d_min, color="black", lw=1.2, ls="--", label=f"d_min = {d_min:.3g} m")
            ax.axhline(0.0, color="gray", lw=0.8)
            ax.set_title(scenario)
            ax.set_xlabel("hand peak speed [m/s]")
            ax.grid(True, alpha=0.3)
        axes[0].set_ylabel("minimum separation [m] (worst seed)")
        axes[-1].legend(loc="best")
        figure.suptitle("Separation from the hand against its speed", fontsize=15)
    return Path(path)
