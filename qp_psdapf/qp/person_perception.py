r"""The tracked person for one tick, compiled: the three trackers, the points, the forearm.

One call steps the hand's, the elbow's and the head's trackers
(:func:`~.hand_perception.perceive_points`), keeps the elbow's and the head's last
estimates, points the forearm from the hand towards the elbow,

.. math::

    \hat d = \frac{e - h}{\lVert e - h \rVert} \quad (\lVert e - h \rVert \ge 10^{-9};
    \text{else, and while the hand's track is lost, } \hat d \text{ is kept}),

widens it by the elbow's uncertainty (at most the forearm's room :math:`\rho`, below;
an elbow its tracker never estimated widens it by all of :math:`\rho`), and writes the
rows :func:`~.person_parts.person_parts` reads (its ``vectors`` and ``sizes``): the
state of the person lives in arrays, and nothing is handed back but the hand's track
state. The same float operations as the Python they replace (tested bit for bit).

The forearm's room is how far from its drawn segment :math:`[f_0, f_1]` (in the hand's
frame) a forearm pointing any way from the hand can be,

.. math::

    \rho = \max(\lVert f_0 \rVert, \lVert f_1 \rVert) + \min_{s \in [f_0, f_1]} \lVert s \rVert,

since each of its points is within the reach of the hand, and the hand within the
second term of the segment: an unknown elbow is the worst plausible forearm.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max, py_min
from ..human import hand_filter as hf
from ..human.tracking import DELAY_WINDOW
from . import hand_perception as hp
from . import person_parts as pp
from .config import ControllerConfig
from .hand_perception import perceive_points

FloatArray = npt.NDArray[np.float64]

#: ``points``: a row per point (the elbow's, the head's); in each, the position [m],
#: the velocity [m/s], the uncertainty [m], whether the position is known (1.0: seen,
#: or the head's default) and whether the point was ever estimated by its tracker.
ELBOW, HEAD = 0, 1
POSITION, VELOCITY, UNCERTAINTY, KNOWN, SEEN = 0, 3, 6, 7, 8
POINT_SIZE = 9
#: ``constants``: :func:`~.hand_perception.perceive_hand`'s, then the path's horizon
#: [s] and the forearm's room :math:`\rho` (module docstring) [m].
PATH_HORIZON, FOREARM_ROOM = hp.CONSTANTS_SIZE, hp.CONSTANTS_SIZE + 1
CONSTANTS_SIZE = hp.CONSTANTS_SIZE + 2
#: The rows of ``vectors`` (:data:`~.person_parts.VECTORS`).
(
    HEAD_ROW,
    HAND_ROW,
    PREDICTED_ROW,
    HEAD_VELOCITY_ROW,
    HAND_VELOCITY_ROW,
    DIRECTION_ROW,
    HEADING_ROW,
) = range(len(pp.VECTORS))


@numba.njit(cache=True)
def forearm_direction(elbow: FloatArray, hand: FloatArray, direction: FloatArray) -> None:
    r""":math:`\hat d` of the module docstring into ``direction`` (kept when too short)."""
    dx, dy, dz = elbow[0] - hand[0], elbow[1] - hand[1], elbow[2] - hand[2]
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm >= 1e-9:
        direction[0], direction[1], direction[2] = dx / norm, dy / norm, dz / norm


def forearm_room(segment: FloatArray) -> float:
    r"""The forearm's room :math:`\rho` (module docstring) [m].

    Args:
        segment: The forearm's drawn segment in the hand's frame, :math:`(f_0, f_1)` [m],
            (2, 3).
    """
    start, end = np.asarray(segment, dtype=float)
    axis = end - start
    length2 = float(axis @ axis)
    s = 0.0 if length2 == 0.0 else min(max(-float(start @ axis) / length2, 0.0), 1.0)
    nearest = float(np.linalg.norm(start + s * axis))
    return float(max(np.linalg.norm(start), np.linalg.norm(end))) + nearest


@numba.njit(cache=True)
def perceive_person(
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
    points: FloatArray,
    vectors: FloatArray,
    sizes: FloatArray,
) -> int:
    """The hand's, the elbow's and the head's measurements in, the person's rows out.

    Args:
        states: The bank's tracker states (rows: the hand, the elbow, the head).
        rings: Their noise windows in arrival order.
        ordered: The same, sorted.
        params: Their parameters.
        ages: Their delay windows.
        measurements: A row per tracker, the columns of
            :func:`~.hand_perception.perceive_points`; a point's row whose ``STEPPED``
            is 0.0 (no measurement given) is stepped all the same, as not believed,
            once the point was seen (its track ages). Rewritten so.
        now: The tick's time [s].
        constants: The entries named above.
        outs: Written: each tracker's estimate (:func:`~.hand_perception.perceive_hand`).
        codes: Written: each tracker's state, or ``NOT_STEPPED``.
        points: The elbow's and the head's rows (layout above), updated from their
            estimates.
        vectors: :func:`~.person_parts.person_parts`'s rows, written but for the
            predicted hand's; the forearm's direction and the heading persist.
        sizes: Its sizes, written: the uncertainties, the path's horizon, lost.

    Returns:
        The hand's track state (``hand_filter.NONE``, ``TRACKING`` or ``LOST``).
    """
    for p in range(2):
        row = measurements[p + 1]
        if row[hp.STEPPED] == 0.0 and points[p, SEEN] != 0.0:
            row[hp.MEASURED_T] = math.inf
            row[hp.MEASURED_X] = row[hp.MEASURED_Y] = row[hp.MEASURED_Z] = math.nan
            row[hp.STEPPED] = 1.0
    perceive_points(states, rings, ordered, params, ages, measurements, now, constants, outs, codes)
    for p in range(2):
        code = codes[p + 1]
        if code not in (hf.NONE, hp.NOT_STEPPED):
            out, point = outs[p + 1], points[p]
            point[POSITION : POSITION + 3] = out[hf.OUT_POSITION : hf.OUT_POSITION + 3]
            point[VELOCITY : VELOCITY + 3] = out[hf.OUT_VELOCITY : hf.OUT_VELOCITY + 3]
            point[UNCERTAINTY] = out[hp.HAND_UNCERTAINTY]
            point[KNOWN] = point[SEEN] = 1.0
    head, elbow = points[HEAD], points[ELBOW]
    vectors[HEAD_ROW] = head[POSITION : POSITION + 3]
    vectors[HEAD_VELOCITY_ROW] = head[VELOCITY : VELOCITY + 3]
    sizes[pp.HEAD_UNCERTAINTY] = head[UNCERTAINTY]
    room = constants[FOREARM_ROOM]
    sizes[pp.ELBOW_UNCERTAINTY] = py_min(elbow[UNCERTAINTY], room) if elbow[KNOWN] != 0.0 else room
    code = codes[0]
    if code == hf.NONE:
        vectors[HAND_VELOCITY_ROW] = 0.0
        sizes[pp.HAND_UNCERTAINTY] = sizes[pp.PATH_HORIZON] = sizes[pp.LOST] = 0.0
        return code
    out, hand = outs[0], vectors[HAND_ROW]
    hand[:] = out[hf.OUT_POSITION : hf.OUT_POSITION + 3]
    vectors[HAND_VELOCITY_ROW] = out[hf.OUT_VELOCITY : hf.OUT_VELOCITY + 3]  # zero while lost
    vectors[HEADING_ROW] = out[hf.OUT_HEADING : hf.OUT_HEADING + 3]
    sizes[pp.HAND_UNCERTAINTY] = out[hp.HAND_UNCERTAINTY]
    sizes[pp.PATH_UNCERTAINTY] = py_max(out[hp.PATH_UNCERTAINTY], 0.0)
    horizon = constants[PATH_HORIZON]
    # A lost track's path goes on from where the hand was last seen, the way it went.
    sizes[pp.PATH_HORIZON] = horizon + out[hf.OUT_LOST_FOR] if horizon > 0.0 else 0.0
    sizes[pp.LOST] = 1.0 if code == hf.LOST else 0.0
    if code != hf.LOST and elbow[KNOWN] != 0.0:
        forearm_direction(elbow[POSITION : POSITION + 3], hand, vectors[DIRECTION_ROW])
    return code


def kernel_constants(
    config: ControllerConfig, radii: tuple[float, float, float], max_speed: float, room: float
) -> tuple[FloatArray, FloatArray]:
    r"""The fixed entries of :func:`~.person_parts.person_parts`' sizes and of the constants.

    Args:
        config: The controller's parameters.
        radii: The scene's head, hand and forearm radii [m] (the forearm's 0 without one).
        max_speed: The tracker's largest hand speed [m/s] (0 without a tracker).
        room: The forearm's room :math:`\rho` (:func:`forearm_room`) [m].
    """
    sizes = np.zeros(len(pp.SIZES))
    sizes[pp.HEAD_RADIUS], sizes[pp.HAND_RADIUS], sizes[pp.FOREARM_RADIUS] = radii
    sizes[pp.PATH_RADIUS] = config.hand_radius
    sizes[pp.PATH_ACCELERATION] = config.path_acceleration
    sizes[pp.PATH_MIN_SPEED] = config.path_min_speed
    sizes[pp.MAX_SPEED] = max_speed
    constants = np.zeros(CONSTANTS_SIZE)
    constants[hp.HUMAN_UNCERTAINTY] = config.separation.human_uncertainty
    if config.tracker is not None:
        constants[hp.NOMINAL_AGE] = config.tracker.nominal_age
    constants[hp.DELAY_WINDOW] = DELAY_WINDOW
    constants[PATH_HORIZON] = config.path_horizon
    constants[FOREARM_ROOM] = room
    return sizes, constants


__all__ = [
    "CONSTANTS_SIZE",
    "ELBOW",
    "HEAD",
    "POINT_SIZE",
    "forearm_direction",
    "forearm_room",
    "kernel_constants",
    "perceive_person",
]
