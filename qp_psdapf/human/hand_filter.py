r"""The hand tracker's filter steps, compiled: its state is one float array.

:class:`~qp_psdapf.human.tracking.HandTracker` keeps the filter of its module docstring
in arrays and calls these kernels: one measurement (:func:`filter_update`) and the
estimate at a query time (:func:`filter_estimate`). They do the same float operations,
in the same order, as the plain-Python filter they replaced (checked bit for bit on
streams with noise, outliers, restarts and dropouts), in one call each instead of a
hundred interpreted operations.

The state (:data:`STATE_SIZE` floats, indices below) holds position and velocity per
axis, the covariance :math:`(P_{00}, P_{01}, P_{11})` the three axes share, the times,
the counters and the last gated frame. The accepted innovations of the noise window
are kept twice, in arrival order (a ring) and sorted (for the median).

Squares of run-time values go through ``pow`` with a run-time exponent (``params[POW]``
holds 2.0) so that the compiler cannot turn them into a multiplication: ``x ** 2`` in
Python is the C library's ``pow``, whose rounding may differ from ``x * x``.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max, py_min

FloatArray = npt.NDArray[np.float64]

# -- the state -------------------------------------------------------------------------
#: Position [m] (3), velocity [m/s] (3).
POS, VEL = 0, 3
#: The shared covariance entries.
P00, P01, P11 = 6, 7, 8
#: Capture time of the last accepted frame, of the last frame seen, arrival of the last
#: accepted frame [s].
T_ACCEPTED, T_SEEN, T_ARRIVAL = 9, 10, 11
#: 1.0 once a measurement was accepted.
STARTED = 12
#: Outliers in a row; accepted and rejected frames in all.
REJECTIONS, ACCEPTED, REJECTED = 13, 14, 15
#: 1.0 while a gated frame is held (:func:`_doubt`): its capture time [s], position [m].
HAS_GATED, GATED_T, GATED_POS = 16, 17, 18
#: The measured noise variance [m²]: the median of the window, at least 0.
MEASURED_R = 21
#: Innovations in the window; the ring's oldest entry.
WINDOW_COUNT, WINDOW_HEAD = 22, 23
#: The delay window (:func:`~qp_psdapf.human.hand_delay.filter_delay`): its oldest
#: entry, its entries.
DELAY_HEAD, DELAY_COUNT = 24, 25
#: 1.0 while the track rests on one frame (started or found again there, none since).
FRESH = 26
#: A lost track's reachable set kept after one frame found it again (until the next
#: accepted frame): 1.0 while kept, its centre [m], radius [m] and time [s].
HELD_ROOM, ROOM_POS, ROOM_RADIUS, ROOM_T = 27, 28, 31, 32
STATE_SIZE = 33

# -- the parameters --------------------------------------------------------------------
(
    MEASUREMENT_VARIANCE,  # sigma_z² [m²]
    ACCELERATION_VARIANCE,  # sigma_a² [m²/s⁴]
    GATE,
    MAX_REJECTIONS,
    VELOCITY_VARIANCE,  # initial velocity variance [m²/s²]
    LOST_AFTER,  # [s]
    MAX_SPEED,  # [m/s]
    MAX_ACCELERATION,  # [m/s²]
    MANEUVER_GATE,
    MAX_INFLATION,
    NOMINAL_AGE_SQUARED,  # [s²]
    POW,  # 2.0, the exponent of the squares
) = range(12)
PARAMS_SIZE = 12

#: Median of :math:`\chi^2_3`: the innovation's squared norm over its per-axis variance.
CHI2_3_MEDIAN = 2.366

#: :func:`filter_estimate`'s answer: position (3), velocity (3), radius, age, heading
#: (3), lost for, noise.
OUT_POSITION, OUT_VELOCITY, OUT_RADIUS, OUT_AGE = 0, 3, 6, 7
OUT_HEADING, OUT_LOST_FOR, OUT_NOISE = 8, 11, 12
OUT_SIZE = 13

#: :func:`filter_estimate`'s states, the index into ``TRACK_STATES``.
NONE, TRACKING, LOST = 0, 1, 2


@numba.njit(cache=True)
def filter_noise(state: FloatArray, params: FloatArray) -> float:
    """The measurement noise in use [m]: the configured one, or more if measured."""
    return math.sqrt(py_max(params[MEASUREMENT_VARIANCE], state[MEASURED_R]))


@numba.njit(cache=True)
def _accepted(state: FloatArray, t: float) -> None:
    """The frame captured at ``t`` [s] is the track's latest: no outlier held, no doubt."""
    state[T_ACCEPTED] = t
    state[REJECTIONS] = 0.0
    state[HAS_GATED] = 0.0
    state[HELD_ROOM] = 0.0
    state[ACCEPTED] += 1.0


