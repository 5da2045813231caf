"""Per-method distributions of the Monte Carlo metrics, as box plots."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .common import join_unique, method_colour, new_figure, require_rows

__all__ = ["plot_montecarlo"]


_MONTECARLO_PANELS = (
    ("min_separation_m", "minimum separation [m]", False),
    ("time_to_goal_s", "time to goal [s] (successful episodes)", True),
    ("sharp_turns", "sharp turns per episode", False),
    ("fall_backs", "fall-backs per episode", False),
)


def plot_montecarlo(
    rows: Sequence[Mapping[str, Any]],
    path: str | Path,
    d_min: float | None = None,
) -> Path:
    """Per-method distributions of the Monte Carlo metrics, as box plots.

    Four panels: minimum separation [m] (with ``d_min`` when given), time to
    goal [s] over the successful episodes, sharp turns and fall-backs per
    episode. Each method has a box (median, quartiles, whiskers at 1.5 IQR) with
    every episode drawn as a jittered dot; the tick labels give the episode
    count and the success rate.

    Args:
        rows: Metrics rows (:func:`~qp_psdapf.analysis.metrics.episode_metrics` or
            :func:`~qp_psdapf.analysis.metrics_csv.read_metrics_csv`).
        path: The PNG file to write.
        d_min: The separation floor to draw [m], if any.

    Returns:
        ``path``.

    Raises:
        MissingDependencyError: matplotlib is not installed (an ImportError).
        DataError: ``rows`` is empty (a ValueError).
    """
    require_rows(rows, "metrics row")
    with new_figure(path) as figure:
        groups: dict[str, list[Mapping[str, Any]]] = {}
        for row in rows:
            groups.setdefault(str(row["method"]), []).append(row)
        methods = list(groups)
        colours = [method_colour(m, i) for i, m in enumerate(methods)]
        labels = []
        for method in methods:
            group = groups[method]
            rate = np.mean([bool(r["success"]) for r in group])
            labels.append(f"{method}\nn={len(group)}, {rate:.0%} success")
        rng = np.random.default_rng(0)
        for index, (column, ylabel, successful_only) in enumerate(_MONTECARLO_PANELS):
            ax = figure.add_subplot(2, 2, index + 1)
            for position, (method, colour) in enumerate(zip(methods, colours, strict=True), 1):
                group = groups[method]
                values = np.asarray(
                    [float(r[column]) for r in group if bool(r["success"]) or not successful_only]
                )
                values = values[np.isfinite(values)]
                if values.size == 0:
                    ax.text(
                        position,
                        0.5,
                        "none",
                        transform=ax.get_xaxis_transform(),
                        ha="center",
                        va="center",
                        color="gray",
                    )
                    continue
                box = ax.boxplot(
                    values,
                    positions=[position],
                    widths=0.5,
                    patch_artist=True,
                    showfliers=False,
                    medianprops={"color": "black", "lw": 2},
                )
                for patch in box["boxes"]:
                    patch.set_facecolor(colour)
                    patch.set_alpha(0.35)
                jitter = rng.uniform(-0.15, 0.15, values.size)
                ax.scatter(position + jitter, values, color=colour, s=12, alpha=0.6, zorder=3)
            if column == "min_separation_m" and d_min is not None:
                ax.axhline(d_min, color="black", lw=1.2, ls="--", label=f"d_min = {d_min:.3g} m")
                ax.legend(loc="best", fontsize=9)
            if column in ("sharp_turns", "fall_backs"):
                from matplotlib.ticker import MaxNLocator

                ax.yaxis.set_major_locator(MaxNLocator(integer=True))
            ax.set_xticks(range(1, len(methods) + 1), labels, fontsize=9)
            ax.set_xlim(0.4, len(methods) + 0.6)
            ax.set_ylabel(ylabel)
            ax.set_title(ylabel.split(" [")[0].split(" (")[0].capitalize())
            ax.grid(True, axis="y", alpha=0.3)
        scenarios = join_unique([r["scenario"] for r in rows])
        seeds = sorted({int(r["seed"]) for r in rows})
        seed_text = (
            f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}–{seeds[-1]} ({len(seeds)} seeds)"
        )
        figure.suptitle(
            f"Monte Carlo — {len(seeds)} episodes × {len(methods)} methods, "
            f"scenario {scenarios}, seed {seed_text}",
            fontsize=15,
        )
    return Path(path)
