"""Path geometry of the gripper: its length and its sharp turns.

``path_length_m`` and ``sharp_turns`` of ``metrics.csv``, and the resampling and
turning angles they are made of.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError, DataError
from .arrays import FloatArray, as_points

__all__ = [
    "SHARP_TURN_ANGLE",
    "SHARP_TURN_STEP",
    "path_length",
    "resample_path",
    "sharp_turns",
    "turning_angles",
]

SHARP_TURN_STEP = 0.005
"""Resampling step of the end-effector path for :func:`sharp_turns` [m] (5 mm)."""

SHARP_TURN_ANGLE = math.radians(45.0)
"""A turn sharper than this between consecutive resampled segments is sharp [rad]."""


def path_length(points: npt.ArrayLike) -> float:
    r"""Length of the polyline through the positions (``path_length_m``).

    .. math:: L = \sum_k \lVert x_{k+1} - x_k \rVert

    Rows with a NaN are dropped first.

    Args:
        points: Positions [m], shape (N, d).

    Returns:
        The length [m] (0 for fewer than two finite rows).
    """
    p = as_points(points)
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
        raise ConfigError(f"step must be > 0, got {step}")
    p = as_points(points)
    width = p.shape[1]
    if width not in (2, 3):
        raise DataError(f"points must be (N, 3) or (N, 2), got shape {p.shape}")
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
    p = as_points(points)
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
        p = as_points(points)
        ph = np.asarray(phases).ravel()
        if ph.shape != (len(p),):
            raise DataError(f"phases has {ph.size} entries, points has {len(p)} rows")
        return sum(sharp_turns(p[ph == k], step, angle) for k in np.unique(ph))
    theta = turning_angles(resample_path(points, step))
    over = theta > angle
    if over.size == 0:
        return 0
    return int(over[0]) + int(np.count_nonzero(over[1:] & ~over[:-1]))