@numba.njit(cache=True)
def _start(
    state: FloatArray,
    params: FloatArray,
    t: float,
    zx: float,
    zy: float,
    zz: float,
    two_point: bool,
) -> None:
    """A new track at ``z``; ``two_point``: started with the gated frame held before it."""
    gated_t = state[GATED_T]
    state[POS], state[POS + 1], state[POS + 2] = zx, zy, zz
    state[VEL], state[VEL + 1], state[VEL + 2] = 0.0, 0.0, 0.0
    state[P00], state[P01], state[P11] = (
        params[MEASUREMENT_VARIANCE],
        0.0,
        params[VELOCITY_VARIANCE],
    )
    if two_point and t - gated_t > 0.0:
        # The outliers in a row were the hand moving: its velocity is their difference.
        dt = t - gated_t
        r = math.pow(filter_noise(state, params), params[POW])
        state[VEL] = (zx - state[GATED_POS]) / dt
        state[VEL + 1] = (zy - state[GATED_POS + 1]) / dt
        state[VEL + 2] = (zz - state[GATED_POS + 2]) / dt
        state[P00], state[P01], state[P11] = r, r / dt, 2.0 * r / (dt * dt)
    _accepted(state, t)
    state[T_SEEN] = t
    state[STARTED] = 1.0
    state[FRESH] = 0.0 if two_point else 1.0


