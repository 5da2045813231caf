r"""One method's episode against time, the paper's Fig. 3(c, d) and 4(c, d).

Left, the gripper and hand paths projected on the YZ plane; right, against time,
the step size :math:`S`, the speed, the expression and the head/gaze turning angle.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ...human.attention import HEAD_TURN_THRESHOLD
from ...human.state import Expression
from ...sim.log import EpisodeLog
from ..metrics.motion import ee_speed, normal_face
from .common import (
    HAND_COLOUR,
    FloatArray,
    log_method,
    method_colour,
    new_figure,
    phase_goals,
    scenario_and_seed,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_paper_panels"]

_EXPRESSION_LABELS = {
    Expression.NEUTRAL: "0 neutral",
    Expression.SURPRISE: "1 surprise",
    Expression.SAD: "2 sad",
    Expression.HAPPY: "3 happy",
}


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


def plot_paper_panels(log: EpisodeLog, path: str | Path) -> Path:
    r"""One method's episode in the layout of the paper's Fig. 3(c, d) and 4(c, d).

    Left, the gripper (method colour) and hand (green) paths projected on the
    YZ plane, with start circles, goal stars and, when the method predicts it,
    the predicted hand. Right, against time [s]: the step size :math:`S` [m];
    the gripper speed :math:`\lVert \dot x \rVert` (forward differences of
    the logged path) and the method's speed setpoint :math:`V` [m/s]; the
    expression in the paper's coding (0 neutral, 1 surprise, 2 sad, 3 happy),
    true (scripted, or the recording's in ``replay``) and as the method read it; the
    gripper's speed with the elastic ticks shaded; the head/gaze turning angle
    [deg] with the ±22° head-turn threshold. Orange bands mark when the person
    is, in truth, not neutral-and-attentive (the split of ``mean_speed_normal``
    and ``mean_speed_abnormal``).

    Args:
        log: The episode.
        path: The PNG file to write.

    Returns:
        ``path``.

    Raises:
        MissingDependencyError: matplotlib is not installed (an ImportError).
    """
    with new_figure(path) as figure:
        colour = method_colour(log_method(log))
        grid = figure.add_gridspec(4, 2, width_ratios=(1.0, 1.5))
        _draw_yz(figure.add_subplot(grid[:, 0]), log, colour)
        step = figure.add_subplot(grid[0, 1])
        speed = figure.add_subplot(grid[1, 1], sharex=step)
        face = figure.add_subplot(grid[2, 1], sharex=step)
        turn = figure.add_subplot(grid[3, 1], sharex=step)
        for i, ax in enumerate((step, speed, face, turn)):
            _shade_abnormal(ax, log, label=i == 0)
            ax.grid(True, alpha=0.3)
        t = np.asarray(log.t, dtype=float)
        _draw_step_size(step, t, log, colour)
        _draw_speed(speed, t, log, colour)
        _draw_expression(face, t, log, colour)
        _draw_turning_angle(turn, t, log, colour)
        for ax in (step, speed, face):
            ax.tick_params(labelbottom=False)

        figure.suptitle(
            f"{log_method(log)}: YZ path, step size, speed, expression and turning angle"
            f" — {scenario_and_seed([log])}",
            fontsize=15,
        )
    return Path(path)


def _draw_yz(yz: Axes, log: EpisodeLog, colour: str) -> None:
    """The gripper and hand paths on the YZ plane, their starts, the predicted hand, the goals."""
    ee = np.asarray(log.ee, dtype=float)
    hand = np.asarray(log.hand, dtype=float)
    yz.plot(ee[:, 1], ee[:, 2], color=colour, lw=2.0, label=f"gripper ({log_method(log)})")
    yz.plot(hand[:, 1], hand[:, 2], color=HAND_COLOUR, lw=2.0, label="hand")
    predicted = np.asarray(log.predicted_hand, dtype=float)
    finite = np.all(np.isfinite(predicted), axis=1)
    if finite.any():
        p = predicted[finite][:: max(1, int(finite.sum()) // 200)]
        yz.scatter(p[:, 1], p[:, 2], color=HAND_COLOUR, s=8, alpha=0.35, label="predicted hand")
    if len(ee):
        for path, path_colour, label in (
            (ee, colour, "gripper start"),
            (hand, HAND_COLOUR, "hand start"),
        ):
            yz.scatter(
                path[0, 1],
                path[0, 2],
                color=path_colour,
                edgecolor="black",
                s=70,
                zorder=3,
                label=label,
            )
    goals = phase_goals(log)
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
        # Goals visited more than once (or at the same place) get one label: "1, 3".
        places: dict[tuple[float, float], list[int]] = {}
        for number, g in enumerate(goals, 1):
            key = (round(float(g[1]), 2), round(float(g[2]), 2))
            places.setdefault(key, []).append(number)
        for (y, z), numbers in places.items():
            yz.annotate(
                ", ".join(str(n) for n in numbers),
                (y, z),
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


def _legend_right(ax: Axes) -> None:
    """The legend just right of the time panel."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=9)


def _draw_step_size(step: Axes, t: FloatArray, log: EpisodeLog, colour: str) -> None:
    """The step size :math:`S` [m] against time, or a note when the method has none."""
    step.plot(t, np.asarray(log.step_size, dtype=float), color=colour, lw=1.8, label="step size S")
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
    _legend_right(step)


def _draw_speed(speed: Axes, t: FloatArray, log: EpisodeLog, colour: str) -> None:
    """The gripper's speed and the method's speed setpoint :math:`V` [m/s] against time."""
    ee = np.asarray(log.ee, dtype=float)
    speed.plot(t, ee_speed(t, ee), color=colour, lw=1.8, label="gripper speed |dx/dt|")
    speed.plot(
        t,
        np.asarray(log.speed, dtype=float),
        color="black",
        lw=1.2,
        ls="--",
        label="speed setpoint V (the QP: its bound)",
    )
    elastic = np.asarray(log.elastic, dtype=bool)
    if elastic.any():
        # The elastic problem: a body inside its bound; the psychological limits may
        # be lifted then, so the speed may exceed V.
        speed.fill_between(
            t, 0.0, 1.0, where=elastic, transform=speed.get_xaxis_transform(),
            color="tab:red", alpha=0.12, lw=0, label="elastic ticks (limits may be lifted)",
        )  # fmt: skip
    speed.set_ylabel("speed [m/s]")
    _legend_right(speed)


def _draw_expression(face: Axes, t: FloatArray, log: EpisodeLog, colour: str) -> None:
    """The expression against time: true (scripted) and as the method read it."""
    true_expression = np.asarray(log.true_expression)
    face.step(
        t,
        true_expression,
        where="post",
        color="0.6",
        lw=4.0,
        alpha=0.6,
        label="true (the recording's)"
        if log.meta.get("scenario") == "replay"
        else "true (scripted)",
    )
    used = np.asarray(log.expression)
    if np.any(used >= 0):
        shown = np.where(used >= 0, used, np.nan)
        face.step(t, shown, where="post", color=colour, lw=1.8, label="read by the method")
    face.set_yticks([int(e) for e in Expression], [_EXPRESSION_LABELS[e] for e in Expression])
    face.set_ylim(-0.4, 3.4)
    face.set_ylabel("expression")
    _legend_right(face)


def _truth_label(log: EpisodeLog) -> str:
    """What the grey expression trace is: the script's, or the recording's in ``replay``."""
    return "true (the recording's)" if log.meta.get("scenario") == "replay" else "true (scripted)"


def _draw_turning_angle(turn: Axes, t: FloatArray, log: EpisodeLog, colour: str) -> None:
    """The head/gaze turning angle [deg] against time, with the ±22° head-turn threshold."""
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
    _legend_right(turn)
