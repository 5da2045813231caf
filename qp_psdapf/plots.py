"""Figures of episodes and experiments, written as PNG files.

The paper's figures and the comparison plots every experiment uses:

- :func:`plot_trajectories_3d`: gripper and hand paths in 3D, one panel per
  method (and one with all of them), as in the paper's Fig. 3(a, b) and 4(a, b);
- :func:`plot_paper_panels`: one method's YZ path, step size, speed, expression
  and turning angle against time, the paper's Fig. 3(c, d) and 4(c, d);
- :func:`plot_separation`: separation against time per method, with ``d_min``
  and each method's protective separation distance;
- :func:`plot_montecarlo`: per-method distributions of the Monte Carlo metrics.

matplotlib is an optional dependency (``pip install "qp-psdapf[experiments]"``),
imported only inside these functions. They draw on a standalone
:class:`matplotlib.figure.Figure` with the Agg canvas: no pyplot, no global
backend switch, no window, safe in worker processes. Every figure is
1600 × 1000 px and is written atomically (a temporary file in the target folder,
then ``os.replace``), and every function returns the path it wrote.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .core.atomic import atomic_open
from .human.attention import HEAD_TURN_THRESHOLD
from .human.state import Expression
from .metrics import ee_speed, goal_phases, normal_face
from .sim.log import EpisodeLog

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "DPI",
    "FIGURE_SIZE",
    "HAND_COLOUR",
    "METHOD_COLOURS",
    "method_colour",
    "plot_hand_speed_sweep",
    "plot_montecarlo",
    "plot_paper_panels",
    "plot_separation",
    "plot_trajectories_3d",
]

FIGURE_SIZE = (16.0, 10.0)
"""Figure size [in]; at :data:`DPI` it is 1600 × 1000 px."""

DPI = 100
"""Resolution of the PNG files [px/in]."""

HAND_COLOUR = "tab:green"
"""The human hand, as in the paper's figures."""

METHOD_COLOURS: Mapping[str, str] = {
    "qp_psdapf": "tab:blue",
    "psdapf": "tab:purple",
    "sdapf": "tab:orange",
    "apf": "tab:gray",
    "mink_ca": "tab:red",
    "mink_ca_margin": "tab:pink",
}
"""Colour of each method's gripper (never green, the hand's colour)."""

_SPARE_COLOURS = ("tab:brown", "tab:olive", "tab:cyan", "black")

_INSTALL_HINT = (
    'qp_psdapf.plots needs matplotlib, an optional dependency: pip install "qp-psdapf[experiments]"'
)

_EXPRESSION_LABELS = {
    Expression.NEUTRAL: "0 neutral",
    Expression.SURPRISE: "1 surprise",
    Expression.SAD: "2 sad",
    Expression.HAPPY: "3 happy",
}

FloatArray = npt.NDArray[np.float64]


# --- plumbing ----------------------------------------------------------------------------


_STYLE: Any = {"font.size": 11, "axes.titlesize": 13, "legend.fontsize": 10}


@contextmanager
def _figure(path: str | Path) -> Iterator[Figure]:
    """A standalone figure on the Agg canvas, written to ``path`` when the block ends.

    Raises:
        ImportError: matplotlib is not installed (the message says how to get it).
    """
    try:
        import matplotlib
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise ImportError(_INSTALL_HINT) from error
    with matplotlib.rc_context(_STYLE):
        figure = Figure(figsize=FIGURE_SIZE, dpi=DPI, layout="constrained")
        FigureCanvasAgg(figure)
        yield figure
        _save(figure, path)


def _save(figure: Figure, path: str | Path) -> Path:
    """Write ``figure`` as a PNG at ``path``, atomically."""
    path = Path(path)
    with atomic_open(path, "wb") as handle:
        figure.savefig(handle, format="png", dpi=DPI)
    return path


def method_colour(method: str, index: int = 0) -> str:
    """The colour of a method: :data:`METHOD_COLOURS`, else a spare colour by ``index``."""
    return METHOD_COLOURS.get(method, _SPARE_COLOURS[index % len(_SPARE_COLOURS)])


