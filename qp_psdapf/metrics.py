r"""Episode metrics: one row of ``metrics.csv`` per (scenario, seed, method).

Every metric is a pure numpy function of the per-tick series of an
:class:`~qp_psdapf.sim.log.EpisodeLog`, named after the ``metrics.csv`` column it
fills (DESIGN.md, "Metrics (exact definitions)"); :func:`episode_metrics` calls
them all and returns the contract row, :func:`write_metrics_csv` and
:func:`read_metrics_csv` store and load rows, :func:`summarise` aggregates them
per method and :func:`format_table` prints rows for the command line.

Conventions shared by all metrics:

- **Ticks are zero-order holds.** Row ``k`` of a log is the state at ``t[k]`` and
  stands for one control period ``dt`` (``[t_k, t_k + dt)``), so "time with X" is
  the number of ticks with X times ``dt``.
- **Velocities are forward differences.** The motion produced by the command of
  tick ``k`` is ``ee[k+1] - ee[k]``, so the speed of tick ``k`` is that
  difference over ``t[k+1] - t[k]``; the last tick has none (NaN).
- **Goal phases.** The ``goal`` column switches between phases (pick, then
  place); a tick starts a new phase when the goal moved by more than
  :data:`GOAL_SWITCH_TOLERANCE` since the previous tick (:func:`goal_phases`).
- **NaN.** A NaN sample never counts as below a threshold, and the NaN-aware
  statistics (minimum, median, mean) ignore NaN samples; a statistic with no
  finite sample is NaN. No metric raises a warning on an empty or all-NaN input.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple, TypedDict, get_type_hints

import numpy as np
import numpy.typing as npt

from .core.atomic import atomic_open
from .core.exceptions import InputFileError
from .human.state import Expression
from .sim.log import EpisodeLog

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

__all__ = [
    "AVOIDABLE_VALUES",
    "EMPTY_WHEN_NAN",
    "FALL_BACK_RELEASE",
    "FALL_BACK_RISE",
    "FALL_BACK_WINDOW",
    "GOAL_SWITCH_TOLERANCE",
    "METRICS_COLUMNS",
    "METRICS_TYPES",
    "SHARP_TURN_ANGLE",
    "SHARP_TURN_STEP",
    "SUMMARY_COLUMNS",
    "GoalOutcome",
    "MetricsRow",
    "SummaryRow",
    "contact_closing_speed",
    "distance_rise",
    "distance_to_goal",
    "ee_speed",
    "episode_metrics",
    "fall_back_onsets",
    "fall_backs",
    "format_table",
    "goal_outcome",
    "goal_phases",
    "mean_speed_abnormal",
    "mean_speed_normal",
    "min_separation",
    "min_step",
    "normal_face",
    "path_length",
    "qp_fallbacks",
    "read_metrics_csv",
    "resample_path",
    "rms_jerk",
    "sharp_turns",
    "summarise",
    "tick_percentile",
    "time_below",
    "turning_angles",
    "write_metrics_csv",
]

# --- parameters of the definitions -------------------------------------------------------

SHARP_TURN_STEP = 0.005
"""Resampling step of the end-effector path for :func:`sharp_turns` [m] (5 mm)."""

SHARP_TURN_ANGLE = math.radians(45.0)
"""A turn sharper than this between consecutive resampled segments is sharp [rad]."""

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

_TIME_EPS = 1e-9
"""Slack on window edges so that ``t = k * dt`` round-off never drops a sample [s]."""

# --- the contract row --------------------------------------------------------------------


class MetricsRow(TypedDict):
    """The schema of one ``metrics.csv`` row (the public contract), in column order.

    :data:`METRICS_COLUMNS` and :data:`METRICS_TYPES` are derived from it. The
    functions return plain ``dict[str, Any]`` with these keys, in this order,
    so that callers may add keys of their own (a log path, a wall time).

    Attributes:
        scenario: Scenario name.
        seed: Random seed of the episode.
        method: Method name (``apf``, ``sdapf``, ``psdapf``, ``qp_psdapf``, ``mink_ca``).
        success: The final goal was reached (:func:`goal_outcome`).
        time_to_goal_s: Time from the episode start to reaching it [s], NaN if never.
        min_separation_m: :func:`min_separation` [m].
        below_dmin_s: Time with separation below ``d_min`` (:func:`time_below`) [s].
        below_protective_s: Time with separation below the protective distance [s].
        path_length_m: :func:`path_length` of the gripper [m].
        sharp_turns: :func:`sharp_turns` of the gripper path.
        fall_backs: :func:`fall_backs` (progress reversals).
        rms_jerk: :func:`rms_jerk` of the gripper [m/s³].
        mean_speed_normal: :func:`mean_speed_normal` [m/s].
        mean_speed_abnormal: :func:`mean_speed_abnormal` [m/s].
        min_step: :func:`min_step` of the step size :math:`S` [m].
        tick_median_us: Median wall time of the control tick [µs].
        tick_p99_us: 99th percentile of the wall time of the control tick [µs].
        qp_fallbacks: :func:`qp_fallbacks`, ticks whose command was a fallback.
        avoidable: For an episode that went below ``d_min``: ``"true"`` when the
            evasion oracle (:class:`~qp_psdapf.safety.oracle.EvasionOracle`) found
            a motion of this arm that would have kept it, ``"false"`` when it found
            none, ``"unknown"`` when it was not run; empty when the floor held.
        contact_closing_speed: :func:`contact_closing_speed` [m/s]; empty (NaN)
            when the floor held.
    """

    scenario: str
    seed: int
    method: str
    success: bool
    time_to_goal_s: float
    min_separation_m: float
    below_dmin_s: float
    below_protective_s: float
    path_length_m: float
    sharp_turns: int
    fall_backs: int
    rms_jerk: float
    mean_speed_normal: float
    mean_speed_abnormal: float
    min_step: float
    tick_median_us: float
    tick_p99_us: float
    qp_fallbacks: int
    avoidable: str
    contact_closing_speed: float


#: Columns written empty (not ``nan``) when their value is NaN: they only have a
#: value for episodes that went below ``d_min``.
EMPTY_WHEN_NAN = frozenset({"contact_closing_speed"})

#: The values of the ``avoidable`` column.
AVOIDABLE_VALUES = ("true", "false", "unknown", "")

METRICS_COLUMNS: tuple[str, ...] = tuple(MetricsRow.__annotations__)
"""The ``metrics.csv`` columns, in order (DESIGN.md, "The public contract")."""

METRICS_TYPES: Mapping[str, type] = get_type_hints(MetricsRow)
"""The Python type of each column, as :func:`read_metrics_csv` returns it."""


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


SUMMARY_COLUMNS: tuple[str, ...] = tuple(SummaryRow.__annotations__)
"""The columns of :func:`summarise` rows, in order."""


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


# --- small NaN-aware helpers -------------------------------------------------------------


def _finite(values: npt.ArrayLike) -> FloatArray:
    array = np.asarray(values, dtype=float).ravel()
    return array[np.isfinite(array)]


def _nanmin(values: npt.ArrayLike) -> float:
    finite = _finite(values)
    return float(finite.min()) if finite.size else math.nan


def _nanmax(values: npt.ArrayLike) -> float:
    finite = _finite(values)
    return float(finite.max()) if finite.size else math.nan


def _nanmean(values: npt.ArrayLike) -> float:
    finite = _finite(values)
    return float(finite.mean()) if finite.size else math.nan


def _nanmedian(values: npt.ArrayLike) -> float:
    finite = _finite(values)
    return float(np.median(finite)) if finite.size else math.nan


def _points(points: npt.ArrayLike, name: str = "points") -> FloatArray:
    array = np.asarray(points, dtype=float)
    if array.ndim != 2:
        raise ValueError(f"{name} must be an (N, d) array of positions, got shape {array.shape}")
    return array


def _times(t: npt.ArrayLike) -> FloatArray:
    times = np.asarray(t, dtype=float).ravel()
    if times.size > 1 and not np.all(np.diff(times) > 0.0):
        raise ValueError("t must be strictly increasing")
    return times


# --- separation --------------------------------------------------------------------------


def min_separation(separation: npt.ArrayLike) -> float:
    """Smallest separation over the episode (``min_separation_m``).

    Args:
        separation: Minimum surface distance between any robot collision geom
            and any human geom at each tick [m], shape (N,).

    Returns:
        The minimum over the finite samples [m]; NaN when there is none.
        Negative values (penetration) are kept as they are.
    """
    return _nanmin(separation)


def time_below(values: npt.ArrayLike, threshold: npt.ArrayLike, dt: float) -> float:
    r"""Time a series spends strictly below a threshold (``below_dmin_s``, ``below_protective_s``).

    Each tick stands for one control period (zero-order hold), so the time is
    the number of ticks with ``values < threshold`` times ``dt``:

    .. math::

        T_{below} = dt \, \#\{k : v_k < b_k\}

    A tick where either side is NaN does not count.

    Args:
        values: The series, e.g. the separation [m], shape (N,).
        threshold: A scalar bound (``d_min``) or one per tick (the protective
            distance), broadcastable to (N,) [same unit as ``values``].
        dt: Control period [s].

    Returns:
        The time below [s].
    """
    v = np.asarray(values, dtype=float)
    b = np.broadcast_to(np.asarray(threshold, dtype=float), v.shape)
    with np.errstate(invalid="ignore"):
        below = v < b
    return float(np.count_nonzero(below)) * float(dt)


# --- path geometry -----------------------------------------------------------------------


def path_length(points: npt.ArrayLike) -> float:
    r"""Length of the polyline through the positions (``path_length_m``).

    .. math:: L = \sum_k \lVert x_{k+1} - x_k \rVert

    Rows with a NaN are dropped first.

    Args:
        points: Positions [m], shape (N, d).

    Returns:
        The length [m] (0 for fewer than two finite rows).
    """
    p = _points(points)
    p = p[np.all(np.isfinite(p), axis=1)]
    if len(p) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def resample_path(points: npt.ArrayLike, step: float = SHARP_TURN_STEP) -> FloatArray:
    r"""Resample a path into points ``step`` apart along it.

    Walks the polyline from its first point and keeps the point where the path
    first leaves the ball of radius ``step`` around the last kept point (solved
    exactly on the segment that crosses the sphere). Consecutive kept points
    are therefore exactly ``step`` apart. On any path that is straight at the
    ``step`` scale this is resampling every ``step`` of arc length; unlike
    accumulating the polyline's own arc length it is immune to jitter smaller
    than ``step`` (a robot holding still with sub-millimetre noise accumulates
    arc length without bound, which would otherwise create spurious segments
    and turns). The final partial segment (shorter than ``step``) is dropped.
    Rows with a NaN are dropped first.

    Args:
        points: Positions [m], shape (N, 3) (or (N, 2), a path in a plane).
        step: Distance between resampled points [m], > 0.

    Returns:
        The resampled points, shape (M, 3) (or (M, 2)), ``M >= 1`` unless
        ``points`` has no finite row.
    """
    if not step > 0.0:
        raise ValueError(f"step must be > 0, got {step}")
    p = _points(points)
    width = p.shape[1]
    if width not in (2, 3):
        raise ValueError(f"points must be (N, 3) or (N, 2), got shape {p.shape}")
    p = p[np.all(np.isfinite(p), axis=1)]
    if len(p) == 0:
        return np.empty((0, width))
    if width == 2:
        p = np.column_stack([p, np.zeros(len(p))])
    # A sequential walk: plain Python floats are several times faster here than
    # numpy calls on 3-vectors.
    rows: list[list[float]] = p.tolist()
    n = len(rows)
    radius2 = step * step
    ax, ay, az = rows[0]
    kept = [(ax, ay, az)]
    sx, sy, sz = ax, ay, az  # start of the not-yet-scanned part of the current segment
    j = 1
    while j < n:
        m = j  # first vertex at or beyond j outside the ball around the anchor
        while m < n:
            x, y, z = rows[m]
            if (x - ax) ** 2 + (y - ay) ** 2 + (z - az) ** 2 >= radius2:
                break
            m += 1
        if m == n:
            break
        if m != j:
            sx, sy, sz = rows[m - 1]
        x, y, z = rows[m]
        dx, dy, dz = x - sx, y - sy, z - sz
        wx, wy, wz = sx - ax, sy - ay, sz - az
        a = dx * dx + dy * dy + dz * dz
        b = wx * dx + wy * dy + wz * dz
        c = wx * wx + wy * wy + wz * wz - radius2  # < 0: the segment starts inside the ball
        u = min(max((-b + math.sqrt(max(b * b - a * c, 0.0))) / a, 0.0), 1.0)
        ax, ay, az = sx + u * dx, sy + u * dy, sz + u * dz
        kept.append((ax, ay, az))
        sx, sy, sz = ax, ay, az
        j = m
    out = np.asarray(kept)
    return out[:, :width]


def turning_angles(points: npt.ArrayLike) -> FloatArray:
    r"""Turning angle at each interior vertex of a polyline.

    The angle between consecutive segments :math:`u_{i-1} = p_i - p_{i-1}` and
    :math:`u_i = p_{i+1} - p_i` (0 straight on, :math:`\pi` a full reversal),
    computed in the numerically stable form

    .. math::

        \theta_i = 2 \operatorname{atan2}\left(\lVert \hat u_{i-1} - \hat u_i \rVert,
        \lVert \hat u_{i-1} + \hat u_i \rVert\right)

    Args:
        points: Vertices, shape (M, d), consecutive vertices distinct.

    Returns:
        The angles [rad], shape (max(M - 2, 0),).
    """
    p = _points(points)
    if len(p) < 3:
        return np.zeros(0)
    u = np.diff(p, axis=0)
    norms = np.linalg.norm(u, axis=1, keepdims=True)
    u = u / np.where(norms > 0.0, norms, 1.0)
    a, b = u[:-1], u[1:]
    return np.asarray(
        2.0 * np.arctan2(np.linalg.norm(a - b, axis=1), np.linalg.norm(a + b, axis=1))
    )


def sharp_turns(
    points: npt.ArrayLike,
    step: float = SHARP_TURN_STEP,
    angle: float = SHARP_TURN_ANGLE,
    phases: npt.ArrayLike | None = None,
) -> int:
    r"""Number of sharp turns of a path (``sharp_turns``).

    1. Resample the path every ``step`` (5 mm) along it (:func:`resample_path`).
    2. Compute the turning angle between consecutive resampled segments
       (:func:`turning_angles`).
    3. Count the maximal runs of consecutive vertices whose angle exceeds
       ``angle`` (45°): each run is one sharp turn.

    Step 3 counts runs rather than vertices because a corner that falls between
    two resampled points is cut by one chord and its angle splits over the two
    vertices at the chord's ends; for a corner sharper than 90° both halves can
    exceed 45°, and it must still count once. (A 90° corner cut exactly in half
    gives two turns of exactly 45°, not above the threshold, like any angle
    exactly at it.) A turn needs a full segment on each side, so the two ends of
    the path are not vertices and a turn within about two steps (1 cm) of
    either end can be missed: a closed square loop started mid-edge has 4 sharp
    turns, one started at a corner 3.

    With ``phases`` (:func:`goal_phases`), the path is cut at every goal switch
    and the pieces are counted separately, so the deliberate change of direction
    at a pick is not a turn; :func:`episode_metrics` counts the whole path, as
    the contract's definition reads.

    Args:
        points: Positions [m], shape (N, 3) (or (N, 2)).
        step: Resampling step [m].
        angle: Threshold turning angle [rad].
        phases: Phase index of each point, shape (N,); None for one piece.

    Returns:
        The number of sharp turns.
    """
    if phases is not None:
        p = _points(points)
        ph = np.asarray(phases).ravel()
        if ph.shape != (len(p),):
            raise ValueError(f"phases has {ph.size} entries, points has {len(p)} rows")
        return sum(sharp_turns(p[ph == k], step, angle) for k in np.unique(ph))
    theta = turning_angles(resample_path(points, step))
    over = theta > angle
    if over.size == 0:
        return 0
    return int(over[0]) + int(np.count_nonzero(over[1:] & ~over[:-1]))


# --- goals, progress and fall-backs -----------------------------------------------------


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
    g = _points(goal, "goal")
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
    return np.asarray(np.linalg.norm(_points(ee, "ee") - _points(goal, "goal"), axis=1))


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
    times = _times(t)
    d = np.asarray(distance, dtype=float).ravel()
    if d.shape != times.shape:
        raise ValueError(f"t has {times.size} samples, distance has {d.size}")
    ph = np.zeros(d.size, dtype=np.int64) if phases is None else np.asarray(phases).ravel()
    low = d.copy()
    # Both window conditions are monotone in the lag (times increase, phases are
    # contiguous), so the first lag with no valid pair ends the scan.
    for lag in range(1, d.size):
        valid = (times[lag:] - times[:-lag] <= window + _TIME_EPS) & (ph[lag:] == ph[:-lag])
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
        raise ValueError(f"need 0 <= release <= rise, got release={release}, rise={rise}")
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


# --- smoothness and speed ----------------------------------------------------------------


def rms_jerk(t: npt.ArrayLike, ee: npt.ArrayLike) -> float:
    r"""RMS of the third derivative of the end-effector position (``rms_jerk``).

    The jerk is estimated at the log's own rate, without filtering, by the
    third divided difference of each window of four consecutive ticks:

    .. math::

        j_k = 3!\, x[t_k, t_{k+1}, t_{k+2}, t_{k+3}],
        \qquad \text{RMS} = \sqrt{\tfrac{1}{N-3} \sum_k \lVert j_k \rVert^2}

    which is :math:`(x_{k+3} - 3x_{k+2} + 3x_{k+1} - x_k)/dt^3` for a uniform
    period :math:`dt`, and exact for cubic motion at any sampling (so
    :math:`x = t^3` gives 6 and constant velocity gives 0).

    Args:
        t: Tick times [s], strictly increasing, shape (N,).
        ee: End-effector positions [m], shape (N, 3).

    Returns:
        The RMS jerk [m/s³] over the windows without NaN; NaN with fewer than
        four ticks.
    """
    times = _times(t)
    x = _points(ee, "ee")
    if len(x) != times.size:
        raise ValueError(f"t has {times.size} samples, ee has {len(x)}")
    if times.size < 4:
        return math.nan
    f1 = np.diff(x, axis=0) / np.diff(times)[:, None]
    f2 = np.diff(f1, axis=0) / (times[2:] - times[:-2])[:, None]
    f3 = np.diff(f2, axis=0) / (times[3:] - times[:-3])[:, None]
    squared = np.sum((6.0 * f3) ** 2, axis=1)
    squared = squared[np.isfinite(squared)]
    return float(math.sqrt(squared.mean())) if squared.size else math.nan


def ee_speed(t: npt.ArrayLike, ee: npt.ArrayLike) -> FloatArray:
    r"""End-effector speed of each tick, by forward difference.

    .. math:: v_k = \lVert x_{k+1} - x_k \rVert / (t_{k+1} - t_k)

    the speed the command of tick ``k`` produced; the last tick has none.

    Args:
        t: Tick times [s], strictly increasing, shape (N,).
        ee: End-effector positions [m], shape (N, 3).

    Returns:
        Speeds [m/s], shape (N,), NaN at the last tick.
    """
    times = _times(t)
    x = _points(ee, "ee")
    speed = np.full(times.size, math.nan)
    if times.size > 1:
        speed[:-1] = np.linalg.norm(np.diff(x, axis=0), axis=1) / np.diff(times)
    return speed


def normal_face(true_expression: npt.ArrayLike, true_attentive: npt.ArrayLike) -> BoolArray:
    """Ticks where the person, in truth, is neutral and attentive.

    Args:
        true_expression: Scripted expression codes
            (:class:`~qp_psdapf.human.state.Expression`), shape (N,).
        true_attentive: Whether the person faces the robot, shape (N,).

    Returns:
        ``true_expression == NEUTRAL and true_attentive``, shape (N,).
    """
    expression = np.asarray(true_expression).ravel()
    attentive = np.asarray(true_attentive, dtype=bool).ravel()
    return np.asarray((expression == int(Expression.NEUTRAL)) & attentive)


def mean_speed_normal(
    t: npt.ArrayLike,
    ee: npt.ArrayLike,
    true_expression: npt.ArrayLike,
    true_attentive: npt.ArrayLike,
) -> float:
    """Mean end-effector speed while the face is neutral and attentive (``mean_speed_normal``).

    The mean over the ticks where :func:`normal_face` holds of :func:`ee_speed`
    (a time average, ticks being equally long); the last tick, with no speed,
    is left out.

    Args:
        t: Tick times [s], shape (N,).
        ee: End-effector positions [m], shape (N, 3).
        true_expression: Scripted expression codes, shape (N,).
        true_attentive: Whether the person faces the robot, shape (N,).

    Returns:
        The mean speed [m/s]; NaN when no tick qualifies.
    """
    speed = ee_speed(t, ee)
    return _nanmean(speed[normal_face(true_expression, true_attentive)])


def mean_speed_abnormal(
    t: npt.ArrayLike,
    ee: npt.ArrayLike,
    true_expression: npt.ArrayLike,
    true_attentive: npt.ArrayLike,
) -> float:
    """Mean end-effector speed while the face is abnormal or inattentive (``mean_speed_abnormal``).

    The complement of :func:`mean_speed_normal`: the ticks where the scripted
    expression is surprise, sad or happy, or the person looks away.

    Args:
        t: Tick times [s], shape (N,).
        ee: End-effector positions [m], shape (N, 3).
        true_expression: Scripted expression codes, shape (N,).
        true_attentive: Whether the person faces the robot, shape (N,).

    Returns:
        The mean speed [m/s]; NaN when no tick qualifies.
    """
    speed = ee_speed(t, ee)
    return _nanmean(speed[~normal_face(true_expression, true_attentive)])


# --- the method's own series -------------------------------------------------------------


def min_step(step_size: npt.ArrayLike) -> float:
    """Smallest step size :math:`S` the method used (``min_step``).

    Args:
        step_size: :math:`S` at each tick [m], shape (N,).

    Returns:
        The minimum over the finite samples [m]; NaN when there is none.
    """
    return _nanmin(step_size)


def tick_percentile(tick_us: npt.ArrayLike, q: float) -> float:
    """A percentile of the control tick's wall time (``tick_median_us``: 50, ``tick_p99_us``: 99).

    Linear interpolation between order statistics (numpy's default), over the
    finite samples.

    Args:
        tick_us: Wall time of each tick [µs], shape (N,).
        q: Percentile [0–100].

    Returns:
        The percentile [µs]; NaN when there is no finite sample.
    """
    finite = _finite(tick_us)
    return float(np.percentile(finite, q)) if finite.size else math.nan


def qp_fallbacks(fallback: npt.ArrayLike) -> int:
    """Number of ticks whose command was a fallback, not the method's solution (``qp_fallbacks``).

    Args:
        fallback: Fallback flag of each tick, shape (N,).

    Returns:
        The count of ticks.
    """
    return int(np.count_nonzero(np.asarray(fallback, dtype=bool)))


# --- one episode -------------------------------------------------------------------------

_REQUIRED_META = ("scenario", "seed", "method", "d_min", "goal_tolerance")


def contact_closing_speed(
    separation: npt.ArrayLike, closing_speed: npt.ArrayLike, d_min: float
) -> float:
    """The robot's closing speed at the smallest separation below ``d_min`` [m/s].

    The velocity of the robot's witness point of the closest pair along the unit
    normal towards the person (positive = closing), at the tick of the smallest
    separation, when that separation is below ``d_min``; NaN when the floor held.
    ISO/TS 15066 speed and separation monitoring asks for <= 0 at contact.
    """
    sep = np.asarray(separation, dtype=float)
    closing = np.asarray(closing_speed, dtype=float)
    if sep.shape != closing.shape:
        raise ValueError("separation and closing_speed must have the same shape")
    finite = np.isfinite(sep)
    if not finite.any():
        return math.nan
    k = int(np.nanargmin(np.where(finite, sep, np.inf)))
    if not sep[k] < d_min:
        return math.nan
    return float(closing[k])


def episode_metrics(log: EpisodeLog, avoidable: bool | str | None = "unknown") -> dict[str, Any]:
    """All the ``metrics.csv`` columns of one episode, in contract order.

    Args:
        log: The episode; its ``meta`` must hold ``scenario``, ``seed``,
            ``method``, ``d_min`` [m] and ``goal_tolerance`` [m] (``dt`` [s]
            too, else the median tick spacing is used).
        avoidable: The evasion oracle's verdict for the episode (``True``,
            ``False``), or ``"unknown"`` when it was not run; ignored (empty) when
            the floor held.

    Returns:
        The row, keys in :data:`METRICS_COLUMNS` order.

    Raises:
        ValueError: A series has the wrong length or width, ``t`` is not
            strictly increasing, or ``meta`` lacks a required key.
    """
    log.validate()
    missing = [key for key in _REQUIRED_META if key not in log.meta]
    if missing:
        raise ValueError(f"EpisodeLog.meta lacks {', '.join(missing)}")
    meta = log.meta
    t = _times(log.t)
    ee = _points(log.ee, "ee")
    goal = _points(log.goal, "goal")
    dt = log.dt
    goals = meta.get("goals")
    final_goal = goals[-1] if goals else None
    outcome = goal_outcome(t, ee, goal, float(meta["goal_tolerance"]), final_goal=final_goal)
    return dict(
        scenario=str(meta["scenario"]),
        seed=int(meta["seed"]),
        method=str(meta["method"]),
        success=outcome.success,
        time_to_goal_s=outcome.time_to_goal,
        min_separation_m=min_separation(log.separation),
        below_dmin_s=time_below(log.separation, float(meta["d_min"]), dt),
        below_protective_s=time_below(log.separation, log.protective, dt),
        path_length_m=path_length(ee),
        sharp_turns=sharp_turns(ee),
        fall_backs=fall_backs(t, ee, goal),
        rms_jerk=rms_jerk(t, ee),
        mean_speed_normal=mean_speed_normal(t, ee, log.true_expression, log.true_attentive),
        mean_speed_abnormal=mean_speed_abnormal(t, ee, log.true_expression, log.true_attentive),
        min_step=min_step(log.step_size),
        tick_median_us=tick_percentile(log.tick_us, 50.0),
        tick_p99_us=tick_percentile(log.tick_us, 99.0),
        qp_fallbacks=qp_fallbacks(log.fallback),
        avoidable=_avoidable_label(log.separation, float(meta["d_min"]), avoidable),
        contact_closing_speed=contact_closing_speed(
            log.separation, log.closing_speed, float(meta["d_min"])
        ),
    )


def _avoidable_label(separation: npt.ArrayLike, d_min: float, verdict: bool | str | None) -> str:
    below = bool(np.any(np.asarray(separation, dtype=float) < d_min))
    if not below:
        return ""
    if isinstance(verdict, (bool, np.bool_)):
        return "true" if verdict else "false"
    if verdict in ("true", "false", "unknown"):
        return str(verdict)
    return "unknown"


# --- metrics.csv -------------------------------------------------------------------------

_TRUE = {"true", "1", "yes"}
_FALSE = {"false", "0", "no"}


def _format_cell(value: Any, kind: type, column: str) -> str:
    if column == "avoidable":
        if str(value) not in AVOIDABLE_VALUES:
            raise ValueError(f"column avoidable: {value!r} is not one of {AVOIDABLE_VALUES}")
        return str(value)
    if kind is str:
        return str(value)
    if column in EMPTY_WHEN_NAN and isinstance(value, (float, np.floating)) and math.isnan(value):
        return ""
    if kind is bool:
        if isinstance(value, (bool, np.bool_)) or value in (0, 1):
            return "True" if bool(value) else "False"
        raise ValueError(f"column {column}: {value!r} is not a boolean")
    if kind is int:
        if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
            return str(int(value))  # exact, even beyond 2**53 (64-bit seeds)
        number = float(value)
        if not number.is_integer():
            raise ValueError(f"column {column}: {value!r} is not an integer")
        return str(int(number))
    return repr(float(value))  # shortest text that reads back to the same float; 'nan'


def write_metrics_csv(rows: Iterable[Mapping[str, Any]], path: str | Path) -> Path:
    """Write metrics rows as ``metrics.csv``, atomically.

    The file has a header row with exactly :data:`METRICS_COLUMNS`, then one
    line per row. Floats are written with the shortest text that reads back
    to the same float (``repr``), NaN as ``nan``; booleans as ``True`` /
    ``False``. The text goes to a temporary file in the target folder, is
    flushed to disk, then renamed over ``path`` (``os.replace``), so a reader
    sees the old file or the whole new one, never a part; on any error the
    temporary file is removed.

    Args:
        rows: Mappings holding at least every column (other keys are ignored).
        path: The CSV file; missing parent folders are created.

    Returns:
        ``path``.

    Raises:
        ValueError: A row lacks a column or has a value of the wrong type.
    """
    path = Path(path)
    lines: list[list[str]] = [list(METRICS_COLUMNS)]
    for index, row in enumerate(rows):
        missing = [c for c in METRICS_COLUMNS if c not in row]
        if missing:
            raise ValueError(f"metrics row {index} lacks {', '.join(missing)}")
        lines.append([_format_cell(row[c], METRICS_TYPES[c], c) for c in METRICS_COLUMNS])
    with atomic_open(path, "w", newline="", encoding="utf-8") as handle:
        csv.writer(handle, lineterminator="\n").writerows(lines)
    return path


def _parse_cell(text: str, kind: type, column: str = "") -> Any:
    """Parse one cell; ValueError with the reason when it does not parse."""
    if column == "avoidable":
        value = text.strip().lower()
        if value not in AVOIDABLE_VALUES:
            raise ValueError(f"{text!r} is not one of true, false, unknown or empty")
        return value
    if kind is str:
        return text
    if column in EMPTY_WHEN_NAN and not text.strip():
        return math.nan
    stripped = text.strip()
    if kind is bool:
        lowered = stripped.lower()
        if lowered in _TRUE:
            return True
        if lowered in _FALSE:
            return False
        raise ValueError(f"{text!r} is not a boolean (True/False)")
    if kind is int:
        try:
            return int(stripped)
        except ValueError:
            pass
        try:
            number = float(stripped)
        except ValueError:
            raise ValueError(f"{text!r} is not an integer") from None
        if not number.is_integer():
            raise ValueError(f"{text!r} is not an integer")
        return int(number)
    try:
        return float(stripped)
    except ValueError:
        raise ValueError(f"{text!r} is not a number") from None


def read_metrics_csv(path: str | Path) -> list[dict[str, Any]]:
    """Read a ``metrics.csv`` written by :func:`write_metrics_csv`.

    The header must name exactly the :data:`METRICS_COLUMNS` (any order), each
    once; every cell is converted to its :data:`METRICS_TYPES` type (``nan``
    reads as NaN). Blank lines are skipped.

    Args:
        path: The CSV file.

    Returns:
        The rows, keys in :data:`METRICS_COLUMNS` order, in file order.

    Raises:
        InputFileError: The file is missing or unreadable, the header is wrong,
            a line has the wrong number of cells, or a cell does not parse;
            the message names the file, the 1-based line and column and the
            column name.
    """
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.reader(handle)
            try:
                header = next(reader)
            except StopIteration:
                raise InputFileError(path, "empty file: no header row") from None
            names = [h.strip() for h in header]
            duplicates = sorted({n for n in names if names.count(n) > 1})
            missing = [c for c in METRICS_COLUMNS if c not in names]
            unknown = [n for n in names if n not in METRICS_TYPES]
            if duplicates or missing or unknown:
                problems = []
                if missing:
                    problems.append(f"missing column(s) {', '.join(missing)}")
                if unknown:
                    problems.append(f"unknown column(s) {', '.join(unknown)}")
                if duplicates:
                    problems.append(f"duplicate column(s) {', '.join(duplicates)}")
                raise InputFileError(path, "not a metrics.csv header: " + "; ".join(problems), 1)
            rows: list[dict[str, Any]] = []
            for cells in reader:
                line = reader.line_num
                if not cells or all(not c.strip() for c in cells):
                    continue
                if len(cells) != len(names):
                    raise InputFileError(
                        path, f"expected {len(names)} cells, found {len(cells)}", line
                    )
                values: dict[str, Any] = {}
                for column, (name, text) in enumerate(zip(names, cells, strict=True), start=1):
                    try:
                        values[name] = _parse_cell(text, METRICS_TYPES[name], name)
                    except ValueError as error:
                        raise InputFileError(
                            path, f"column {name}: {error}", line, column
                        ) from None
                rows.append({c: values[c] for c in METRICS_COLUMNS})
    except OSError as error:
        raise InputFileError(path, f"cannot read: {error.strerror or error}") from error
    except UnicodeDecodeError as error:
        raise InputFileError(path, f"not UTF-8 text: {error.reason}") from error
    except csv.Error as error:
        raise InputFileError(path, f"malformed CSV: {error}") from error
    return rows


# --- aggregation and display -------------------------------------------------------------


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
                median_time_to_goal_s=_nanmedian(times),
                median_sharp_turns=_nanmedian(column("sharp_turns")),
                median_fall_backs=_nanmedian(column("fall_backs")),
                mean_sharp_turns=_nanmean(column("sharp_turns")),
                mean_fall_backs=_nanmean(column("fall_backs")),
                min_separation_m=_nanmin(column("min_separation_m")),
                episodes_avoidable=sum(str(r.get("avoidable", "")) == "true" for r in group),
                max_contact_closing_speed=_nanmax(column("contact_closing_speed")),
            )
        )
    return summary


def _format_value(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        number = float(value)
        if not math.isfinite(number):
            return str(number)
        if number != 0.0 and (abs(number) >= 1e5 or abs(number) < 1e-3):
            return f"{number:.3e}"
        return f"{number:.4g}" if abs(number) < 1000 else f"{number:.0f}"
    return str(value)


def format_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str] | None = None) -> str:
    """Render rows as a fixed-width text table (for the command line).

    Numbers are right-aligned with four significant digits (scientific
    notation outside [1e-3, 1e5)), text left-aligned, booleans as yes/no, and
    a missing key as ``-``. Each column is as wide as its widest cell.

    Args:
        rows: The rows.
        columns: The columns to show, in order; default the keys of the first row.

    Returns:
        The header line, a rule of dashes, one line per row; no trailing newline.
    """
    if columns is None:
        columns = list(rows[0]) if rows else []
    cells = [[_format_value(row[c]) if c in row else "-" for c in columns] for row in rows]
    numeric = [
        all(
            isinstance(row.get(c), (int, float, np.integer, np.floating))
            and not isinstance(row.get(c), (bool, np.bool_))
            for row in rows
            if c in row
        )
        for c in columns
    ]
    widths = [max([len(c)] + [len(line[i]) for line in cells]) for i, c in enumerate(columns)]

    def render(values: Sequence[str]) -> str:
        parts = [
            v.rjust(w) if right else v.ljust(w)
            for v, w, right in zip(values, widths, numeric, strict=True)
        ]
        return "  ".join(parts).rstrip()

    lines = [render(list(columns)), "  ".join("-" * w for w in widths)]
    lines.extend(render(line) for line in cells)
    return "\n".join(lines)
