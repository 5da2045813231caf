"""The method's own series: its step size, its tick's wall time and its fallbacks.

``min_step``, ``tick_median_us``, ``tick_p99_us`` and ``qp_fallbacks`` of
``metrics.csv``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .arrays import finite, nanmin

__all__ = ["min_step", "qp_fallbacks", "tick_percentile"]


def min_step(step_size: npt.ArrayLike) -> float:
    """Smallest step size :math:`S` the method used (``min_step``).

    Args:
        step_size: :math:`S` at each tick [m], shape (N,).

    Returns:
        The minimum over the finite samples [m]; NaN when there is none.
    """
    return nanmin(step_size)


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
    samples = finite(tick_us)
    return float(np.percentile(samples, q)) if samples.size else math.nan


def qp_fallbacks(fallback: npt.ArrayLike) -> int:
    """Number of ticks whose command was a fallback, not the method's solution (``qp_fallbacks``).

    Args:
        fallback: Fallback flag of each tick, shape (N,).

    Returns:
        The count of ticks.
    """
    return int(np.count_nonzero(np.asarray(fallback, dtype=bool)))