def _method(log: EpisodeLog) -> str:
    return str(log.meta.get("method", "?"))


def _colours(logs: Sequence[EpisodeLog]) -> list[str]:
    return [method_colour(_method(log), i) for i, log in enumerate(logs)]


def _join(values: Sequence[Any]) -> str:
    unique = list(dict.fromkeys(str(v) for v in values))
    return ", ".join(unique) if unique else "?"


def _where(logs: Sequence[EpisodeLog]) -> str:
    """``scenario X, seed N`` of the logs (several values joined)."""
    scenarios = _join([log.meta.get("scenario", "?") for log in logs])
    seeds = _join([log.meta.get("seed", "?") for log in logs])
    return f"scenario {scenarios}, seed {seeds}"


def _require_logs(logs: Sequence[EpisodeLog]) -> None:
    if not logs:
        raise ValueError("no episode log to plot")


def _goals(log: EpisodeLog) -> FloatArray:
    """The goal of each phase, in order, shape (P, 3)."""
    goal = np.asarray(log.goal, dtype=float)
    if len(goal) == 0:
        return np.zeros((0, 3))
    phases = goal_phases(goal)
    first = np.flatnonzero(np.r_[True, np.diff(phases) > 0])
    return np.asarray(goal[first])


def _unique_rows(rows: FloatArray, decimals: int = 6) -> FloatArray:
    """The distinct rows, in order of first appearance."""
    if len(rows) == 0:
        return np.zeros((0, 3))
    _, first = np.unique(np.round(rows, decimals), axis=0, return_index=True)
    return np.asarray(rows[np.sort(first)])


def _intervals(mask: npt.ArrayLike, t: FloatArray, dt: float) -> list[tuple[float, float]]:
    """Time intervals ``[t_start, t_end + dt)`` where ``mask`` holds."""
    m = np.asarray(mask, dtype=bool)
    if m.size == 0:
        return []
    edges = np.flatnonzero(np.diff(np.r_[0, m.astype(np.int8), 0]))
    return [
        (float(t[a]), float(t[b - 1]) + dt) for a, b in zip(edges[::2], edges[1::2], strict=True)
    ]


def _shade_abnormal(ax: Axes, log: EpisodeLog, label: bool) -> None:
    """Shade the time when the person is, in truth, not neutral-and-attentive."""
    t = np.asarray(log.t, dtype=float)
    abnormal = ~normal_face(log.true_expression, log.true_attentive)
    for i, (a, b) in enumerate(_intervals(abnormal, t, log.dt)):
        ax.axvspan(
            a,
            b,
            color="tab:orange",
            alpha=0.12,
            lw=0,
            label="face abnormal or inattentive (true)" if label and i == 0 else None,
        )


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


# --- 3D trajectories ---------------------------------------------------------------------


