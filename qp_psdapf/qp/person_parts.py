r"""The arrays of a :class:`~qp_psdapf.human.bodies.HumanBodies` of one perceived person, compiled.

One row per part, in this order: the scene's fixed parts, then (each when present) the
head, the hand, the forearm, the hand's path and the predicted hand. The forearm is its
segment in the hand's frame turned so that local :math:`+x` points along the
hand-to-elbow direction :math:`\hat d` (the rotation of
:func:`~qp_psdapf.core.rotations.x_axis_matrix`) and carried by the hand:

.. math::

    a = h + R(\hat d)\, a_{local}, \qquad b = h + R(\hat d)\, b_{local}.

The hand's path is drawn in the same call (:func:`hand_path_end`). The kernel writes
into arrays its caller allocates, planes of which become the value's arrays: no array
is made or handed back inside it. The same numbers as building the rows with numpy
(tested bit for bit); one call where numpy took some twenty.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ..human.bodies import MEASURED, PATH, PREDICTED

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: Bits of ``present``: which of the person's tracked parts this tick has.
HEAD, HAND, FOREARM, HAND_PATH, PREDICTED_HAND = 1, 2, 4, 8, 16
#: The rows of ``vectors``: which row holds what.
VECTORS = (
    "head",
    "hand",
    "predicted",
    "head_velocity",
    "hand_velocity",
    "forearm_direction",
    "heading",
)
#: The entries of ``sizes``: the parts' radii [m] and uncertainties [m]; the path's
#: horizon [s] (0: no path), the speed-up it allows for [m/s²], the speed below which
#: there is none [m/s], whether the track is lost (1.0) and the largest hand speed
#: along which a lost track's path reaches [m/s], the head's uncertainty [m] and what
#: the elbow's adds to the forearm's [m].
SIZES = (
    "head_radius",
    "hand_radius",
    "forearm_radius",
    "path_radius",
    "predicted_radius",
    "hand_uncertainty",
    "path_uncertainty",
    "path_horizon",
    "path_acceleration",
    "path_min_speed",
    "lost",
    "max_speed",
    "head_uncertainty",
    "elbow_uncertainty",
)
(
    HEAD_RADIUS,
    HAND_RADIUS,
    FOREARM_RADIUS,
    PATH_RADIUS,
    PREDICTED_RADIUS,
    HAND_UNCERTAINTY,
    PATH_UNCERTAINTY,
    PATH_HORIZON,
    PATH_ACCELERATION,
    PATH_MIN_SPEED,
    LOST,
    MAX_SPEED,
    HEAD_UNCERTAINTY,
    ELBOW_UNCERTAINTY,
) = range(len(SIZES))
#: The most rows :func:`person_parts` adds to the fixed parts'.
MAX_TRACKED = 5
#: The planes of its output arrays: ``vectors_out[START]`` ... and ``scalars_out[RADIUS]`` ...
START, END, VELOCITY = 0, 1, 2
RADIUS, UNCERTAINTY = 0, 1


@numba.njit(cache=True)
def _x_axis_rotation(dx: float, dy: float, dz: float) -> FloatArray:
    """:func:`~qp_psdapf.core.rotations.x_axis_matrix` of ``(dx, dy, dz)``, the same formulas."""
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm < 1e-9:
        w, x, y, z = 1.0, 0.0, 0.0, 0.0
    elif dx / norm < -1.0 + 1e-9:
        w, x, y, z = 0.0, 0.0, 0.0, 1.0
    else:
        w, y, z = 1.0 + dx / norm, -dz / norm, dy / norm
        n = math.sqrt(w * w + y * y + z * z)
        w, x, y, z = w / n, 0.0, y / n, z / n
    rot = np.empty((3, 3))
    rot[0, 0], rot[0, 1], rot[0, 2] = (
        1 - 2 * (y * y + z * z),
        2 * (x * y - w * z),
        2 * (x * z + w * y),
    )
    rot[1, 0], rot[1, 1], rot[1, 2] = (
        2 * (x * y + w * z),
        1 - 2 * (x * x + z * z),
        2 * (y * z - w * x),
    )
    rot[2, 0], rot[2, 1], rot[2, 2] = (
        2 * (x * z - w * y),
        2 * (y * z + w * x),
        1 - 2 * (x * x + y * y),
    )
    return rot


@numba.njit(cache=True)
def hand_path_end(vectors: FloatArray, sizes: FloatArray, end: FloatArray) -> bool:
    r"""The far end of the hand's path capsule into ``end`` [m]; whether there is a path.

    A tracked hand at :math:`h` moving at :math:`v` (speed :math:`s > 0`, at least
    ``path_min_speed``) may still be speeding up, and the tracker lags it: the path
    reaches as far as an acceleration :math:`a` takes it over the horizon :math:`T`,

    .. math::

        e = h + \frac{s T + \tfrac12 a T^2}{s}\, v .

    While lost, along the heading :math:`\hat v` at the largest hand speed
    :math:`v_{max}`: :math:`e = h + v_{max} T \hat v`, with :math:`T` the horizon plus
    the time since the track was lost.
    """
    lost = sizes[LOST] != 0.0
    row = 6 if lost else 4  # the heading while lost, else the tracked velocity
    vx, vy, vz = vectors[row, 0], vectors[row, 1], vectors[row, 2]
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    horizon = sizes[PATH_HORIZON]
    if horizon <= 0.0 or speed <= 0.0 or speed < sizes[PATH_MIN_SPEED]:
        return False
    hx, hy, hz = vectors[1, 0], vectors[1, 1], vectors[1, 2]
    if lost:
        reach = sizes[MAX_SPEED] * horizon
    else:
        reach = speed * horizon + 0.5 * sizes[PATH_ACCELERATION] * horizon * horizon
    scale = reach / speed
    end[0] = hx + vx * scale
    end[1] = hy + vy * scale
    end[2] = hz + vz * scale
    return True


@numba.njit(cache=True)
def person_parts(
    fixed_vectors: FloatArray,
    fixed_scalars: FloatArray,
    forearm: FloatArray,
    vectors: FloatArray,
    sizes: FloatArray,
    present: int,
    vectors_out: FloatArray,
    scalars_out: FloatArray,
) -> int:
    """The parts' rows into ``vectors_out`` and ``scalars_out``; returns the bits written.

    Args:
        fixed_vectors: The fixed parts' segment starts [m], ends [m] and velocities
            [m/s], (3, F, 3) (planes :data:`START`, :data:`END`, :data:`VELOCITY`).
        fixed_scalars: Their radii [m] and uncertainties [m], (2, F) (planes
            :data:`RADIUS`, :data:`UNCERTAINTY`).
        forearm: The forearm's segment in the hand's frame [m], (2, 3).
        vectors: The rows named by :data:`VECTORS` [m, m/s; the hand-to-elbow direction
            of any length], (7, 3); rows of absent parts are not read.
        sizes: The entries named by :data:`SIZES`.
        present: Which parts are there (bits :data:`HEAD`, :data:`HAND`,
            :data:`FOREARM`, :data:`PREDICTED_HAND`); the path is drawn with the hand
            when :func:`hand_path_end` finds one.
        vectors_out: The rows' starts, ends and velocities, (3, N, 3) with
            ``N >= F + MAX_TRACKED``; rows past those written are not touched.
        scalars_out: Their radii and uncertainties, (2, N).

    Returns:
        ``present``, with :data:`HAND_PATH` when the path was drawn: the rows written
        are the fixed parts' then one per bit, in the order of the bits.
    """
    fixed = fixed_vectors.shape[1]
    start, end, velocity = vectors_out[START], vectors_out[END], vectors_out[VELOCITY]
    radius, uncertainty = scalars_out[RADIUS], scalars_out[UNCERTAINTY]
    for i in range(fixed):
        start[i], end[i] = fixed_vectors[START, i], fixed_vectors[END, i]
        velocity[i] = fixed_vectors[VELOCITY, i]
        radius[i], uncertainty[i] = fixed_scalars[RADIUS, i], fixed_scalars[UNCERTAINTY, i]
    r = fixed
    head, hand, predicted = vectors[0], vectors[1], vectors[2]
    head_velocity, hand_velocity, direction = vectors[3], vectors[4], vectors[5]
    if present & HEAD:
        start[r], end[r], velocity[r] = head, head, head_velocity
        radius[r], uncertainty[r] = sizes[HEAD_RADIUS], sizes[HEAD_UNCERTAINTY]
        r += 1
    if present & HAND:
        start[r], end[r], velocity[r] = hand, hand, hand_velocity
        radius[r], uncertainty[r] = sizes[HAND_RADIUS], sizes[HAND_UNCERTAINTY]
        r += 1
    if present & FOREARM:
        rot = _x_axis_rotation(direction[0], direction[1], direction[2])
        start[r] = hand + np.dot(rot, forearm[0])
        end[r] = hand + np.dot(rot, forearm[1])
        velocity[r] = hand_velocity
        radius[r] = sizes[FOREARM_RADIUS]
        uncertainty[r] = sizes[HAND_UNCERTAINTY] + sizes[ELBOW_UNCERTAINTY]
        r += 1
    if present & HAND and hand_path_end(vectors, sizes, end[r]):
        start[r], velocity[r] = hand, hand_velocity
        radius[r], uncertainty[r] = sizes[PATH_RADIUS], sizes[PATH_UNCERTAINTY]
        present |= HAND_PATH
        r += 1
    if present & PREDICTED_HAND:
        start[r], end[r] = predicted, predicted
        velocity[r] = 0.0
        radius[r], uncertainty[r] = sizes[PREDICTED_RADIUS], 0.0
    return present


def part_kinds(fixed: int, present: int) -> npt.NDArray[np.intp]:
    """The kind of each row :func:`person_parts` writes for ``present`` (its return)."""
    kinds = [MEASURED] * fixed
    for bit, kind in (
        (HEAD, MEASURED),
        (HAND, MEASURED),
        (FOREARM, MEASURED),
        (HAND_PATH, PATH),
        (PREDICTED_HAND, PREDICTED),
    ):
        if present & bit:
            kinds.append(kind)
    return np.array(kinds, dtype=np.intp)


__all__ = [
    "FOREARM",
    "HAND",
    "HAND_PATH",
    "HEAD",
    "MAX_TRACKED",
    "PREDICTED_HAND",
    "SIZES",
    "VECTORS",
    "hand_path_end",
    "part_kinds",
    "person_parts",
]
