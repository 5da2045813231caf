"""Separation metrics: how close the robot came to the person, and for how long.

``min_separation_m``, ``below_dmin_s``, ``below_protective_s`` and
``contact_closing_speed`` of ``metrics.csv``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ...core.exceptions import DataError
from .arrays import nanmin

__all__ = ["contact_closing_speed", "min_separation", "time_below"]


def min_separation(separation: npt.ArrayLike) -> float:
    """Smallest separation over the episode (``min_separation_m``).

    Args:
        separation: Minimum surface distance between any robot collision geom
            and any human geom at each tick [m], shape (N,).

    Returns:
        The minimum over the finite samples [m]; NaN when there is none.
        Negative values (penetration) are kept as they are.
    """
    return nanmin(separation)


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


def contact_closing_speed(
    separation: npt.ArrayLike, closing_speed: npt.ArrayLike, d_min: float
) -> float:
    """The robot's closing speed at the smallest separation below ``d_min`` [m/s].

    The velocity of the robot's witness point of the closest pair along the unit
    normal towards the person (positive = closing), at the tick of the smallest
    separation, when that separation is below ``d_min``; NaN when the floor held.
    ISO/TS 15066 speed and separation monitoring asks for <= 0 at contact.

    Args:
        separation: The separation at each tick [m], shape (N,).
        closing_speed: The robot's closing speed at each tick [m/s], shape (N,).
        d_min: The separation floor [m].

    Returns:
        The closing speed [m/s]; NaN when the floor held.

    Raises:
        DataError: The two series have different shapes.
    """
    sep = np.asarray(separation, dtype=float)
    closing = np.asarray(closing_speed, dtype=float)
    if sep.shape != closing.shape:
        raise DataError("separation and closing_speed must have the same shape")
    finite = np.isfinite(sep)
    if not finite.any():
        return math.nan
    k = int(np.nanargmin(np.where(finite, sep, np.inf)))
    if not sep[k] < d_min:
        return math.nan
    return float(closing[k])
