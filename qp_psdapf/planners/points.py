"""Checked 3-vectors and the small vector sums the planners need, each tick.

The planners handle one end effector and at most two hand points, so these
work on single 3-vectors (a stack of hand points at most) with plain float
arithmetic where numpy's per-call overhead would dominate.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ObservationError
from ..human.state import HandState

FloatArray = npt.NDArray[np.float64]

FORCE_EPS = 1e-12
"""Net forces below this norm give no direction (the end effector holds still)."""


def checked_point(name: str, value: npt.ArrayLike) -> FloatArray:
    """``value`` as a finite 3-vector (float64, shape (3,)).

    Raises:
        ObservationError: If it is not a finite 3-vector (the message names ``name``).
    """
    arr = np.asarray(value, dtype=float)
    # v @ v is finite iff every component is (short of 1e154 m), and is cheaper than isfinite.
    if arr.shape != (3,) or not math.isfinite(float(arr @ arr)):
        raise ObservationError(f"{name} must be a finite 3-vector, got {value!r}")
    return arr


def length(v: FloatArray) -> float:
    """Euclidean length of a 3-vector, in its own units."""
    return math.sqrt(float(v @ v))


def direction(v: FloatArray) -> FloatArray:
    """The unit vector along a force [-], or zero when its norm is below :data:`FORCE_EPS`."""
    n = length(v)
    return v / n if n > FORCE_EPS else np.zeros(3)


def total(rows: FloatArray) -> FloatArray:
    """Sum the per-obstacle forces, shape (k, 3) -> (3,)."""
    return rows[0] if len(rows) == 1 else rows.sum(axis=0)


def hand_point(hand: HandState) -> tuple[FloatArray, FloatArray]:
    """The hand's measured position [m] and velocity [m/s], each checked, shape (3,).

    Raises:
        ObservationError: If either is not a finite 3-vector.
    """
    return (
        checked_point("hand.position", hand.position),
        checked_point("hand.velocity", hand.velocity),
    )


__all__ = ["FORCE_EPS", "checked_point", "direction", "hand_point", "length", "total"]
