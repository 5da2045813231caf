"""The controlled joints' limits as the URDF states them (no model compiled).

:class:`~qp_psdapf.robot.arm_limits.ArmLimits` reads the same limits from a
compiled model and adds the derived acceleration limits.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .chain import CONTROLLED_JOINTS, controlled_joints
from .options import TiagoOptions
from .tiago_urdf import tiago_urdf

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class JointLimits:
    """Limits of the controlled joints, straight from the URDF, in ``CONTROLLED_JOINTS`` order.

    Attributes:
        names: Joint names.
        lower: Lower position limits [m or rad].
        upper: Upper position limits [m or rad].
        velocity: Velocity limits [m/s or rad/s].
        effort: Effort limits [N or N m].
    """

    names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    velocity: FloatArray
    effort: FloatArray = field(repr=False)


def tiago_limits(options: TiagoOptions | None = None) -> JointLimits:
    """Position, velocity and effort limits of the controlled joints, from the URDF.

    Args:
        options: Which URDF to read; defaults to :class:`TiagoOptions`.

    Returns:
        The limits [m or rad, m/s or rad/s, N or N m].

    Raises:
        RobotDataNotFound: The URDF is not installed.
        RobotModelError: The URDF lacks a controlled joint.
    """
    joints = controlled_joints(tiago_urdf(options or TiagoOptions()))
    return JointLimits(
        CONTROLLED_JOINTS,
        np.array([j.lower for j in joints]),
        np.array([j.upper for j in joints]),
        np.array([j.velocity for j in joints]),
        np.array([j.effort for j in joints]),
    )


__all__ = ["JointLimits", "tiago_limits"]
