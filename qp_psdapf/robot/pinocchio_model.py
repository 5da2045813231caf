"""TIAGo's controlled chain as a Pinocchio model, from the same URDF as the MuJoCo one.

Every joint that is not in :data:`~qp_psdapf.robot.chain.CONTROLLED_JOINTS` is
locked at zero, and a frame ``gripper`` is added at the tool point, the MuJoCo
site's placement, so both models agree on the tool's pose and Jacobian.
"""

from __future__ import annotations

import numpy as np

from ..core.exceptions import RobotModelError
from ..core.names import GRIPPER_SITE
from .chain import CONTROLLED_JOINTS, TOOL_LINK
from .options import TiagoOptions
from .tiago_urdf import tiago_urdf_path


def tiago_pinocchio(options: TiagoOptions | None = None) -> tuple[object, int]:
    """The same chain as a Pinocchio model.

    Every joint that is not in :data:`CONTROLLED_JOINTS` is locked at zero, and a
    frame ``gripper`` is added at the tool point (``gripper_offset`` [m] in the
    ``wrist_ft_tool_link`` frame).

    Args:
        options: Build options; defaults to :class:`TiagoOptions`.

    Returns:
        ``(model, gripper_frame_id)``; ``model.nq == model.nv == 8`` in
        ``CONTROLLED_JOINTS`` order.

    Raises:
        RobotDataNotFound: The URDF is not installed.
        RobotModelError: The reduced model's joints are not the controlled ones.
    """
    import pinocchio as pin

    options = options or TiagoOptions()
    path = tiago_urdf_path(options)
    full = pin.buildModelFromUrdf(str(path))
    lock = [full.getJointId(n) for n in full.names[1:] if n not in CONTROLLED_JOINTS]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    names = tuple(model.names[1:])
    if names != CONTROLLED_JOINTS:
        raise RobotModelError(f"{path}: Pinocchio joint order {names} != {CONTROLLED_JOINTS}")
    tool_id = model.getFrameId(TOOL_LINK)
    tool = model.frames[tool_id]
    placement = tool.placement * pin.SE3(np.eye(3), np.asarray(options.gripper_offset, dtype=float))
    frame_id = model.addFrame(
        pin.Frame(GRIPPER_SITE, tool.parentJoint, tool_id, placement, pin.FrameType.OP_FRAME)
    )
    return model, int(frame_id)


__all__ = ["tiago_pinocchio"]