@numba.njit(cache=True)
def _remember_innovation(
    state: FloatArray, ring: FloatArray, ordered: FloatArray, innovation: float
) -> None:
    """Put ``innovation`` in the window (the oldest out when full); update the median."""
    size = ring.shape[0]
    count = int(state[WINDOW_COUNT])
    head = int(state[WINDOW_HEAD])
    if count == size:
        oldest = ring[head]
        i = 0  # bisect_left: the first entry not below the oldest
        while i < count and ordered[i] < oldest:
            i += 1
        for j in range(i, count - 1):
            ordered[j] = ordered[j + 1]
        count -= 1
        ring[head] = innovation
        head = (head + 1) % size
    else:
        ring[(head + count) % size] = innovation
    i = count  # bisect_right (insort): after every entry not above the new one
    while i > 0 and ordered[i - 1] > innovation:
        ordered[i] = ordered[i - 1]
        i -= 1
    ordered[i] = innovation
    count += 1
    state[WINDOW_COUNT], state[WINDOW_HEAD] = float(count), float(head)
    state[MEASURED_R] = py_max(ordered[count // 2], 0.0)


@numba.njit(cache=True)
def _within_reach(
    state: FloatArray,
    params: FloatArray,
    at: int,
    since: float,
    t: float,
    zx: float,
    zy: float,
    zz: float,
    r: float,
) -> bool:
    r"""Whether a hand at ``state[at:at+3]`` at ``since`` [s] could be at ``z`` by ``t`` [s].

    .. math::

        \lVert z - p \rVert \le v_{h,max} (t - t_p) + \sqrt{2 \gamma R}

    (the largest hand speed, and the outlier gate on the difference of two frames of
    noise variance :math:`R` each).
    """
    dx = zx - state[at]
    dy = zy - state[at + 1]
    dz = zz - state[at + 2]
    reach = params[MAX_SPEED] * (t - since) + math.sqrt(2.0 * params[GATE] * r)
    return dx * dx + dy * dy + dz * dz <= reach * reach


@numba.njit(cache=True)
def _lost_set(
    state: FloatArray, params: FloatArray, now: float
) -> tuple[float, float, float, float]:
    """``(radius, centre)`` [m] of the set a lost track's hand could reach by ``now`` [s].

    The radius is -1 while the track is not lost.
    """
    _, lost_for, seen_age, unseen = _room(state, params, now)
    if not lost_for > 0.0:
        return -1.0, 0.0, 0.0, 0.0
    return (
        unseen + params[MAX_SPEED] * lost_for,
        state[POS] + state[VEL] * seen_age,
        state[POS + 1] + state[VEL + 1] * seen_age,
        state[POS + 2] + state[VEL + 2] * seen_age,
    )


@numba.njit(cache=True)
def _hold_room(state: FloatArray, radius: float, cx: float, cy: float, cz: float, t: float) -> None:
    """Keep the lost set ``(centre, radius)`` of ``t`` [s] until the next accepted frame."""
    state[HELD_ROOM], state[ROOM_RADIUS], state[ROOM_T] = 1.0, radius, t
    state[ROOM_POS], state[ROOM_POS + 1], state[ROOM_POS + 2] = cx, cy, cz
    state[FRESH] = 1.0


@numba.njit(cache=True)
def filter_update(
    state: FloatArray,
    ring: FloatArray,
    ordered: FloatArray,
    params: FloatArray,
    t: float,
    zx: float,
    zy: float,
    zz: float,
    arrival: float,
) -> bool:
    """Take the finite measurement ``z`` [m] captured at ``t`` [s], arrived at ``arrival`` [s].

    Returns:
        Whether it was accepted (or restarted the track); ``False``: an older frame, or
        gated out.
    """
    if state[STARTED] == 0.0:
        _start(state, params, t, zx, zy, zz, False)
        state[T_ARRIVAL] = arrival
        return True
    if not t > state[T_SEEN]:
        return False  # a frame already seen (accepted or gated), or an older one
    state[T_SEEN] = t
    # Predict (constant velocity, white acceleration) to the capture time.
    tau = t - state[T_ACCEPTED]
    q = params[ACCELERATION_VARIANCE]
    t2 = tau * tau
    p00 = state[P00] + 2.0 * tau * state[P01] + t2 * state[P11] + q * t2 * t2 / 4.0
    p01 = state[P01] + tau * state[P11] + q * t2 * tau / 2.0
    p11 = state[P11] + q * t2
    vx, vy, vz = state[VEL], state[VEL + 1], state[VEL + 2]
    px, py, pz = state[POS] + vx * tau, state[POS + 1] + vy * tau, state[POS + 2] + vz * tau
    r = math.pow(filter_noise(state, params), params[POW])
    s = p00 + r
    ix, iy, iz = zx - px, zy - py, zz - pz
    squared = ix * ix + iy * iy + iz * iz
    # An outlier: too far for the filter, or for a hand since the last accepted frame
    # (a track with a large covariance, new or lost a while, would otherwise take a
    # phantom a hand could not have reached as the hand).
    if squared / s > params[GATE] or not _within_reach(
        state, params, POS, state[T_ACCEPTED], t, zx, zy, zz, r
    ):
        # Not believed, nor ignored: the hand may have gone on from it (_doubt).
        state[REJECTIONS] += 1.0
        state[REJECTED] += 1.0
        held = state[HAS_GATED] != 0.0
        # Phantoms scattered about are no hand that moved: the track restarts only at
        # an outlier a hand could have reached from the one before it.
        moved = held and _within_reach(state, params, GATED_POS, state[GATED_T], t, zx, zy, zz, r)
        if state[REJECTIONS] >= params[MAX_REJECTIONS] and (moved or params[MAX_REJECTIONS] == 1.0):
            _start(state, params, t, zx, zy, zz, moved)
            state[T_ARRIVAL] = arrival
            return True
        state[HAS_GATED], state[GATED_T] = 1.0, t
        state[GATED_POS], state[GATED_POS + 1], state[GATED_POS + 2] = zx, zy, zz
        return False
    # A lost track found again: the frame may be a phantom, so until the next one
    # confirms it the hand keeps the room of where it could have gone (HELD_ROOM).
    lost_radius, cx, cy, cz = _lost_set(state, params, arrival)
    nis = squared / s
    prior_p00 = p00
    if nis > params[MANEUVER_GATE]:
        # A manoeuvre (a strike starting): the model lags the hand, so trust the
        # measurement more, by inflating the prior covariance by how surprised it is.
        inflate = py_min(nis / 3.0, params[MAX_INFLATION])
        p00, p01, p11 = p00 * inflate, p01 * inflate, p11 * inflate
        s = p00 + r
    k0, k1 = p00 / s, p01 / s
    state[POS], state[POS + 1], state[POS + 2] = px + k0 * ix, py + k0 * iy, pz + k0 * iz
    state[VEL], state[VEL + 1], state[VEL + 2] = vx + k1 * ix, vy + k1 * iy, vz + k1 * iz
    state[P00], state[P01], state[P11] = p00 - k0 * p00, p01 - k0 * p01, p11 - k1 * p01
    # The innovation's variance per axis is P + R: what exceeds P is the noise.
    # Its squared norm is (P + R) chi2_3, whose median is 2.366 (P + R).
    _remember_innovation(state, ring, ordered, squared / CHI2_3_MEDIAN - prior_p00)
    _accepted(state, t)
    state[FRESH] = 0.0
    if lost_radius >= 0.0:  # and the track rests on this one frame
        _hold_room(state, lost_radius, cx, cy, cz, arrival)
    state[T_ARRIVAL] = arrival
    return True


@numba.njit(cache=True)
def _room(state: FloatArray, params: FloatArray, now: float) -> tuple[float, float, float, float]:
    """``(age, lost for, age when lost, room unseen)`` of the track at ``now`` [s].

    The room is the unseen acceleration's and the doubt's; a lost track's grows by
    :math:`v_{h,max}` times the time lost on top.
    """
    age = py_max(now - state[T_ACCEPTED], 0.0)
    silence = py_max(now - state[T_ARRIVAL], 0.0)
    lost_for = py_max(silence - params[LOST_AFTER], 0.0)
    seen_age = age - lost_for  # the age when the track was lost (or now)
    unseen = (
        0.5
        * params[MAX_ACCELERATION]
        * py_max(math.pow(seen_age, params[POW]) - params[NOMINAL_AGE_SQUARED], 0.0)
    )
    if state[HAS_GATED] != 0.0:
        unseen += _doubt(state, params, now - lost_for, seen_age)
    return age, lost_for, seen_age, unseen


@numba.njit(cache=True)
def _doubt(state: FloatArray, params: FloatArray, until: float, seen_age: float) -> float:
    r"""How far off the hand may be at ``until`` [s] while a gated frame is held [m].

    .. math:: \min(\lVert z - p \rVert + v_{h,max} (t - t_z),\ (v_{h,max} + \lVert v \rVert)\,a)

    The frame :math:`z`, captured at :math:`t_z`, may be the hand, gone on from it since;
    :math:`p = x + v a` is the estimate, ``seen_age`` :math:`a` after the last accepted
    frame. A track on one frame is not capped: that frame may be the phantom. ``until``
    is the query time, or when the track was lost (its reachable set grows from there).
    """
    dx = state[GATED_POS] - (state[POS] + state[VEL] * seen_age)
    dy = state[GATED_POS + 1] - (state[POS + 1] + state[VEL + 1] * seen_age)
    dz = state[GATED_POS + 2] - (state[POS + 2] + state[VEL + 2] * seen_age)
    far = math.sqrt(dx * dx + dy * dy + dz * dz)
    far += params[MAX_SPEED] * py_max(until - state[GATED_T], 0.0)
    if state[FRESH] != 0.0:
        return far
    vx, vy, vz = state[VEL], state[VEL + 1], state[VEL + 2]
    reach = (params[MAX_SPEED] + math.sqrt(vx * vx + vy * vy + vz * vz)) * seen_age
    return py_min(far, reach)


@numba.njit(cache=True)
def filter_estimate(state: FloatArray, params: FloatArray, now: float, out: FloatArray) -> int:
    """The hand at ``now`` [s] into ``out`` (layout ``OUT_*``); returns the track's state.

    Extrapolated while tracked; where it was last known, its reachable set growing at
    :math:`v_{h,max}`, when lost. ``out`` is not written for :data:`NONE`.
    """
    if state[STARTED] == 0.0:
        return NONE
    age, lost_for, seen_age, unseen = _room(state, params, now)
    for k in range(3):
        v = state[VEL + k]
        out[OUT_POSITION + k] = state[POS + k] + v * seen_age
        out[OUT_VELOCITY + k] = v
        out[OUT_HEADING + k] = v
    out[OUT_AGE] = age
    out[OUT_NOISE] = filter_noise(state, params)
    held = 0.0
    if state[HELD_ROOM] != 0.0:
        # Found again on one frame: the set the hand could have reached still holds
        # (and grows) around where it was lost.
        dx = state[ROOM_POS] - out[OUT_POSITION]
        dy = state[ROOM_POS + 1] - out[OUT_POSITION + 1]
        dz = state[ROOM_POS + 2] - out[OUT_POSITION + 2]
        held = math.sqrt(dx * dx + dy * dy + dz * dz) + state[ROOM_RADIUS]
        held += params[MAX_SPEED] * py_max(now - state[ROOM_T], 0.0)
    if not lost_for:
        out[OUT_RADIUS], out[OUT_LOST_FOR] = py_max(unseen, held), 0.0
        return TRACKING
    out[OUT_RADIUS] = py_max(unseen + params[MAX_SPEED] * lost_for, held)
    out[OUT_LOST_FOR] = lost_for
    for k in range(3):
        out[OUT_VELOCITY + k] = 0.0
    return LOST


__all__ = [
    "LOST",
    "NONE",
    "OUT_SIZE",
    "PARAMS_SIZE",
    "STATE_SIZE",
    "TRACKING",
    "filter_estimate",
    "filter_noise",
    "filter_update",
    "py_max",
    "py_min",
]
