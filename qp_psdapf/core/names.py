"""The names the scenes, the controller and the simulator agree on: one home each.

Every scene (``models/*.xml``) names the person's bodies and geoms with
:data:`HUMAN_PREFIX`; its mocap bodies are moved by the simulator, never read by the
controller (the person reaches it as a value). The robot's tool point is the site
:data:`GRIPPER_SITE`.
"""

from __future__ import annotations

#: Name of the tool-point site (MuJoCo) and frame (Pinocchio).
GRIPPER_SITE = "gripper"
#: Prefix of the person's bodies and geoms in every scene.
HUMAN_PREFIX = "human_"
#: The tracked hand (a mocap body; its geom is a sphere, the forearm a capsule).
HAND_BODY = "human_hand"
#: The head (a mocap body).
HEAD_BODY = "human_head"
#: The second hand of the two-handed strikes (a mocap body, parked when unused).
SECOND_HAND_BODY = "human_hand_2"
#: Where the controller predicts the hand will be (the paper's :math:`P_{pre}`), drawn.
PREDICTED_HAND_BODY = "human_hand_predicted"
#: The hand's path over the next instants, drawn.
HAND_PATH_BODY = "human_hand_path"
#: Geom of the predicted hand.
PREDICTED_HAND_GEOM = "human_hand_predicted_geom"
#: Geom of the hand's path (a capsule ahead of the hand).
HAND_PATH_GEOM = "human_hand_path_geom"
#: Mocap bodies every scene provides (checked by :func:`~qp_psdapf.robot.scenes.load_scene`).
REQUIRED_MOCAP_BODIES = (HAND_BODY, HEAD_BODY)
#: The pick-and-place objects of the ``table`` scene (mocap bodies).
STAPLER_BODY = "stapler"
CUP_BODY = "cup"
#: The frame in every scene where the robot's root link is attached.
ROBOT_MOUNT = "robot_mount"

__all__ = [
    "CUP_BODY",
    "GRIPPER_SITE",
    "HAND_BODY",
    "HAND_PATH_BODY",
    "HAND_PATH_GEOM",
    "HEAD_BODY",
    "HUMAN_PREFIX",
    "PREDICTED_HAND_BODY",
    "PREDICTED_HAND_GEOM",
    "REQUIRED_MOCAP_BODIES",
    "ROBOT_MOUNT",
    "SECOND_HAND_BODY",
    "STAPLER_BODY",
]
