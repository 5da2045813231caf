"""The rotation helpers of the package: local +x onto a direction, and the head's turn.

The person's forearm (local +x from the hand to the elbow) and the gaze marker use
:func:`x_axis_quaternion`, in the controller, the simulator and the oracle alike; the
simulated head is turned by :func:`head_quaternion`.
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
    if type(direction) is np.ndarray and direction.shape == (3,):
        dx, dy, dz = direction.tolist()
    elif type(direction) is tuple and len(direction) == 3:
        dx, dy, dz = float(direction[0]), float(direction[1]), float(direction[2])
    else:
        dx, dy, dz = (float(v) for v in np.asarray(direction, dtype=float).reshape(3))
    return np.array(x_axis_turn(dx, dy, dz))


def x_axis_turn(dx: float, dy: float, dz: float) -> tuple[float, float, float, float]:
    r""":func:`x_axis_quaternion` of ``(dx, dy, dz)`` in plain floats.

    :math:`q \propto (1 + \hat d_x,\; \hat x \times \hat d)`.
    """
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
    if type(direction) is tuple and len(direction) == 3:
        w, x, y, z = x_axis_turn(float(direction[0]), float(direction[1]), float(direction[2]))
    else:
        w, x, y, z = x_axis_quaternion(direction).tolist()
    return np.array(
        (
            (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
        )
    )


def head_quaternion(yaw: float, pitch: float) -> FloatArray:
    r"""``human_head`` orientation for a head turned ``yaw`` left and ``pitch`` up.

    :math:`q = R_z(\pi + h)\,R_y(-v)`: local +x (the face) points along
    :math:`(-\cos h \cos v, -\sin h \cos v, \sin v)`.

    Args:
        yaw: Horizontal turn :math:`h` [rad], + = the person's left (world -y).
        pitch: Vertical turn :math:`v` [rad], + = up.

    Returns:
        Unit quaternion (w, x, y, z), shape (4,).
    """
    return np.array(head_turn(yaw, pitch))


def head_turn(yaw: float, pitch: float) -> tuple[float, float, float, float]:
    """:func:`head_quaternion` in plain floats."""
    a = 0.5 * (math.pi + yaw)
    b = -0.5 * pitch
    cz, sz = math.cos(a), math.sin(a)
    cy, sy = math.cos(b), math.sin(b)
    return (cz * cy, -sz * sy, cz * sy, sz * cy)


__all__ = ["head_quaternion", "head_turn", "x_axis_matrix", "x_axis_quaternion", "x_axis_turn"]
