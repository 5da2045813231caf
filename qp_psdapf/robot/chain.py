"""TIAGo's controlled chain: the joints the controllers move, a ready pose, the tool link.

Every model built from the URDF (MuJoCo and Pinocchio) has these joints, in this
order, and no other degree of freedom: the head, wheels and casters are fixed at
zero.
"""

from __future__ import annotations

from ..core.exceptions import RobotModelError
from .urdf import Joint, Urdf

#: The joints the controllers move, in MuJoCo ``qpos`` order.
CONTROLLED_JOINTS: tuple[str, ...] = (
    "torso_lift_joint",
    "arm_1_joint",
    "arm_2_joint",
    "arm_3_joint",
    "arm_4_joint",
    "arm_5_joint",
    "arm_6_joint",
    "arm_7_joint",
)

#: A ready pose, gripper above the near edge of the table at about (0.45, -0.20,
#: 1.05) m, clear of the table, every joint inside its range [m, rad].
READY_QPOS: tuple[float, ...] = (0.10, 0.33, -0.38, -2.85, 2.03, 0.42, -1.07, 0.0)

#: The arm joints (the torso lift excluded).
ARM_JOINTS: tuple[str, ...] = CONTROLLED_JOINTS[1:]

#: Link that carries the tool point.
TOOL_LINK = "wrist_ft_tool_link"


def controlled_joints(urdf: Urdf) -> list[Joint]:
    """The URDF's joints named in :data:`CONTROLLED_JOINTS`, in that order.

    Args:
        urdf: The parsed TIAGo URDF.

    Returns:
        One :class:`~qp_psdapf.robot.urdf.Joint` per controlled joint (limits in
        m or rad, m/s or rad/s, N or N m).

    Raises:
        RobotModelError: The URDF lacks one of them (the first missing is named).
    """
    joints = []
    for name in CONTROLLED_JOINTS:
        if name not in urdf.joints:
            raise RobotModelError(f"{urdf.path}: has no joint {name!r}")
        joints.append(urdf.joints[name])
    return joints


__all__ = ["ARM_JOINTS", "CONTROLLED_JOINTS", "READY_QPOS", "TOOL_LINK", "controlled_joints"]
