"""The NaN-aware statistics and the input checks every metric shares.

A NaN sample never counts: the statistics here ignore it, and a statistic with no
finite sample is NaN (never a warning). The checks turn what a caller handed in
into float arrays of the documented shape, or raise :class:`DataError`.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ...core.exceptions import DataError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

__all__ = [
    "TIME_EPS",
    "BoolArray",
    "FloatArray",
    "IntArray",
    "as_points",
    "as_times",
    "finite",
    "nanmax",
    "nanmean",
    "nanmedian",
    "nanmin",
]

TIME_EPS = 1e-9
"""Slack on window edges so that ``t = k * dt`` round-off never drops a sample [s]."""


def finite(values: npt.ArrayLike) -> FloatArray:
    """The finite samples of ``values``, flattened (same unit as ``values``)."""
    array = np.asarray(values, dtype=float).ravel()
    return array[np.isfinite(array)]


def nanmin(values: npt.ArrayLike) -> float:
    """The smallest finite sample; NaN when there is none."""
    samples = finite(values)
    return float(samples.min()) if samples.size else math.nan


def nanmax(values: npt.ArrayLike) -> float:
    """The largest finite sample; NaN when there is none."""
    samples = finite(values)
    return float(samples.max()) if samples.size else math.nan


def nanmean(values: npt.ArrayLike) -> float:
    """The mean of the finite samples; NaN when there is none."""
    samples = finite(values)
    return float(samples.mean()) if samples.size else math.nan


def nanmedian(values: npt.ArrayLike) -> float:
    """The median of the finite samples; NaN when there is none."""
    samples = finite(values)
    return float(np.median(samples)) if samples.size else math.nan


def as_points(points: npt.ArrayLike, name: str = "points") -> FloatArray:
    """Positions as an (N, d) float array [m].

    Raises:
        DataError: ``points`` is not two-dimensional.
    """
    array = np.asarray(points, dtype=float)
    if array.ndim != 2:
        raise DataError(f"{name} must be an (N, d) array of positions, got shape {array.shape}")
    return array


def as_times(t: npt.ArrayLike) -> FloatArray:
    """Tick times as a flat float array [s].

    Raises:
        DataError: The times are not strictly increasing.
    """
    times = np.asarray(t, dtype=float).ravel()
    if times.size > 1 and not np.all(np.diff(times) > 0.0):
        raise DataError("t must be strictly increasing")
    return times
