r"""Vector helpers shared by the field equations, in a batch and a one-point form.

Batch helpers work on numpy stacks of 3-vectors, shape ``(..., 3)``; the point
helpers (:func:`point3`, :func:`norm3`, :func:`unit3`) work on one 3-vector held
as three floats. The controller evaluates the equations once per tick on single
3-vectors, where numpy's per-call overhead (microseconds) dwarfs the
arithmetic, so the equations take a float fast path for finite single points
and the batch path for anything else. Both forms use the same floors and
hypot-based norms, so they agree to rounding: :func:`math.hypot` and
:func:`numpy.hypot` may differ in the last bit (``tests/test_fields_vectorised.py`` compares
every fast path with its batch path).

Where the two paths share a formula, it is written once over a :data:`Real`
(a float or an array) and given the matching ``maximum``: the builtin :func:`max`
for floats (:data:`FLOAT_MAX`), :func:`numpy.maximum` for arrays
(:data:`ARRAY_MAX`); likewise for ``minimum``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TypeVar

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
Point3 = tuple[float, float, float]
"""One 3-vector as three plain floats [m] or [m/s]."""

Real = TypeVar("Real", float, FloatArray)
"""A scalar formula's operand: one float (fast path) or an array (batch path)."""

Bound = Callable[[Real, Real | float], Real]
"""``maximum`` or ``minimum`` of two operands (or one and a float), of the operands' kind."""

FLOAT_MAX: Bound[float] = max
FLOAT_MIN: Bound[float] = min
ARRAY_MAX: Bound[FloatArray] = np.maximum
ARRAY_MIN: Bound[FloatArray] = np.minimum

HALF_PI = np.pi / 2.0

DISTANCE_EPS = 1e-6
"""Smallest distance the fields divide by [m] (1 µm).

Small enough never to matter at the scale of an arm and a hand (the planners
keep centimetres of separation), large enough that :math:`1/p^4` stays far from
float64 overflow, so :math:`p \\to 0` gives a large finite force, not ``inf``.
"""

_T = TypeVar("_T", bound=np.generic)

_TINY = float(np.finfo(float).tiny)
"""Divisor floor for unit vectors: v / max(|v|, _TINY) is 0 for v = 0."""

SMALL_LENGTH = 2.0**-500
"""Below this length (~3e-151) a vector is rescaled before it is normalised."""

UPSCALE = 2.0**600
"""Exact (power-of-two) rescaling of tiny vectors, so subnormal ones normalise to length 1."""

_vecdot = getattr(np, "vecdot", None)


def as_floats(a: ArrayLike) -> FloatArray:
    """``a`` as a float64 array (no copy when it is one already)."""
    return np.asarray(a, dtype=float)


# Small-array numpy calls cost microseconds each, and the QP controller calls the
# equations every tick: prefer one ufunc to a reduction or an np.where.
def dot(a: FloatArray, b: FloatArray) -> FloatArray:
    r"""Dot product along the last axis, :math:`a \cdot b`, shape (...)."""
    if _vecdot is not None:
        return np.asarray(_vecdot(a, b))
    return np.asarray(np.einsum("...i,...i->...", a, b))  # numpy < 2.0


def norm(v: FloatArray) -> FloatArray:
    """Euclidean length along the last axis, shape (...), in the units of ``v``."""
    # hypot, unlike sqrt(v . v), neither underflows (|v| < 1e-154) nor overflows.
    return np.asarray(np.hypot(np.hypot(v[..., 0], v[..., 1]), v[..., 2]))


def col(a: npt.NDArray[_T]) -> npt.NDArray[_T]:
    """Give a per-item array (...) a trailing axis so it scales (..., 3) vectors."""
    return a[..., None] if a.ndim else a


def unit(v: FloatArray, length: FloatArray) -> FloatArray:
    """``v / length`` along the last axis (``length = |v|``), zero where it is 0.

    Vectors shorter than ``2**-500`` are first scaled up by a power of two (exact),
    so a subnormal ``v`` still gives a vector of length 1: dividing by a floor of
    the smallest normal float, or by a subnormal length, would not.

    Args:
        v: Vectors, shape (..., 3), any unit.
        length: Their lengths :func:`norm` ``(v)``, shape (...).

    Returns:
        Unit vectors [-], shape (..., 3); the zero vector where ``length`` is 0.
    """
    small = length < SMALL_LENGTH
    if np.any(small):
        v = np.asarray(np.where(col(small), v * UPSCALE, v))
        length = norm(v)
    return np.asarray(v / col(np.maximum(length, _TINY)))


def point3(a: object) -> Point3 | None:
    """``a`` as three finite floats if it is a finite 3-vector, else ``None``.

    Only a shape-(3,) ndarray or a tuple or list of three numbers counts: a stack,
    a non-finite component or anything else gives ``None`` (the batch path).
    """
    if type(a) is np.ndarray:
        if a.shape != (3,):
            return None
        x, y, z = float(a[0]), float(a[1]), float(a[2])
    elif isinstance(a, (tuple, list)) and len(a) == 3:
        try:
            x, y, z = float(a[0]), float(a[1]), float(a[2])
        except (TypeError, ValueError):
            return None
    else:
        return None
    if math.isfinite(x + y + z):
        return x, y, z
    return None


def norm3(x: float, y: float, z: float) -> float:
    """:func:`norm` of one vector given as floats, in the units of the vector."""
    return math.hypot(math.hypot(x, y), z)


def unit3(x: float, y: float, z: float, length: float) -> Point3:
    """:func:`unit` for one vector given as floats with ``length = |(x, y, z)|``."""
    if length == 0.0:
        return 0.0, 0.0, 0.0
    if length < SMALL_LENGTH:
        x, y, z = x * UPSCALE, y * UPSCALE, z * UPSCALE
        length = norm3(x, y, z)
    return x / length, y / length, z / length


def finite_scalars(*values: object) -> bool:
    """Whether every value is a finite real number (``bool`` excluded), fit for a fast path."""
    for v in values:
        if not isinstance(v, (float, int)) or isinstance(v, bool) or not math.isfinite(v):
            return False
    return True


__all__ = [
    "ARRAY_MAX",
    "ARRAY_MIN",
    "DISTANCE_EPS",
    "FLOAT_MAX",
    "FLOAT_MIN",
    "HALF_PI",
    "SMALL_LENGTH",
    "UPSCALE",
    "ArrayLike",
    "Bound",
    "FloatArray",
    "IntArray",
    "Point3",
    "Real",
    "as_floats",
    "col",
    "dot",
    "finite_scalars",
    "norm",
    "norm3",
    "point3",
    "unit",
    "unit3",
]
