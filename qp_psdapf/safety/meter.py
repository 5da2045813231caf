"""The true separation between the robot and the person, as the metrics define it.

``min_separation_m`` (DESIGN.md, Metrics) is the minimum surface distance between
any robot collision geom and any human geom; ``contact_closing_speed`` needs the
robot's speed towards the person at the closest pair. :class:`SeparationMeter`
measures both on a private copy of the model where only robot–human pairs collide.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numba
import numpy as np
import numpy.typing as npt

from ..core.exceptions import DataError
from ..qp.limits import collision_only_model, human_geoms, robot_collision_geoms

FloatArray = npt.NDArray[np.float64]

#: Separation reported when no robot–human pair is within this distance [m].
SEPARATION_CAP = 0.6


class ClosestPair(NamedTuple):
    """The closest robot–human pair.

    Attributes:
        distance: Surface distance [m] (negative: penetration).
        normal: Unit vector from the robot's witness point to the person's.
        closing_speed: Velocity of the robot's witness point along ``normal``
            [m/s] (positive: towards the person).
    """

    distance: float
    normal: FloatArray
    closing_speed: float


class SeparationMeter:
    """True minimum surface distance between robot collision geoms and human geoms.

    Also the robot's *closing speed* at the closest pair: the velocity of the robot's
    witness point along the unit normal from it to the person (m/s, positive =
    moving towards the person), from the joint velocities.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        robot = robot_collision_geoms(model)
        people = human_geoms(model)
        meter = collision_only_model(model, robot, people, SEPARATION_CAP)
        self.model = meter
        self._data = mujoco.MjData(meter)
        self._is_robot = np.zeros(model.ngeom, dtype=bool)
        self._is_robot[robot] = True
        self._jac = np.zeros((3, model.nv))
        data = self._data
        self._qpos, self._mocap_pos, self._mocap_quat = data.qpos, data.mocap_pos, data.mocap_quat
        self._geom_body = meter.geom_bodyid.astype(np.intp)
        self._pair = np.zeros(7)  # distance, normal (3), robot witness point (3)
        self._warm_up()

    def _warm_up(self) -> None:
        """Compile (or load from numba's cache) the kernels now, not at the first contact.

        MuJoCo's contact fields are strided views into its contact structs, which numba
        types as contiguous for one contact and as strided for more: both are loaded.
        """
        for n, step in ((1, 1), (2, 2)):
            nearest_contact(
                np.zeros(n * step)[::step],
                np.zeros((n, 2 * step), dtype=np.int32)[:, :2],
                np.zeros((n, 9 * step))[:, :9],
                np.zeros((n, 3 * step))[:, :3],
                self._is_robot,
                np.zeros(7),
            )
        closing_speed(np.zeros(3), self._jac, np.zeros(self._jac.shape[1]))

    def __call__(self, qpos: FloatArray, mocap_pos: FloatArray, mocap_quat: FloatArray) -> float:
        """The true separation [m] (:data:`SEPARATION_CAP` when no pair is that near)."""
        return self.closest(qpos, mocap_pos, mocap_quat).distance

    def closest(
        self,
        qpos: FloatArray,
        mocap_pos: FloatArray,
        mocap_quat: FloatArray,
        qvel: FloatArray | None = None,
    ) -> ClosestPair:
        """The closest robot–human pair (distance, normal, robot closing speed).

        The closing speed is 0 when no ``qvel`` is given; with no pair within
        :data:`SEPARATION_CAP` the distance is the cap and the normal zero.
        """
        found = self._closest_contact(qpos, mocap_pos, mocap_quat)
        if found is None:
            return ClosestPair(SEPARATION_CAP, np.zeros(3), 0.0)
        distance, normal, point, robot = found
        if qvel is None:
            return ClosestPair(distance, normal, 0.0)
        model, data, jac = self.model, self._data, self._jac
        mujoco.mj_comPos(model, data)
        mujoco.mj_jac(model, data, jac, None, point, int(self._geom_body[robot]))
        velocity = np.ascontiguousarray(qvel, dtype=float)
        if velocity.shape != (jac.shape[1],):
            raise DataError(f"qvel must have {jac.shape[1]} values, got shape {velocity.shape}")
        speed = closing_speed(normal, jac, velocity)
        return ClosestPair(distance, normal, speed)

    def _closest_contact(
        self, qpos: FloatArray, mocap_pos: FloatArray, mocap_quat: FloatArray
    ) -> tuple[float, FloatArray, FloatArray, int] | None:
        """``(distance, normal robot -> person, robot witness point, robot geom)`` or ``None``."""
        model, data = self.model, self._data
        self._qpos[:] = qpos
        self._mocap_pos[:] = mocap_pos
        self._mocap_quat[:] = mocap_quat
        mujoco.mj_kinematics(model, data)
        mujoco.mj_collision(model, data)
        if data.ncon == 0:
            return None
        contacts = data.contact
        pair = self._pair
        robot = nearest_contact(
            contacts.dist, contacts.geom, contacts.frame, contacts.pos, self._is_robot, pair
        )
        return float(pair[0]), pair[1:4].copy(), pair[4:7].copy(), robot


@numba.njit(cache=True)
def nearest_contact(
    dist: FloatArray,
    geom: npt.NDArray[np.int32],
    frame: FloatArray,
    pos: FloatArray,
    is_robot: npt.NDArray[np.bool_],
    pair: FloatArray,
) -> int:
    """The first closest of the contacts: its robot geom, and ``pair`` written.

    ``pair`` = (distance [m], unit normal from the robot's witness point to the
    person's, the robot's witness point [m]): MuJoCo's contact frame runs from
    ``geom[0]`` to ``geom[1]`` and its point lies midway between the witnesses.

    Args:
        dist: The contacts' distances, (ncon,), ncon >= 1.
        geom: Their geom pairs, (ncon, 2).
        frame: Their frames (normal first), (ncon, 9).
        pos: Their midpoints, (ncon, 3).
        is_robot: Whether each geom of the model is the robot's.
        pair: Written, (7,).
    """
    i = 0
    for k in range(1, dist.shape[0]):
        if dist[k] < dist[i]:
            i = k
    distance = dist[i]
    g1, g2 = geom[i, 0], geom[i, 1]
    robot = g1 if is_robot[g1] else g2
    sign = -1.0 if robot == g2 else 1.0
    half = 0.5 * distance
    pair[0] = distance
    for axis in range(3):
        normal = frame[i, axis] * sign
        pair[1 + axis] = normal
        pair[4 + axis] = pos[i, axis] - normal * half
    return int(robot)


@numba.njit(cache=True)
def closing_speed(normal: FloatArray, jac: FloatArray, qvel: FloatArray) -> float:
    r"""The robot point's speed along the normal, :math:`n^\top (J \dot q)` [m/s]."""
    speed = 0.0
    for axis in range(3):
        velocity = 0.0
        for j in range(jac.shape[1]):
            velocity += jac[axis, j] * qvel[j]
        speed += normal[axis] * velocity
    return speed


__all__ = ["SEPARATION_CAP", "ClosestPair", "SeparationMeter", "closing_speed", "nearest_contact"]
