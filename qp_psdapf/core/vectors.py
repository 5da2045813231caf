"""Checked numbers, counts and 3-vectors: configuration values and measurements read every tick."""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Real

import numpy as np
import numpy.typing as npt

from .exceptions import ConfigError

Vec3Like = Sequence[float] | npt.NDArray[np.float64]
"""Three numbers: a tuple, list or shape-(3,) array (stored as a tuple of floats)."""


def vec3(name: str, value: Vec3Like) -> tuple[float, float, float]:
    """``value`` as three finite plain floats.

    Raises:
        ConfigError: Not three finite numbers (the message starts with ``name``).
    """
    a = np.asarray(value, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ConfigError(f"{name} must be three finite numbers, got {value!r}")
    return (float(a[0]), float(a[1]), float(a[2]))


_FLOAT64 = np.dtype(np.float64)  # compared with ==: pybind11 and numba make dtypes of their own


def three_floats(value: object) -> tuple[float, float, float] | None:
    """``value`` as three plain floats (finite or not), or ``None`` when it is not three numbers.

    For measurements read every tick: a shape-(3,) float64 array is read without a
    copy; anything else is converted, and what does not convert is ``None``, not an
    exception.
    """
    if type(value) is np.ndarray and value.shape == (3,) and value.dtype == _FLOAT64:
        x, y, z = value.tolist()
        return x, y, z
    try:
        array = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if array.shape != (3,):
        return None
    x, y, z = array.tolist()
    return x, y, z


def finite_three_floats(value: object) -> tuple[float, float, float] | None:
    """``value`` as three finite plain floats, or ``None`` (not three numbers, or not finite)."""
    floats = three_floats(value)
    if floats is None or not math.isfinite(floats[0] + floats[1] + floats[2]):
        return None
    return floats


_NUMBERS = (float, int, np.floating, np.integer)  # concrete types: faster than the ABC


def real_number(value: object) -> float | None:
    """``value`` as a float when it is a real number (a bool included), else ``None``.

    Strings, arrays and ``None`` are no number; NaN and infinities are (the caller
    decides what they mean).
    """
    if isinstance(value, _NUMBERS) or isinstance(value, Real):  # noqa: SIM101
        return float(value)
    return None


def check_count(name: str, value: object, low: int, high: int) -> None:
    """Refuse ``value`` unless it is an integer in ``[low, high]`` (a bool is not).

    Raises:
        ConfigError: Not an integer (a float, even a whole one, or NaN), or out of
            range (the message starts with ``name``).
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ConfigError(f"{name} must be an integer, got {value!r}")
    if not low <= int(value) <= high:
        raise ConfigError(f"{name} must be in [{low}, {high}], got {value!r}")


__all__ = [
    "Vec3Like",
    "check_count",
    "finite_three_floats",
    "real_number",
    "three_floats",
    "vec3",
]
