"""The hand tracker's delay window, compiled: the longest age of its measurements lately.

A perception later than usual lengthens the separation's reaction time; this kernel
keeps, over a sliding window, the largest age the latest accepted measurement had
(:meth:`~qp_psdapf.human.tracking.HandTracker.delay`). Its state lives in the filter's
state array (:data:`~qp_psdapf.human.hand_filter.DELAY_HEAD`, ``DELAY_COUNT``).
"""

from __future__ import annotations

import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max
from .hand_filter import DELAY_COUNT, DELAY_HEAD, STARTED, T_ACCEPTED

FloatArray = npt.NDArray[np.float64]

#: The most entries the delay window keeps (``(DELAY_CAPACITY, 2)`` floats).
DELAY_CAPACITY = 256


@numba.njit(cache=True)
def filter_delay(state: FloatArray, ages: FloatArray, now: float, window: float) -> float:
    """The longest age of the latest accepted measurement over the last ``window`` [s].

    A sliding-window maximum: ``ages`` (rows ``(time, age)``, a ring of
    :data:`DELAY_CAPACITY`) keeps only the ages no later one exceeds, in decreasing
    order, so its oldest entry is the window's largest. Full (more entries than that
    within ``window``, ticks under ~1 ms apart), the newest kept entry stands in for
    the new one, with its larger age: the answer may be larger, never smaller.
    """
    if state[STARTED] == 0.0:
        return 0.0
    age = py_max(now - state[T_ACCEPTED], 0.0)
    size = ages.shape[0]
    head, count = int(state[DELAY_HEAD]), int(state[DELAY_COUNT])
    while count > 0 and ages[(head + count - 1) % size, 1] <= age:
        count -= 1
    if count == size:
        ages[(head + count - 1) % size, 0] = now
    else:
        ages[(head + count) % size, 0] = now
        ages[(head + count) % size, 1] = age
        count += 1
    while count > 1 and ages[head, 0] < now - window:
        head = (head + 1) % size
        count -= 1
    state[DELAY_HEAD], state[DELAY_COUNT] = float(head), float(count)
    return ages[head, 1]


__all__ = ["DELAY_CAPACITY", "filter_delay"]
