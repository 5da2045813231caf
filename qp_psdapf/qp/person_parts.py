r"""The arrays of a :class:`~qp_psdapf.human.bodies.HumanBodies` of one perceived person, compiled.

One row per part, in this order: the scene's fixed parts, then (each when present) the
head, the hand, the forearm, the hand's path and the predicted hand. The forearm is its
segment in the hand's frame turned so that local :math:`+x` points along the
hand-to-elbow direction :math:`\hat d` (the rotation of
:func:`~qp_psdapf.core.rotations.x_axis_matrix`) and carried by the hand:

.. math::

    a = h + R(\hat d)\, a_{local}, \qquad b = h + R(\hat d)\, b_{local}.

The same numbers as building the rows with numpy (tested bit for bit); one call where
numpy took some twenty.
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
#: The rows of :data:`VECTORS`: which row of ``vectors`` holds what.
VECTORS = (
    "head",
    "hand",
    "path_end",
    "predicted",
    "head_velocity",
    "hand_velocity",
    "forearm_direction",
)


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
def person_parts(
    fixed_start: FloatArray,
    fixed_end: FloatArray,
    fixed_radius: FloatArray,
    fixed_velocity: FloatArray,
    fixed_uncertainty: FloatArray,
    forearm: FloatArray,
    vectors: FloatArray,
    head_radius: float,
    hand_radius: float,
    forearm_radius: float,
    path_radius: float,
    predicted_radius: float,
    hand_uncertainty: float,
    path_uncertainty: float,
    present: int,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, IntArray, IntArray]:
    """The parts' arrays: start, end [m], radius [m], velocity [m/s], uncertainty [m], kind, person.

    Args:
        fixed_start: The fixed parts' segment starts [m], (F, 3).
        fixed_end: Their ends [m], (F, 3).
        fixed_radius: Their radii [m], (F,).
        fixed_velocity: Their velocities [m/s], (F, 3).
        fixed_uncertainty: Their uncertainties [m], (F,).
        forearm: The forearm's segment in the hand's frame [m], (2, 3).
        vectors: The rows named by :data:`VECTORS` [m, m/s; the hand-to-elbow direction
            of any length], (7, 3); rows of absent parts are not read.
        head_radius: The head's radius [m].
        hand_radius: The hand's [m].
        forearm_radius: The forearm's [m].
        path_radius: The hand's path's [m].
        predicted_radius: The predicted hand's [m].
        hand_uncertainty: The hand's (and forearm's) uncertainty [m].
        path_uncertainty: The path's [m].
        present: Which parts are there (bits :data:`HEAD` ... :data:`PREDICTED_HAND`).
    """
    fixed = fixed_start.shape[0]
    n = fixed
    for bit in (HEAD, HAND, FOREARM, HAND_PATH, PREDICTED_HAND):
        if present & bit:
            n += 1
    start = np.empty((n, 3))
    end = np.empty((n, 3))
    radius = np.empty(n)
    velocity = np.empty((n, 3))
    uncertainty = np.empty(n)
    kind = np.empty(n, dtype=np.intp)
    for i in range(fixed):
        start[i], end[i], velocity[i] = fixed_start[i], fixed_end[i], fixed_velocity[i]
        radius[i], uncertainty[i], kind[i] = fixed_radius[i], fixed_uncertainty[i], MEASURED
    r = fixed
    head, hand, path_end, predicted = vectors[0], vectors[1], vectors[2], vectors[3]
    head_velocity, hand_velocity, direction = vectors[4], vectors[5], vectors[6]
    if present & HEAD:
        start[r], end[r], velocity[r] = head, head, head_velocity
        radius[r], uncertainty[r], kind[r] = head_radius, 0.0, MEASURED
        r += 1
    if present & HAND:
        start[r], end[r], velocity[r] = hand, hand, hand_velocity
        radius[r], uncertainty[r], kind[r] = hand_radius, hand_uncertainty, MEASURED
        r += 1
    if present & FOREARM:
        rot = _x_axis_rotation(direction[0], direction[1], direction[2])
        start[r] = hand + np.dot(rot, forearm[0])
        end[r] = hand + np.dot(rot, forearm[1])
        velocity[r] = hand_velocity
        radius[r], uncertainty[r], kind[r] = forearm_radius, hand_uncertainty, MEASURED
        r += 1
    if present & HAND_PATH:
        start[r], end[r], velocity[r] = hand, path_end, hand_velocity
        radius[r], uncertainty[r], kind[r] = path_radius, path_uncertainty, PATH
        r += 1
    if present & PREDICTED_HAND:
        start[r], end[r] = predicted, predicted
        velocity[r] = 0.0
        radius[r], uncertainty[r], kind[r] = predicted_radius, 0.0, PREDICTED
    return start, end, radius, velocity, uncertainty, kind, np.zeros(n, dtype=np.intp)


__all__ = [
    "FOREARM",
    "HAND",
    "HAND_PATH",
    "HEAD",
    "PREDICTED_HAND",
    "VECTORS",
    "person_parts",
]
