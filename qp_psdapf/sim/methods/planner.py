"""A task-space planner (APF, SDAPF, P-SDAPF) driving TIAGo through plain differential IK."""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np

from ...core.exceptions import ConfigError
from ...human import (
    DEFAULT_HUMAN_FRAME,
    ArmMotionModel,
    FaceState,
    HandState,
    HumanStateEstimator,
    OpenFaceFrame,
)
from ...planners import PlainApf, Psdapf, PsdapfConfig, Sdapf, TaskSpacePlanner
from ...qp import Observation, ProtectiveSeparation
from .base import FACE_METHODS, PLANNER_METHODS, FloatArray, Method, MethodOutput
from .diff_ik import DiffIk, ik_output


def _no_face(reason: str = "no face yet") -> FaceState:
    """The face state before any frame: invalid, :math:`E_x = 1`, :math:`H = 1`."""
    return FaceState(t=-math.inf, valid=False, e_x=1, attention=1, lost_reason=reason)


class PlannerMethod(Method):
    """A task-space planner (APF, SDAPF, P-SDAPF) driving TIAGo through plain differential IK.

    Args:
        model: The scene.
        name: One of :data:`~qp_psdapf.sim.methods.PLANNER_METHODS`.
        dt: Control period [s].
        config: The planners' parameters (default ``PsdapfConfig()``).
        arm_motion: The hand prediction of the methods that read faces.
        separation: The run's ISO/TS 15066 parameters.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        name: str,
        dt: float = 0.01,
        config: PsdapfConfig | None = None,
        arm_motion: ArmMotionModel | None = None,
        separation: ProtectiveSeparation | None = None,
    ) -> None:
        if name not in PLANNER_METHODS:
            raise ConfigError(f"unknown planner {name!r}; known: {', '.join(PLANNER_METHODS)}")
        self.name = name
        self.separation = separation or ProtectiveSeparation()
        self.planner: TaskSpacePlanner
        if name == "apf":
            self.planner = PlainApf()
        elif name == "sdapf":
            self.planner = Sdapf(config)
        else:
            self.planner = Psdapf(config)
        self.reads_face = name in FACE_METHODS
        self.estimator = HumanStateEstimator()
        self.arm_motion = arm_motion or ArmMotionModel()
        self.dt = dt
        self.ik = DiffIk(model, dt)
        self._face = _no_face()

    def reset(self, q0: FloatArray) -> None:
        """Reset the planner, the IK and the face estimator at ``q0`` [m, rad]."""
        self.ik.reset(q0)
        self.planner.reset(self.ik.gripper())
        self.estimator.reset()
        self._face = _no_face()

    def step(self, observation: Observation) -> MethodOutput:
        """Plan one waypoint and reach it by one IK step."""
        start = time.perf_counter()
        q = np.asarray(observation.q, dtype=float)
        self.ik.sync(q)
        x = self.ik.gripper()
        hand_position = np.asarray(observation.hand.position, dtype=float)
        velocity = observation.hand.velocity
        hand = HandState(
            t=float(observation.hand.t),
            position=hand_position,
            velocity=np.zeros(3) if velocity is None else np.asarray(velocity, dtype=float),
        )
        face: FaceState | None = None
        if self.reads_face:
            frame = observation.face
            if isinstance(frame, OpenFaceFrame):
                self._face = self.estimator.update(frame, now=float(observation.t))
            elif isinstance(frame, FaceState):
                # A malformed ready state is a lost face, as for the QP controller.
                problem = frame.check(float(observation.t))
                self._face = frame if problem is None else _no_face(f"malformed: {problem}")
            face = self._face
            if face.valid:
                hand = self.arm_motion.predict(hand, face, DEFAULT_HUMAN_FRAME)
        plan = self.planner.plan(x, np.asarray(observation.goal, dtype=float), hand, face, self.dt)
        dq, failed = self.ik.solve(plan.waypoint)
        elapsed = (time.perf_counter() - start) * 1e6
        setpoint = self.planner.speed_setpoint
        predicted = hand.predicted_position
        return ik_output(
            q_target=q + dq,
            predicted_hand=None if predicted is None else np.asarray(predicted),
            speed=float(setpoint),
            step_size=float(plan.step_size),
            fallback=failed,
            face=face,
            tick_us=elapsed,
        )


__all__ = ["PlannerMethod"]
