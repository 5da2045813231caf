"""Separation between robot and person against time, one colour per method."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...sim.log import EpisodeLog
from .common import log_colours, log_method, new_figure, require_logs, scenario_and_seed

__all__ = ["plot_separation"]


def plot_separation(logs: Sequence[EpisodeLog], path: str | Path) -> Path:
    """Separation between robot and human against time, one colour per method.

    Solid lines: the separation (minimum robot–human surface distance) [m];
    dashed lines, same colour: that method's ISO/TS 15066 protective
    separation distance; black line and red band: the hard floor ``d_min``
    (``meta["d_min"]``).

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
        ax = figure.add_subplot(1, 1, 1)
        low = 0.0
        for log, colour in zip(logs, log_colours(logs), strict=True):
            t = np.asarray(log.t, dtype=float)
            separation = np.asarray(log.separation, dtype=float)
            method = log_method(log)
            ax.plot(t, separation, color=colour, lw=2.0, label=method)
            ax.plot(
                t, np.asarray(log.protective, dtype=float), color=colour, lw=1.3, ls="--",
                label="_nolegend_",
            )  # fmt: skip
            finite = separation[np.isfinite(separation)]
            if finite.size:
                low = min(low, float(finite.min()))
        d_mins = sorted({float(log.meta["d_min"]) for log in logs if "d_min" in log.meta})
        for d_min in d_mins:
            ax.axhline(d_min, color="black", lw=1.5, label=f"d_min = {d_min:.3g} m")
            ax.axhspan(min(low, 0.0), d_min, color="tab:red", alpha=0.08, lw=0)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("separation [m]")
        ax.set_ylim(bottom=min(low, 0.0))
        ax.grid(True, alpha=0.3)
        # One entry per method (its colour), one per line style.
        ax.plot([], [], color="0.3", lw=2.0, label="solid: separation")
        ax.plot([], [], color="0.3", lw=1.3, ls="--", label="dashed: protective distance")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=10)
        ax.set_title(f"Robot–human separation — {scenario_and_seed(logs)}", fontsize=15)
    return Path(path)
