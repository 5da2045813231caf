"""Rigid transforms as URDF writes them: roll-pitch-yaw angles, rotation matrices, quaternions.

Rotations are 3x3 matrices; quaternions are (w, x, y, z) with w >= 0, as MuJoCo
takes them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def rpy_to_matrix(rpy: npt.ArrayLike) -> FloatArray:
    r"""Rotation matrix of URDF roll-pitch-yaw angles (fixed axes X, then Y, then Z).

    .. math::

        R = R_z(\text{yaw}) \, R_y(\text{pitch}) \, R_x(\text{roll})

    Args:
        rpy: (roll, pitch, yaw) [rad].

    Returns:
        The 3x3 rotation matrix.
    """
    r, p, y = (float(a) for a in np.asarray(rpy, dtype=float))
    cr, sr = math.cos(r), math.sin(r)
    cp, sp = math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_quat(rotation: npt.ArrayLike) -> FloatArray:
    """Unit quaternion (w, x, y, z) of a rotation matrix, with w >= 0."""
    m = np.asarray(rotation, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    quat = np.asarray(q)
    quat /= np.linalg.norm(quat)
    return quat if quat[0] >= 0.0 else -quat


@dataclass(frozen=True)
class Pose:
    """A rigid transform: ``x_parent = rotation @ x_child + translation``.

    Attributes:
        translation: [m], shape (3,).
        rotation: 3x3 rotation matrix.
    """

    translation: FloatArray = field(default_factory=lambda: np.zeros(3))
    rotation: FloatArray = field(default_factory=lambda: np.eye(3))

    @property
    def quat(self) -> FloatArray:
        """The rotation as a unit quaternion (w, x, y, z)."""
        return matrix_to_quat(self.rotation)

    def compose(self, other: Pose) -> Pose:
        """This transform followed (on the child side) by ``other``."""
        return Pose(
            self.translation + self.rotation @ other.translation, self.rotation @ other.rotation
        )

    def apply(self, points: npt.ArrayLike) -> FloatArray:
        """Map points of shape (..., 3) from the child to the parent frame."""
        return np.asarray(np.asarray(points, dtype=float) @ self.rotation.T + self.translation)


__all__ = ["Pose", "matrix_to_quat", "rpy_to_matrix"]
