"""The robot: TIAGo read from its URDF, its scenes, its joint limits and its servos.

Two models of the same kinematic chain come out of one URDF, both built in memory
(the URDF's licence forbids writing derivatives to the repository):

* ``tiago``: the MuJoCo spec and model (``add_tiago``, ``tiago_spec``,
  ``load_tiago``), from ``inertials`` (masses), ``shapes`` (geoms, their groups
  and contact bits) and ``meshes`` (mesh files and the primitives fitted to them
  by ``collision_fit``);
* ``pinocchio_model``: the Pinocchio model (``tiago_pinocchio``).

``urdf`` is the reader; ``tiago_urdf`` finds TIAGo's URDF among the files
``example-robot-data`` installs; ``options`` holds :class:`TiagoOptions`;
``chain`` the controlled joints, a ready pose and the tool link; ``urdf_limits``
the URDF's joint limits; ``scenes`` attaches TIAGo to the hand-written scenes in
``models/``; ``arm_limits`` holds the model's position, velocity and derived
acceleration limits; ``servo`` the position servos' integrated reference.
"""

from __future__ import annotations

from .chain import ARM_JOINTS, CONTROLLED_JOINTS, READY_QPOS, TOOL_LINK
from .options import TiagoOptions
from .pinocchio_model import tiago_pinocchio
from .shapes import COLLISION_GROUP, ROBOT_CONAFFINITY, ROBOT_CONTYPE, VISUAL_GROUP
from .tiago import add_tiago, load_tiago, tiago_spec
from .tiago_urdf import URDF_ENV, find_tiago_urdf
from .urdf_limits import JointLimits, tiago_limits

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
