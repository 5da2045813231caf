"""How to build TIAGo: the URDF to read, the tool point, collision padding, servo gains."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class TiagoOptions:
    """How to build TIAGo.

    Attributes:
        variant: URDF file name (without ``.urdf``) in example-robot-data's
            ``tiago_description/robots``.
        urdf_path: Use this URDF instead of the installed one (also settable with
            the ``QP_PSDAPF_TIAGO_URDF`` environment variable).
        gripper_offset: Tool point in the ``wrist_ft_tool_link`` frame [m].
        tool_proxy_radius: Radius of the capsule standing in for the hand's volume [m].
        collision_margin: Padding added to every fitted capsule radius and box half
            extent [m]; PAL's own collision config pads the forearm links by 0.025 m.
        visual_meshes: Attach the STL visual meshes (off: faster compile, same physics).
        arm_kp: Position gain of the arm actuators [N m/rad].
        arm_kv: Velocity gain of the arm actuators [N m s/rad].
        torso_kp: Position gain of the torso lift actuator [N/m].
        torso_kv: Velocity gain of the torso lift actuator [N s/m].
        armature: Reflected rotor inertia added to every controlled joint [kg m^2].
        gravity_compensation: Compensate gravity on the moving bodies, as TIAGo's
            own controllers do, so the position servos only track motion.
    """

    variant: str = "tiago_no_hand"
    urdf_path: Path | None = None
    gripper_offset: tuple[float, float, float] = (0.13, 0.0, 0.0)
    tool_proxy_radius: float = 0.045
    collision_margin: float = 0.0
    visual_meshes: bool = True
    arm_kp: float = 300.0
    arm_kv: float = 10.0
    torso_kp: float = 30000.0
    torso_kv: float = 3000.0
    armature: float = 0.01
    gravity_compensation: bool = True


__all__ = ["TiagoOptions"]
