"""Progress towards the goals: goal phases, fall-backs and whether the goal was reached.

``success``, ``time_to_goal_s`` and ``fall_backs`` of ``metrics.csv``. The ``goal``
column switches between phases (pick, then place); a tick starts a new phase when
the goal moved by more than :data:`GOAL_SWITCH_TOLERANCE` since the previous tick
(:func:`goal_phases`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError, DataError
from .arrays import TIME_EPS, FloatArray, IntArray, as_points, as_times

__all__ = [
    "FALL_BACK_RELEASE",
    "FALL_BACK_RISE",
    "FALL_BACK_WINDOW",
    "GOAL_SWITCH_TOLERANCE",
    "GoalOutcome",
    "distance_rise",
    "distance_to_goal",
    "fall_back_onsets",
    "fall_backs",
    "goal_outcome",
    "goal_phases",
]

FALL_BACK_RISE = 0.01
"""Growth of the goal distance within :data:`FALL_BACK_WINDOW` that makes a fall-back [m]."""

FALL_BACK_WINDOW = 0.2
"""The time window over which the growth of the goal distance is measured [s]."""

FALL_BACK_RELEASE = 0.005
"""A fall-back event ends once the growth over the window is at most this [m].

Half of :data:`FALL_BACK_RISE`: the hysteresis that makes one jerky retreat (whose
rate dips just under the threshold and back) count once.
"""

GOAL_SWITCH_TOLERANCE = 1e-3
"""A goal that moves by more than this between two ticks starts a new phase [m]."""


class GoalOutcome(NamedTuple):
    """Whether and when an episode reached its final goal.

    Attributes:
        success: The final goal was reached.
        time_to_goal: Time from the first tick to the first tick that reached it
            [s]; NaN when never reached.
        tick: Index of that tick, -1 when never reached.
    """

    success: bool
    time_to_goal: float
    tick: int


def goal_phases(goal: npt.ArrayLike, tolerance: float = GOAL_SWITCH_TOLERANCE) -> IntArray:
    """Phase index of each tick: 0, then +1 at every goal switch.

    A tick starts a new phase when its goal is more than ``tolerance`` away
    from the previous tick's goal (pick, then place).

    Args:
        goal: The goal of each tick [m], shape (N, 3).
        tolerance: Smallest goal jump that is a switch [m].

    Returns:
        Non-decreasing phase indices, shape (N,).
    """
    g = as_points(goal, "goal")
    if len(g) == 0:
        return np.zeros(0, dtype=np.int64)
    with np.errstate(invalid="ignore"):
        jumps = np.linalg.norm(np.diff(g, axis=0), axis=1) > tolerance
    return np.concatenate([[0], np.cumsum(jumps)]).astype(np.int64)


def distance_to_goal(ee: npt.ArrayLike, goal: npt.ArrayLike) -> FloatArray:
    r"""Distance from the end effector to the current goal, :math:`\lVert x_k - g_k \rVert` [m].

    Args:
        ee: End-effector positions [m], shape (N, 3).
        goal: The current goal at each tick [m], shape (N, 3).

    Returns:
        Distances [m], shape (N,).
    """
    return np.asarray(np.linalg.norm(as_points(ee, "ee") - as_points(goal, "goal"), axis=1))


def distance_rise(
    t: npt.ArrayLike,
    distance: npt.ArrayLike,
    phases: npt.ArrayLike | None = None,
    window: float = FALL_BACK_WINDOW,
) -> FloatArray:
    r"""How much a distance grew over the trailing window, within the current phase.

    .. math::

        r_k = d_k - \min \{ d_i : t_k - W \le t_i \le t_k,\ \text{phase}_i = \text{phase}_k \}

    :math:`r_k \ge 0`, and :math:`r_k = 0` at the first tick of each phase.

    Args:
        t: Tick times [s], strictly increasing, shape (N,).
        distance: The distance to the goal [m], shape (N,).
        phases: Phase index of each tick (:func:`goal_phases`); one phase if None.
        window: :math:`W` [s].

    Returns:
        :math:`r` [m], shape (N,) (NaN where ``distance`` is NaN).
    """
    times = as_times(t)
    d = np.asarray(distance, dtype=float).ravel()
    if d.shape != times.shape:
        raise DataError(f"t has {times.size} samples, distance has {d.size}")
    ph = np.zeros(d.size, dtype=np.int64) if phases is None else np.asarray(phases).ravel()
    low = d.copy()
    # Both window conditions are monotone in the lag (times increase, phases are
    # contiguous), so the first lag with no valid pair ends the scan.
    for lag in range(1, d.size):
        valid = (times[lag:] - times[:-lag] <= window + TIME_EPS) & (ph[lag:] == ph[:-lag])
        if not valid.any():
            break
        low[lag:] = np.where(valid, np.fmin(low[lag:], d[:-lag]), low[lag:])
    return np.asarray(d - low)


def fall_back_onsets(
    t: npt.ArrayLike,
    ee: npt.ArrayLike,
    goal: npt.ArrayLike,
    rise: float = FALL_BACK_RISE,
    window: float = FALL_BACK_WINDOW,
    release: float = FALL_BACK_RELEASE,
    goal_tolerance: float = GOAL_SWITCH_TOLERANCE,
) -> IntArray:
    r"""The ticks at which fall-backs (progress reversals) begin.

    1. :math:`d_k` = distance to the current goal (:func:`distance_to_goal`);
       phases from the goal switches (:func:`goal_phases`).
    2. :math:`r_k` = growth of :math:`d` over the trailing ``window`` (0.2 s)
       within the current phase (:func:`distance_rise`).
    3. A two-threshold (Schmitt) trigger on :math:`r`: an event begins at a tick
       with :math:`r_k >` ``rise`` (1 cm) while no event is open; it stays open
       while :math:`r_k >` ``release`` (5 mm) and closes at the first tick with
       :math:`r_k \le` ``release`` (or a NaN). A goal switch closes any open
       event, because :math:`r = 0` at the first tick of a phase and the window
       never reaches into the previous phase: the jump of the goal distance at a
       switch is never a fall-back.

    A single retreat therefore counts once however long it lasts, even when its
    rate dips just under the threshold; a retreat, a pause longer than the
    window, and a second retreat count twice; a slow drift away (under 1 cm in
    any 0.2 s) never counts, however far it goes.

    Args:
        t: Tick times [s], strictly increasing, shape (N,).
        ee: End-effector positions [m], shape (N, 3).
        goal: The current goal at each tick [m], shape (N, 3).
        rise: Growth within ``window`` that starts an event [m].
        window: The window [s].
        release: Growth within ``window`` at or below which an event ends [m],
            ``<= rise``.
        goal_tolerance: Goal jump that starts a new phase [m].

    Returns:
        Indices of the first tick of each event, increasing.
    """
    if not 0.0 <= release <= rise:
        raise ConfigError(f"need 0 <= release <= rise, got release={release}, rise={rise}")
    r = distance_rise(t, distance_to_goal(ee, goal), goal_phases(goal, goal_tolerance), window)
    with np.errstate(invalid="ignore"):
        on = r > rise
        off = ~(r > release)
    decisive = on | off
    last = np.maximum.accumulate(np.where(decisive, np.arange(r.size), -1))
    state = np.where(last >= 0, on[np.maximum(last, 0)], False)
    starts = state & ~np.concatenate([[False], state[:-1]])
    return np.flatnonzero(starts).astype(np.int64)


def fall_backs(
    t: npt.ArrayLike,
    ee: npt.ArrayLike,
    goal: npt.ArrayLike,
    rise: float = FALL_BACK_RISE,
    window: float = FALL_BACK_WINDOW,
    release: float = FALL_BACK_RELEASE,
    goal_tolerance: float = GOAL_SWITCH_TOLERANCE,
) -> int:
    """Number of fall-backs: the distance to the current goal grows by > 1 cm within 0.2 s.

    Counts distinct events, as detected by :func:`fall_back_onsets` (which
    documents the algorithm and the arguments).

    Returns:
        The number of fall-back events (``fall_backs``).
    """
    return int(fall_back_onsets(t, ee, goal, rise, window, release, goal_tolerance).size)


def goal_outcome(
    t: npt.ArrayLike,
    ee: npt.ArrayLike,
    goal: npt.ArrayLike,
    tolerance: float,
    goal_tolerance: float = GOAL_SWITCH_TOLERANCE,
    final_goal: npt.ArrayLike | None = None,
) -> GoalOutcome:
    r"""Whether the episode reached its final goal, and when (``success``, ``time_to_goal_s``).

    The final goal is the task's last one (``final_goal``, from ``meta["goals"]``;
    ``goal[-1]`` when not given); a method that never got to it (still on an
    earlier goal when the episode ends) fails. Success is the first tick
    :math:`k` of the episode's last phase (:func:`goal_phases`), when that phase's
    goal is the final goal, with :math:`\lVert x_k - g_k \rVert \le` ``tolerance``;
    passing through the place position while still going to the pick position
    does not count. The time to goal is :math:`t_k - t_0`.

    Args:
        t: Tick times [s], shape (N,).
        ee: End-effector positions [m], shape (N, 3).
        goal: The current goal at each tick [m], shape (N, 3).
        tolerance: Distance at which a goal is reached [m] (``meta["goal_tolerance"]``).
        goal_tolerance: Goal jump that starts a new phase [m].
        final_goal: The task's last goal [m]; ``None`` takes ``goal[-1]``.

    Returns:
        The outcome.
    """
    times = np.asarray(t, dtype=float).ravel()
    if times.size == 0:
        return GoalOutcome(False, math.nan, -1)
    phases = goal_phases(goal, goal_tolerance)
    if final_goal is not None:
        last = np.asarray(goal, dtype=float)[-1]
        if float(np.linalg.norm(last - np.asarray(final_goal, dtype=float))) > goal_tolerance:
            return GoalOutcome(False, math.nan, -1)
    d = distance_to_goal(ee, goal)
    with np.errstate(invalid="ignore"):
        reached = (phases == phases[-1]) & (d <= tolerance)
    hits = np.flatnonzero(reached)
    if hits.size == 0:
        return GoalOutcome(False, math.nan, -1)
    k = int(hits[0])
    return GoalOutcome(True, float(times[k] - times[0]), k)
