"""The true separation between the robot and the person, as the metrics define it.

``min_separation_m`` (DESIGN.md, Metrics) is the minimum surface distance between
any robot collision geom and any human geom; ``contact_closing_speed`` needs the
robot's speed towards the person at the closest pair. :class:`SeparationMeter`
measures both on a private copy of the model where only robot–human pairs collide.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
import numpy.typing as npt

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
        data = self._data
        mujoco.mj_comPos(self.model, data)
        mujoco.mj_jac(self.model, data, self._jac, None, point, int(self.model.geom_bodyid[robot]))
        closing = float(normal @ (self._jac @ np.asarray(qvel, dtype=float)))
        return ClosestPair(distance, normal, closing)

    def _closest_contact(
        self, qpos: FloatArray, mocap_pos: FloatArray, mocap_quat: FloatArray
    ) -> tuple[float, FloatArray, FloatArray, int] | None:
        """``(distance, normal robot -> person, robot witness point, robot geom)`` or ``None``."""
        data = self._data
        data.qpos[:] = qpos
        data.mocap_pos[:] = mocap_pos
        data.mocap_quat[:] = mocap_quat
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_collision(self.model, data)
        count = data.ncon
        if count == 0:
            return None
        # Read through the contact arrays, in plain floats: the first closest contact.
        contacts = data.contact
        distances = contacts.dist[:count].tolist()
        distance = min(distances)
        i = distances.index(distance)
        g1, g2 = contacts.geom[i].tolist()
        nx, ny, nz = contacts.frame[i, :3].tolist()  # from geom1 to geom2
        robot = g1 if self._is_robot[g1] else g2
        if robot == g2:
            nx, ny, nz = -nx, -ny, -nz
        half = 0.5 * distance
        px, py, pz = contacts.pos[i].tolist()
        point = np.array((px - nx * half, py - ny * half, pz - nz * half))
        return distance, np.array((nx, ny, nz)), point, robot


__all__ = ["SEPARATION_CAP", "ClosestPair", "SeparationMeter"]
