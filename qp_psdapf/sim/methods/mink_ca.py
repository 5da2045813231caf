"""Stock mink differential IK with its ``CollisionAvoidanceLimit``: the status quo."""

from __future__ import annotations

import math
import time

import mink
import mujoco
import numpy as np

from ...core.names import HAND_BODY, HEAD_BODY
from ...core.rotations import x_axis_quaternion
from ...qp import Observation, ProtectiveSeparation
from ...qp.limits import human_geoms, robot_collision_geoms
from .base import FloatArray, Method, MethodOutput
from .diff_ik import DiffIk, ik_output


class MinkCaMethod(Method):
    """Stock mink differential IK with its ``CollisionAvoidanceLimit`` (the status quo).

    Args:
        model: The scene.
        dt: Control period [s].
        speed: Nominal speed of the sliding target [m/s].
        minimum_distance: mink's ``minimum_distance_from_collisions`` [m]; default
            the separation's ``d_min``.
        detection_distance: mink's ``collision_detection_distance`` [m].
        name: The method's name in logs and tables.
        separation: The run's ISO/TS 15066 parameters (its ``d_min`` is the default
            minimum distance).
    """

    name = "mink_ca"

    def __init__(
        self,
        model: mujoco.MjModel,
        dt: float = 0.01,
        speed: float = 0.2,
        minimum_distance: float | None = None,
        detection_distance: float = 0.3,
        name: str = "mink_ca",
        separation: ProtectiveSeparation | None = None,
    ) -> None:
        self.name = name
        self.separation = separation or ProtectiveSeparation()
        if minimum_distance is None:
            minimum_distance = self.separation.d_min
        robot = [model.geom(g).name for g in robot_collision_geoms(model)]
        human = [model.geom(g).name for g in human_geoms(model)]
        avoid = mink.CollisionAvoidanceLimit(
            model,
            [(robot, human)],
            minimum_distance_from_collisions=minimum_distance,
            collision_detection_distance=detection_distance,
        )
        self.ik = DiffIk(model, dt, [avoid])
        self.speed = speed
        self.dt = dt
        self._hand = int(model.body_mocapid[model.body(HAND_BODY).id])
        self._head = int(model.body_mocapid[model.body(HEAD_BODY).id])

    def reset(self, q0: FloatArray) -> None:
        """Reset the IK at ``q0`` [m, rad]."""
        self.ik.reset(q0)

    def step(self, observation: Observation) -> MethodOutput:
        """One IK step towards a target sliding to the goal at the nominal speed."""
        start = time.perf_counter()
        q = np.asarray(observation.q, dtype=float)
        data = self.ik.configuration.data
        hand = np.asarray(observation.hand.position, dtype=float)
        if np.all(np.isfinite(hand)):
            data.mocap_pos[self._hand] = hand
        if observation.elbow is not None:
            data.mocap_quat[self._hand] = x_axis_quaternion(
                np.asarray(observation.elbow.position) - hand
            )
        if observation.head is not None:
            data.mocap_pos[self._head] = observation.head.position
        self.ik.sync(q)
        x = self.ik.gripper()
        goal = np.asarray(observation.goal, dtype=float)
        offset = goal - x
        distance = float(np.linalg.norm(offset))
        step = self.speed * self.dt
        target = goal if distance <= step else x + offset * (step / distance)
        dq, failed = self.ik.solve(target)
        elapsed = (time.perf_counter() - start) * 1e6
        return ik_output(
            q_target=q + dq,
            predicted_hand=None,
            speed=self.speed,
            step_size=math.nan,
            fallback=failed,
            face=None,
            tick_us=elapsed,
        )


__all__ = ["MinkCaMethod"]
