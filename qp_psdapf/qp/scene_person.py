"""The person as the scene models them: the parts' sizes and the fixed parts.

:class:`~qp_psdapf.qp.perceived_person.PerceivedPerson` reads them once: the hand's
radius and the forearm's segment (on the hand's mocap body), the head's radius and
where it stands before it is seen, and the parts fixed in the scene (``human_*`` geoms
on bodies that are not mocap: a torso standing across the table), as body parts.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
import numpy.typing as npt

from ..core.names import HAND_BODY, HEAD_BODY, HUMAN_PREFIX
from ..human.bodies import HAND_RADIUS, BodyPart
from .limits import human_geoms

FloatArray = npt.NDArray[np.float64]

#: Forearm of a scene without one: from 6 to 28 cm behind the hand, 3.5 cm thick [m].
_FOREARM = (0.06, 0.28, 0.035)


class ScenePerson(NamedTuple):
    """What the scene says of the person.

    Attributes:
        hand_radius: The hand sphere's radius [m].
        forearm: The forearm's segment in the hand body's frame (start, end) [m] and its
            radius [m] (the default one when the scene has none).
        head: Where the head is before it is seen [m], or ``None`` (no head body).
        head_radius: The head sphere's radius [m].
        fixed_parts: The parts fixed in the scene, world frame.
    """

    hand_radius: float
    forearm: tuple[FloatArray, FloatArray, float] | None
    head: FloatArray | None
    head_radius: float
    fixed_parts: tuple[BodyPart, ...]


def scene_person(model: mujoco.MjModel) -> ScenePerson:
    """The person's sizes and fixed parts in ``model`` (at its default configuration)."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    hand_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, HAND_BODY)
    head_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, HEAD_BODY)
    hand_radius, head_radius, head = HAND_RADIUS, 0.10, None
    forearm: tuple[FloatArray, FloatArray, float] | None = (
        np.array((_FOREARM[0], 0.0, 0.0)),
        np.array((_FOREARM[1], 0.0, 0.0)),
        _FOREARM[2],
    )
    fixed = []
    for g in human_geoms(model):
        body = int(model.geom_bodyid[g])
        radius = float(model.geom_size[g, 0])
        name = (
            (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "part")
            .removeprefix(HUMAN_PREFIX)
            .removesuffix("_geom")
        )
        if body == hand_body:
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
                hand_radius = radius
            else:  # the forearm: its segment in the hand body's frame
                rot = np.zeros(9)
                mujoco.mju_quat2Mat(rot, model.geom_quat[g])
                axis = rot.reshape(3, 3)[:, 2] * model.geom_size[g, 1]
                forearm = (model.geom_pos[g] - axis, model.geom_pos[g] + axis, radius)
        elif body == head_body:
            head = data.xpos[body].copy()
            head_radius = radius
        elif model.body_mocapid[body] < 0:
            centre = data.geom_xpos[g]
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
                axis = data.geom_xmat[g].reshape(3, 3)[:, 2] * model.geom_size[g, 1]
                fixed.append(BodyPart.capsule(centre - axis, centre + axis, radius, name=name))
            else:
                fixed.append(BodyPart.sphere(centre, radius, name=name))
    return ScenePerson(hand_radius, forearm, head, head_radius, tuple(fixed))


__all__ = ["ScenePerson", "scene_person"]
