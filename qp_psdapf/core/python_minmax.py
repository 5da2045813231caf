"""Python's ``max`` and ``min`` of two floats, for compiled code that must match Python's.

numba's ``max`` and ``min`` may pick the other operand on a tie or a NaN; these pick
as Python does (the first, unless the second is strictly larger or smaller), so a
compiled formula gives the same bits as the interpreted one it replaces, signed zeros
and NaN included.
"""

from __future__ import annotations

import numba


@numba.njit(cache=True, inline="always")
def py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``a`` unless ``b > a`` (so ``-0.0`` and NaN as Python has them)."""
    return b if b > a else a


@numba.njit(cache=True, inline="always")
def py_min(a: float, b: float) -> float:
    """Python's ``min(a, b)``: ``a`` unless ``b < a``."""
    return b if b < a else a


__all__ = ["py_max", "py_min"]
