"""The geoms the limits keep apart: the robot's, the person's, the environment's.

Names of the person's bodies and geoms in every scene built by
:func:`qp_psdapf.load_scene` live here, once.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence

import mujoco
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from ...core.names import (
    HUMAN_PREFIX,
)
from ...robot import COLLISION_GROUP

FloatArray = npt.NDArray[np.float64]


def robot_collision_geoms(model: mujoco.MjModel, root_body: str = "torso_lift_link") -> list[int]:
    """Collision geoms (group 3) of the bodies that move with the torso lift.

    These are the robot geoms that can come near a person across the table; the
    fixed base is left out.
    """
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root_body)
    if root < 0:
        raise ConfigError(f"model has no body {root_body!r}")

    def in_subtree(body: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = int(model.body_parentid[body])
        return False

    return [
        g
        for g in range(model.ngeom)
        if model.geom_group[g] == COLLISION_GROUP
        and model.geom_contype[g] != 0
        and in_subtree(int(model.geom_bodyid[g]))
    ]


def arm_geoms(
    model: mujoco.MjModel, robot_geoms: Sequence[int], root_body: str = "arm_1_link"
) -> list[int]:
    """The robot geoms of the arm proper: those in the subtree of ``root_body``."""
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root_body)
    out = []
    for g in robot_geoms:
        body = int(model.geom_bodyid[g])
        while body > 0 and body != root:
            body = int(model.body_parentid[body])
        if root >= 0 and body == root:
            out.append(int(g))
    return out


def human_geoms(model: mujoco.MjModel) -> list[int]:
    """The person's contact geoms (names ``human_*``, contact enabled)."""
    geoms = []
    for g in range(model.ngeom):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        if name.startswith(HUMAN_PREFIX) and model.geom_contype[g] != 0:
            geoms.append(g)
    return geoms


def environment_geoms(model: mujoco.MjModel) -> list[int]:
    """The static environment the robot collides with (contact bit 2: table, floor)."""
    robot = set(robot_collision_geoms(model))
    return [
        g
        for g in range(model.ngeom)
        if model.geom_contype[g] & 2 and model.geom_conaffinity[g] & 1 and g not in robot
    ]


def collision_only_model(
    model: mujoco.MjModel,
    first: Sequence[int],
    second: Sequence[int],
    margin: float,
    constraints: bool = False,
) -> mujoco.MjModel:
    """A copy of ``model`` in which only pairs of a ``first`` and a ``second`` geom collide.

    The ``second`` geoms carry ``margin`` [m] as contact margin, so ``mj_collision``
    reports every such pair closer than it. The broad phase's per-body bits and
    margins are recomputed for the new settings (MuJoCo computes them at compile
    time). With ``constraints``, contacts become frictionless single rows
    (``condim = 1``, dense Jacobian, limits and equalities off) so that
    ``mj_makeConstraint`` gives each pair's distance gradient in ``efc_J``.
    """
    cm = copy.copy(model)
    cm.geom_contype[:] = 0
    cm.geom_conaffinity[:] = 0
    cm.geom_margin[:] = 0.0
    cm.geom_gap[:] = 0.0
    cm.geom_contype[list(first)] = 1
    cm.geom_conaffinity[list(second)] = 1
    cm.geom_margin[list(second)] = margin
    cm.body_contype[:] = 0
    cm.body_conaffinity[:] = 0
    cm.body_margin[:] = 0.0
    for g in range(model.ngeom):
        body = model.geom_bodyid[g]
        cm.body_contype[body] |= cm.geom_contype[g]
        cm.body_conaffinity[body] |= cm.geom_conaffinity[g]
        cm.body_margin[body] = max(cm.body_margin[body], cm.geom_margin[g])
    disable = mujoco.mjtDisableBit
    cm.opt.disableflags &= ~int(disable.mjDSBL_CONTACT)
    if constraints:
        cm.geom_condim[:] = 1
        cm.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
        cm.opt.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
        cm.opt.disableflags |= int(disable.mjDSBL_LIMIT) | int(disable.mjDSBL_EQUALITY)
        cm.opt.disableflags |= int(disable.mjDSBL_FRICTIONLOSS)
    return cm


def geom_ids(model: mujoco.MjModel, geoms: Sequence[int | str]) -> list[int]:
    """Geom ids of ``geoms`` (ids or names).

    Raises:
        ConfigError: A geom the model does not have.
    """
    ids = []
    for g in geoms:
        gid = (
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g) if isinstance(g, str) else int(g)
        )
        if not 0 <= gid < model.ngeom:
            raise ConfigError(f"model has no geom {g!r}")
        ids.append(gid)
    return ids


def capsule_pose(start: npt.ArrayLike, end: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Centre and orientation (w, x, y, z) of a capsule whose local z runs ``start`` to ``end``."""
    ax, ay, az = np.asarray(start, dtype=float).tolist()
    bx, by, bz = np.asarray(end, dtype=float).tolist()
    centre = np.array((0.5 * (ax + bx), 0.5 * (ay + by), 0.5 * (az + bz)))
    dx, dy, dz = bx - ax, by - ay, bz - az
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm < 1e-9:
        return centre, np.array([1.0, 0.0, 0.0, 0.0])
    dx, dy, dz = dx / norm, dy / norm, dz / norm
    if dz < -1.0 + 1e-9:  # opposite to +z: half a turn about x
        return centre, np.array([0.0, 1.0, 0.0, 0.0])
    # q = (1 + z.d, z x d) normalised, z x d = (-dy, dx, 0)
    w, x, y = 1.0 + dz, -dy, dx
    n = math.sqrt(w * w + x * x + y * y)
    return centre, np.array([w / n, x / n, y / n, 0.0])


def default_robot_geoms(model: mujoco.MjModel) -> list[int]:
    """TIAGo's collision geoms, or every colliding geom of a body some joint moves."""
    try:
        return robot_collision_geoms(model)
    except ConfigError:
        pass
    moving = [int(model.body_dofnum[b]) > 0 for b in range(model.nbody)]
    for b in range(1, model.nbody):
        moving[b] = moving[b] or moving[int(model.body_parentid[b])]
    return [
        g
        for g in range(model.ngeom)
        if moving[int(model.geom_bodyid[g])]
        and (model.geom_contype[g] or model.geom_conaffinity[g])
        and int(model.geom_type[g]) != int(mujoco.mjtGeom.mjGEOM_PLANE)
    ]


__all__ = [
    "arm_geoms",
    "capsule_pose",
    "collision_only_model",
    "default_robot_geoms",
    "environment_geoms",
    "geom_ids",
    "human_geoms",
    "robot_collision_geoms",
]
