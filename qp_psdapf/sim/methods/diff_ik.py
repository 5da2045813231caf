"""The plain differential IK the task-space methods reach their targets with (mink, DAQP)."""

from __future__ import annotations

import warnings

import mink
import mujoco
import numpy as np

from ...core.names import GRIPPER_SITE
from ...human import FaceState
from ...qp.limits import environment_geoms, robot_collision_geoms
from .base import FloatArray, MethodOutput


class DiffIk:
    """One differential-IK step to a gripper position, with joint and velocity limits.

    It runs on its own commanded configuration (as mink's examples do), not on
    the measured joints: a deadbeat IK step (gain 1) computed from a lagging
    measurement would be repeated by the servo reference every tick and overshoot.
    The commanded configuration is re-anchored to the measured one when they drift
    more than ``resync`` apart (the arm held back by contact).

    Args:
        model: The scene.
        dt: Control period [s].
        limits: Limits besides the joint, velocity and scenery ones (a method's
            collision avoidance).
        resync: Drift between the commanded and measured joints past which the
            commanded configuration is re-anchored [rad, m].
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        dt: float,
        limits: list[mink.Limit] | None = None,
        resync: float = 0.1,
    ) -> None:
        self.model = model
        self.dt = dt
        self.resync = resync
        self.configuration = mink.Configuration(model)
        self.task = mink.FrameTask(GRIPPER_SITE, "site", position_cost=1.0, orientation_cost=0.0)
        self.posture = mink.PostureTask(model, cost=1e-2, gain=0.02)
        self.damping = mink.DampingTask(model, cost=1e-3)
        velocities = {model.joint(j).name: float(model.jnt_user[j, 0]) for j in range(model.njnt)}
        robot = [model.geom(g).name for g in robot_collision_geoms(model)]
        scenery = [model.geom(g).name for g in environment_geoms(model)]
        # The table and the floor are avoided by every method alike (2 cm).
        table = mink.CollisionAvoidanceLimit(
            model,
            [(robot, scenery)],
            minimum_distance_from_collisions=0.02,
            collision_detection_distance=0.1,
        )
        self.limits: list[mink.Limit] = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(model, velocities),
            table,
            *(limits or []),
        ]
        self._site = model.site(GRIPPER_SITE).id

    def reset(self, q0: FloatArray) -> None:
        """Start from joint positions ``q0`` [m, rad], the posture target too."""
        self.configuration.update(q0)
        self.posture.set_target(q0)
        self.q = np.array(q0, dtype=float)

    def sync(self, measured: FloatArray) -> FloatArray:
        """The commanded configuration, re-anchored if it drifted from ``measured``."""
        if float(np.abs(self.q - measured).max()) > self.resync:
            self.q = np.array(measured, dtype=float)
        self.configuration.update(self.q)
        return self.q

    def gripper(self) -> FloatArray:
        """The gripper's position at the commanded configuration [m], shape (3,)."""
        return self.configuration.data.site_xpos[self._site].copy()

    def solve(self, target: FloatArray) -> tuple[FloatArray, bool]:
        """Joint displacement towards ``target`` [m]; ``(0, True)`` if the QP fails."""
        self.task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.identity(), target))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                velocity = mink.solve_ik(
                    self.configuration,
                    [self.task, self.posture, self.damping],
                    self.dt,
                    "daqp",
                    limits=self.limits,
                )
        except mink.NoSolutionFound:
            return np.zeros(self.model.nv), True
        dq = velocity * self.dt
        self.q = self.q + dq
        return dq, False


def ik_output(
    q_target: FloatArray,
    predicted_hand: FloatArray | None,
    speed: float,
    step_size: float,
    fallback: bool,
    face: FaceState | None,
    tick_us: float,
) -> MethodOutput:
    """One tick of a method driven by :class:`DiffIk`.

    Such a method scales no velocity limit, uses no slack, never lifts limits and
    reports no active constraint.

    Args:
        q_target: Joint position targets [m, rad], shape (8,).
        predicted_hand: The predicted hand [m], or ``None``.
        speed: The method's speed setpoint [m/s].
        step_size: The method's step size [m] (NaN when it has none).
        fallback: Whether the IK failed (the command holds still).
        face: The face state the method used, or ``None``.
        tick_us: Wall time of the whole tick [µs].

    Returns:
        The tick's output.
    """
    return MethodOutput(
        q_target=q_target,
        predicted_hand=predicted_hand,
        speed=speed,
        velocity_scale=1.0,
        step_size=step_size,
        slack=0.0,
        elastic=False,
        active=0,
        fallback=fallback,
        face=face,
        tick_us=tick_us,
    )


__all__ = ["DiffIk", "ik_output"]
