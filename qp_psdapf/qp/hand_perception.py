r"""The controller's hand perception for one tick, compiled: measurement, estimate, room.

One call does what the tracker's three calls and the controller's arithmetic around
them did: take the measurement (when it is finite and not from the future), estimate
the hand at the tick's time, and turn the estimate into what the separation rows
need. A camera noisier than the separation's :math:`Z_d` allows for (three sigma)
puts the rest on the hand's uncertainty, and on the path's:

.. math::

    u_{hand} = r + \max(3\sigma - Z_d, 0), \qquad
    u_{path} = r - v_{h,max}\, t_{lost} + \max(3\sigma - Z_d, 0),

with :math:`r` the tracker's radius (what the hand may have gained unseen, the
reachable set when lost). While tracked, how much later than usual the perception
runs (the delay window's largest age less the nominal one, at most 0.5 s) lengthens
the reaction time. The same float operations as the Python they replace.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max, py_min
from ..human import hand_filter as hf
from ..human.hand_delay import filter_delay

FloatArray = npt.NDArray[np.float64]

#: ``constants``: the separation's :math:`Z_d` [m], the tracker's nominal age [s], the
#: delay window [s].
HUMAN_UNCERTAINTY, NOMINAL_AGE, DELAY_WINDOW = 0, 1, 2
CONSTANTS_SIZE = 3
#: ``out``: the estimate's entries (``hand_filter.OUT_*``), then the hand's and the
#: path's uncertainties [m] and how late the perception runs [s] (tracked only).
HAND_UNCERTAINTY, PATH_UNCERTAINTY, LATE = hf.OUT_SIZE, hf.OUT_SIZE + 1, hf.OUT_SIZE + 2
OUT_SIZE = hf.OUT_SIZE + 3
#: The most the perception's lateness lengthens the reaction time by [s].
MAX_LATE = 0.5


@numba.njit(cache=True)
def perceive_hand(
    state: FloatArray,
    ring: FloatArray,
    ordered: FloatArray,
    params: FloatArray,
    ages: FloatArray,
    t: float,
    zx: float,
    zy: float,
    zz: float,
    now: float,
    constants: FloatArray,
    out: FloatArray,
) -> int:
    """The measurement ``z`` [m] captured at ``t`` [s] in, the hand at ``now`` [s] out.

    Args:
        state: The tracker's filter state, stepped in place (the first of
            :attr:`~qp_psdapf.human.tracking.HandTracker.arrays`).
        ring: The noise window in arrival order [m²].
        ordered: The same, sorted.
        params: The filter's parameters.
        ages: The delay window.
        t: The measurement's capture time [s] (not believed when after ``now`` or not
            finite).
        zx: Its position's x [m] (not believed when not finite).
        zy: Its y [m].
        zz: Its z [m].
        now: The tick's time [s].
        constants: The entries named above (``HUMAN_UNCERTAINTY`` ...).
        out: Written with the layout above (not written when no hand was ever seen).

    Returns:
        The track's state: ``hand_filter.NONE``, ``TRACKING`` or ``LOST``.
    """
    if t <= now + 1e-9 and math.isfinite(zx + zy + zz) and math.isfinite(t):
        hf.filter_update(state, ring, ordered, params, t, zx, zy, zz, now)
    code = hf.filter_estimate(state, params, now, out)
    if code == hf.NONE:
        return code
    noisy = py_max(3.0 * out[hf.OUT_NOISE] - constants[HUMAN_UNCERTAINTY], 0.0)
    radius = out[hf.OUT_RADIUS]
    out[HAND_UNCERTAINTY] = radius + noisy
    out[PATH_UNCERTAINTY] = radius - params[hf.MAX_SPEED] * out[hf.OUT_LOST_FOR] + noisy
    out[LATE] = 0.0
    if code == hf.TRACKING:
        delay = filter_delay(state, ages, now, constants[DELAY_WINDOW])
        out[LATE] = py_min(py_max(delay - constants[NOMINAL_AGE], 0.0), MAX_LATE)
    return code


#: ``measurements`` columns: the capture time [s], the position [m], and 1.0 when the
#: row's tracker is to be stepped (0.0: a point never measured, nothing to age).
MEASURED_T, MEASURED_X, MEASURED_Y, MEASURED_Z, STEPPED = 0, 1, 2, 3, 4
MEASUREMENT_SIZE = 5
#: ``codes`` of a row not stepped.
NOT_STEPPED = -1


@numba.njit(cache=True)
def perceive_points(
    states: FloatArray,
    rings: FloatArray,
    ordered: FloatArray,
    params: FloatArray,
    ages: FloatArray,
    measurements: FloatArray,
    now: float,
    constants: FloatArray,
    outs: FloatArray,
    codes: npt.NDArray[np.intp],
) -> None:
    """:func:`perceive_hand` for each row of a :class:`~qp_psdapf.human.tracker_bank.TrackerBank`.

    Args:
        states: The trackers' states, one row each (the bank's arrays, in their order).
        rings: Their noise windows in arrival order.
        ordered: The same, sorted.
        params: Their parameters.
        ages: Their delay windows.
        measurements: One row per tracker, the columns above.
        now: The tick's time [s].
        constants: :func:`perceive_hand`'s constants.
        outs: Written, one row per stepped tracker, :func:`perceive_hand`'s ``out``.
        codes: Written, each row's track state, or ``NOT_STEPPED``.
    """
    for i in range(states.shape[0]):
        m = measurements[i]
        if m[STEPPED] == 0.0:
            codes[i] = NOT_STEPPED
            continue
        codes[i] = perceive_hand(
            states[i], rings[i], ordered[i], params[i], ages[i],
            m[MEASURED_T], m[MEASURED_X], m[MEASURED_Y], m[MEASURED_Z], now, constants, outs[i],
        )  # fmt: skip


__all__ = ["CONSTANTS_SIZE", "MEASUREMENT_SIZE", "OUT_SIZE", "perceive_hand", "perceive_points"]
