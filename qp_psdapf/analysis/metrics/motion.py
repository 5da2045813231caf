"""Smoothness and speed of the gripper, and the split by the person's true face.

``rms_jerk``, ``mean_speed_normal`` and ``mean_speed_abnormal`` of ``metrics.csv``.
Velocities are forward differences: the motion produced by the command of tick
``k`` is ``ee[k+1] - ee[k]``, so the last tick has no speed (NaN).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ...core.exceptions import DataError
from ...human.state import Expression
from .arrays import BoolArray, FloatArray, as_points, as_times, nanmean

__all__ = [
    "ee_speed",
    "mean_speed_abnormal",
    "mean_speed_normal",
    "normal_face",
    "rms_jerk",
]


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
    times = as_times(t)
    x = as_points(ee, "ee")
    if len(x) != times.size:
        raise DataError(f"t has {times.size} samples, ee has {len(x)}")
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
    times = as_times(t)
    x = as_points(ee, "ee")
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
    return nanmean(speed[normal_face(true_expression, true_attentive)])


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
    return nanmean(speed[~normal_face(true_expression, true_attentive)])


#: The radius of ``near_abnormal_*``: the end effector within it is near the person [m].
NEAR_RADIUS = 0.5


def distance_to_person(
    ee: npt.ArrayLike, hand: npt.ArrayLike, elbow: npt.ArrayLike, head: npt.ArrayLike
) -> FloatArray:
    """Distance of the end effector to the person at each tick [m].

    The person is their forearm (the segment from the hand's centre to the elbow)
    and their head's centre; NaN where the person is not logged.

    Args:
        ee: End-effector positions [m], shape (N, 3).
        hand: Hand centres [m], shape (N, 3).
        elbow: Elbows [m], shape (N, 3).
        head: Head centres [m], shape (N, 3).
    """
    x = as_points(ee, "ee")
    a, b, c = as_points(hand, "hand"), as_points(elbow, "elbow"), as_points(head, "head")
    axis = b - a
    length2 = np.einsum("ij,ij->i", axis, axis)
    along = np.einsum("ij,ij->i", x - a, axis) / np.where(length2 > 0.0, length2, 1.0)
    closest = a + np.clip(along, 0.0, 1.0)[:, None] * axis
    forearm = np.linalg.norm(x - closest, axis=1)
    return np.asarray(np.fmin(forearm, np.linalg.norm(x - c, axis=1)))


def near_abnormal(
    t: npt.ArrayLike,
    ee: npt.ArrayLike,
    person_distance: npt.ArrayLike,
    true_expression: npt.ArrayLike,
    true_attentive: npt.ArrayLike,
) -> tuple[float, float]:
    """What the person feels: ``(near_abnormal_s, near_abnormal_mean_speed)``.

    The time the end effector spent within :data:`NEAR_RADIUS` of the person while
    their face was abnormal or they were inattentive [s], and its mean speed over
    those ticks [m/s] (NaN when there were none). The last tick, with no speed, is
    left out of both.

    Args:
        t: Tick times [s], shape (N,).
        ee: End-effector positions [m], shape (N, 3).
        person_distance: :func:`distance_to_person` [m], shape (N,).
        true_expression: Scripted expression codes, shape (N,).
        true_attentive: Whether the person faces the robot, shape (N,).
    """
    times = as_times(t)
    speed = ee_speed(times, ee)[:-1]
    distance = np.asarray(person_distance, dtype=float)[:-1]
    abnormal = ~normal_face(true_expression, true_attentive)[:-1]
    near = abnormal & (distance <= NEAR_RADIUS)
    return float(np.sum(np.diff(times)[near])), nanmean(speed[near])
