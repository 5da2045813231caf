"""The one rotation helper of the package: turn a local +x axis onto a direction.

The person's forearm (local +x from the hand to the elbow) and the gaze marker use it,
in the controller, the simulator and the oracle alike.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def x_axis_quaternion(direction: npt.ArrayLike) -> FloatArray:
    """Quaternion (w, x, y, z) of the shortest turn taking local +x onto ``direction``.

    A zero direction gives the identity; the exact opposite, half a turn about z.
    """
    return np.array(_x_axis_turn(direction))


def _x_axis_turn(direction: npt.ArrayLike) -> tuple[float, float, float, float]:
    """:func:`x_axis_quaternion` in plain floats."""
    if type(direction) is np.ndarray and direction.shape == (3,):
        dx, dy, dz = direction.tolist()
    elif type(direction) is tuple and len(direction) == 3:
        dx, dy, dz = float(direction[0]), float(direction[1]), float(direction[2])
    else:
        dx, dy, dz = (float(v) for v in np.asarray(direction, dtype=float).reshape(3))
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm < 1e-9:
        return 1.0, 0.0, 0.0, 0.0
    c = dx / norm
    if c < -1.0 + 1e-9:  # opposite: half a turn about z
        return 0.0, 0.0, 0.0, 1.0
    # axis = x × d = (0, -dz, dy) / norm; q = (1 + c, axis) normalised
    w, y, z = 1.0 + c, -dz / norm, dy / norm
    n = math.sqrt(w * w + y * y + z * z)
    return w / n, 0.0, y / n, z / n


def x_axis_matrix(direction: npt.ArrayLike) -> FloatArray:
    """The rotation matrix of :func:`x_axis_quaternion`."""
    w, x, y, z = _x_axis_turn(direction)
    return np.array(
        (
            (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
        )
    )


__all__ = ["x_axis_matrix", "x_axis_quaternion"]
