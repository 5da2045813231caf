"""The robot: TIAGo read from its URDF, its scenes, its joint limits and its servos.

``tiago`` builds the MuJoCo model (and the Pinocchio one) from the URDF that
``example-robot-data`` installs (``urdf``: the reader; ``collision_fit``: boxes and
capsules fitted to the meshes); ``scenes`` attaches it to the hand-written scenes
in ``models/``; ``arm_limits`` holds the URDF's position, velocity and derived
acceleration limits; ``servo`` the position servos' integrated reference.
"""

from __future__ import annotations

from .tiago import (
    ARM_JOINTS,
    COLLISION_GROUP,
    CONTROLLED_JOINTS,
    READY_QPOS,
    ROBOT_CONAFFINITY,
    ROBOT_CONTYPE,
    TOOL_LINK,
    URDF_ENV,
    VISUAL_GROUP,
    JointLimits,
    TiagoOptions,
    add_tiago,
    find_tiago_urdf,
    load_tiago,
    tiago_limits,
    tiago_pinocchio,
    tiago_spec,
)

__all__ = [
    "ARM_JOINTS",
    "COLLISION_GROUP",
    "CONTROLLED_JOINTS",
    "READY_QPOS",
    "ROBOT_CONAFFINITY",
    "ROBOT_CONTYPE",
    "TOOL_LINK",
    "URDF_ENV",
    "VISUAL_GROUP",
    "JointLimits",
    "TiagoOptions",
    "add_tiago",
    "find_tiago_urdf",
    "load_tiago",
    "tiago_limits",
    "tiago_pinocchio",
    "tiago_spec",
]