def _draw_3d(ax: Any, logs: Sequence[EpisodeLog], colours: Sequence[str], single: bool) -> None:
    points = []
    hand_drawn: list[FloatArray] = []
    for log, colour in zip(logs, colours, strict=True):
        ee = np.asarray(log.ee, dtype=float)
        hand = np.asarray(log.hand, dtype=float)
        method = _method(log)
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
    goals = _unique_rows(np.vstack([_goals(log) for log in logs]))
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
        ImportError: matplotlib is not installed.
        ValueError: ``logs`` is empty.
    """
    _require_logs(logs)
    with _figure(path) as figure:
        colours = _colours(logs)
        panels = len(logs) + (1 if len(logs) > 1 else 0)
        cols = panels if panels <= 3 else math.ceil(panels / 2)
        rows = math.ceil(panels / cols)
        for i, (log, colour) in enumerate(zip(logs, colours, strict=True)):
            ax = figure.add_subplot(rows, cols, i + 1, projection="3d")
            _draw_3d(ax, [log], [colour], single=True)
            ax.set_title(_method(log), fontsize=13)
        if len(logs) > 1:
            ax = figure.add_subplot(rows, cols, panels, projection="3d")
            _draw_3d(ax, logs, colours, single=False)
            ax.set_title("all methods", fontsize=13)
        figure.suptitle(f"Gripper and hand trajectories — {_where(logs)}", fontsize=15)
    return Path(path)


# --- the paper's panels ------------------------------------------------------------------


def plot_paper_panels(log: EpisodeLog, path: str | Path) -> Path:
    r"""One method's episode in the layout of the paper's Fig. 3(c, d) and 4(c, d).

    Left, the gripper (method colour) and hand (green) paths projected on the
    YZ plane, with start circles, goal stars and, when the method predicts it,
    the predicted hand. Right, against time [s]: the step size :math:`S` [m];
    the gripper speed :math:`\lVert \dot x \rVert` (forward differences of
    the logged path) and the method's speed setpoint :math:`V` [m/s]; the
    expression in the paper's coding (0 neutral, 1 surprise, 2 sad, 3 happy),
    true (scripted) and as the method read it; the head/gaze turning angle
    [deg] with the ±22° head-turn threshold. Orange bands mark when the person
    is, in truth, not neutral-and-attentive (the split of ``mean_speed_normal``
    and ``mean_speed_abnormal``).

    Args:
        log: The episode.
        path: The PNG file to write.

    Returns:
        ``path``.

    Raises:
        ImportError: matplotlib is not installed.
    """
    with _figure(path) as figure:
        colour = method_colour(_method(log))
        grid = figure.add_gridspec(4, 2, width_ratios=(1.0, 1.5))
        t = np.asarray(log.t, dtype=float)
        ee = np.asarray(log.ee, dtype=float)
        hand = np.asarray(log.hand, dtype=float)

        yz = figure.add_subplot(grid[:, 0])
        yz.plot(ee[:, 1], ee[:, 2], color=colour, lw=2.0, label=f"gripper ({_method(log)})")
        yz.plot(hand[:, 1], hand[:, 2], color=HAND_COLOUR, lw=2.0, label="hand")
        predicted = np.asarray(log.predicted_hand, dtype=float)
        finite = np.all(np.isfinite(predicted), axis=1)
        if finite.any():
            p = predicted[finite][:: max(1, int(finite.sum()) // 200)]
            yz.scatter(p[:, 1], p[:, 2], color=HAND_COLOUR, s=8, alpha=0.35, label="predicted hand")
        if len(ee):
            yz.scatter(
                ee[0, 1],
                ee[0, 2],
                color=colour,
                edgecolor="black",
                s=70,
                zorder=3,
                label="gripper start",
            )
            yz.scatter(
                hand[0, 1],
                hand[0, 2],
                color=HAND_COLOUR,
                edgecolor="black",
                s=70,
                zorder=3,
                label="hand start",
            )
        goals = _goals(log)
        if len(goals):
            yz.scatter(
                goals[:, 1],
                goals[:, 2],
                color="black",
                marker="*",
                s=250,
                zorder=3,
                label="goals (numbered in order)",
            )
            for number, g in enumerate(goals, 1):
                yz.annotate(
                    str(number),
                    (g[1], g[2]),
                    xytext=(8, 8),
                    textcoords="offset points",
                    fontsize=12,
                    fontweight="bold",
                )
        yz.set_aspect("equal", adjustable="datalim")
        yz.set_xlabel("y [m]")
        yz.set_ylabel("z [m]")
        yz.set_title("path projected on the YZ plane")
        yz.grid(True, alpha=0.3)
        yz.legend(loc="upper left", fontsize=9)

        step = figure.add_subplot(grid[0, 1])
        speed = figure.add_subplot(grid[1, 1], sharex=step)
        face = figure.add_subplot(grid[2, 1], sharex=step)
        turn = figure.add_subplot(grid[3, 1], sharex=step)
        for i, ax in enumerate((step, speed, face, turn)):
            _shade_abnormal(ax, log, label=i == 0)
            ax.grid(True, alpha=0.3)

        step.plot(
            t, np.asarray(log.step_size, dtype=float), color=colour, lw=1.8, label="step size S"
        )
        if not np.isfinite(np.asarray(log.step_size, dtype=float)).any():
            step.text(
                0.5,
                0.5,
                "no step size: not used by this method",
                ha="center",
                va="center",
                transform=step.transAxes,
                color="gray",
            )
        step.set_ylabel("step size S [m]")
        step.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=9)

        speed.plot(t, ee_speed(t, ee), color=colour, lw=1.8, label="gripper speed |dx/dt|")
        speed.plot(
            t,
            np.asarray(log.speed, dtype=float),
            color="black",
            lw=1.2,
            ls="--",
            label="speed setpoint V",
        )
        speed.set_ylabel("speed [m/s]")
        speed.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=9)

        true_expression = np.asarray(log.true_expression)
        face.step(
            t,
            true_expression,
            where="post",
            color="0.6",
            lw=4.0,
            alpha=0.6,
            label="true (scripted)",
        )
        used = np.asarray(log.expression)
        if np.any(used >= 0):
            shown = np.where(used >= 0, used, np.nan)
            face.step(t, shown, where="post", color=colour, lw=1.8, label="read by the method")
        face.set_yticks([int(e) for e in Expression], [_EXPRESSION_LABELS[e] for e in Expression])
        face.set_ylim(-0.4, 3.4)
        face.set_ylabel("expression")
        face.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=9)

        turn.plot(
            t,
            np.degrees(np.asarray(log.turn_angle, dtype=float)),
            color=colour,
            lw=1.8,
            label="head/gaze turning angle",
        )
        threshold = math.degrees(HEAD_TURN_THRESHOLD)
        for sign in (1.0, -1.0):
            turn.axhline(
                sign * threshold,
                color="gray",
                ls=":",
                lw=1.2,
                label=f"±{threshold:.0f}° head-turn threshold" if sign > 0 else None,
            )
        turn.set_ylabel("turning angle [deg]")
        turn.set_xlabel("time [s]")
        turn.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=9)
        for ax in (step, speed, face):
            ax.tick_params(labelbottom=False)

        figure.suptitle(
            f"{_method(log)}: YZ path, step size, speed, expression and turning angle"
            f" — {_where([log])}",
            fontsize=15,
        )
    return Path(path)


# --- separation --------------------------------------------------------------------------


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
        ImportError: matplotlib is not installed.
        ValueError: ``logs`` is empty.
    """
    _require_logs(logs)
    with _figure(path) as figure:
        ax = figure.add_subplot(1, 1, 1)
        low = 0.0
        for log, colour in zip(logs, _colours(logs), strict=True):
            t = np.asarray(log.t, dtype=float)
            separation = np.asarray(log.separation, dtype=float)
            method = _method(log)
            ax.plot(t, separation, color=colour, lw=2.0, label=f"separation ({method})")
            ax.plot(
                t,
                np.asarray(log.protective, dtype=float),
                color=colour,
                lw=1.3,
                ls="--",
                label=f"protective distance ({method})",
            )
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
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=10)
        ax.set_title(f"Robot–human separation — {_where(logs)}", fontsize=15)
    return Path(path)


# --- Monte Carlo -------------------------------------------------------------------------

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
        rows: Metrics rows (:func:`qp_psdapf.metrics.episode_metrics` or
            :func:`qp_psdapf.metrics.read_metrics_csv`).
        path: The PNG file to write.
        d_min: The separation floor to draw [m], if any.

    Returns:
        ``path``.

    Raises:
        ImportError: matplotlib is not installed.
        ValueError: ``rows`` is empty.
    """
    if not rows:
        raise ValueError("no metrics row to plot")
    with _figure(path) as figure:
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
        scenarios = _join([r["scenario"] for r in rows])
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
        ImportError: matplotlib is not installed.
        ValueError: ``rows`` is empty.
    """
    if not rows:
        raise ValueError("no sweep row to plot")
    scenarios = list(dict.fromkeys(str(r["scenario"]) for r in rows))
    methods = list(dict.fromkeys(str(r["method"]) for r in rows))
    with _figure(path) as figure:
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
