"""Scenes: the hand-written MJCF files of ``models/`` with TIAGo attached.

A scene file holds the environment and the person (mocap bodies ``human_head``
and ``human_hand``) and a frame ``robot_mount``; :func:`load_scene` builds
TIAGo from its URDF (:mod:`qp_psdapf.robot`) and attaches it there, so joint,
site and body names are the URDF's own (``arm_1_joint``, site ``gripper``).
"""

from __future__ import annotations

from pathlib import Path

import mujoco

from ..core.exceptions import SceneError
from ..core.names import HUMAN_PREFIX, REQUIRED_MOCAP_BODIES, ROBOT_MOUNT
from .options import TiagoOptions
from .tiago import add_tiago

#: Geoms of the person (every scene names its human geoms with this prefix).
HUMAN_GEOM_PREFIX = HUMAN_PREFIX


def models_dir() -> Path:
    """The folder holding the scene files.

    An installed wheel carries them as ``qp_psdapf/_models``; a source checkout
    (editable install) has them at the top of the repository as ``models/``.
    """
    here = Path(__file__).resolve().parents[1]  # the qp_psdapf package
    for candidate in (here / "_models", here.parent / "models"):
        if candidate.is_dir():
            return candidate
    raise SceneError(
        f"no scene folder found (looked for {here / '_models'} and {here.parent / 'models'})"
    )


def available_scenes() -> list[str]:
    """Names of the scenes that :func:`load_scene` accepts."""
    return sorted(p.stem for p in models_dir().glob("*.xml"))


def scene_spec(name: str = "table", robot: TiagoOptions | None = None) -> mujoco.MjSpec:
    """The scene as an uncompiled spec with the robot attached.

    Args:
        name: Scene name (a file ``models/<name>.xml``).
        robot: How to build TIAGo.

    Raises:
        SceneError: Unknown scene, or the file lacks the mount frame.
        RobotDataNotFound: TIAGo's URDF is not installed.
    """
    path = models_dir() / f"{name}.xml"
    if not path.is_file():
        raise SceneError(f"unknown scene {name!r}; available: {', '.join(available_scenes())}")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as error:
        raise SceneError(f"{path}: {error}") from error
    mount = spec.frame(ROBOT_MOUNT)
    if mount is None:
        raise SceneError(f"{path}: has no <frame name={ROBOT_MOUNT!r}> to attach the robot to")
    add_tiago(spec, frame=mount, options=robot)
    return spec


def load_scene(name: str = "table", robot: TiagoOptions | None = None) -> mujoco.MjModel:
    """Compile a scene with TIAGo in it.

    Args:
        name: Scene name; ``"table"`` is the paper's set-up (table, box, stapler,
            cup, and a person across the table).
        robot: How to build TIAGo (defaults to :class:`~qp_psdapf.robot.TiagoOptions`).

    Returns:
        The compiled model: joints ``torso_lift_joint``, ``arm_1_joint`` …
        ``arm_7_joint`` (``qpos[:8]``), site ``gripper``, mocap bodies
        ``human_hand`` and ``human_head``.

    Raises:
        SceneError: Unknown scene, or it does not compile.
        RobotDataNotFound: TIAGo's URDF is not installed.
    """
    spec = scene_spec(name, robot)
    try:
        model = spec.compile()
    except ValueError as error:
        raise SceneError(f"scene {name!r} does not compile: {error}") from error
    for body in REQUIRED_MOCAP_BODIES:
        body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
        if body_id < 0 or model.body_mocapid[body_id] < 0:
            raise SceneError(f"scene {name!r} lacks the mocap body {body!r}")
    return model
