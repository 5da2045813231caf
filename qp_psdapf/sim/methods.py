"""The methods compared in the experiments, behind one interface.

Every method sees the same :class:`~qp_psdapf.qp.Observation` (what the robot
perceives) and returns joint position targets for TIAGo's position servos:

* ``qp_psdapf``, ``qp_no_prediction``, ``qp_no_psych``: the QP controller
  (:class:`~qp_psdapf.qp.PsdapfController`) and its ablations;
* ``apf``, ``sdapf``, ``psdapf``: the paper's task-space planners
  (:mod:`qp_psdapf.planners`), each tick's waypoint reached by plain
  differential IK (a mink position ``FrameTask`` on ``gripper``, DAQP);
* ``mink_ca``: stock mink differential IK with its ``CollisionAvoidanceLimit``
  between the same robot and human geoms: what a user would pick today. Its
  target slides towards the goal at the same nominal speed as the others.
  Its minimum distance is ``d_min`` (0.05 m), as a user would set it;
* ``mink_ca_margin``: the same, with the minimum distance raised to the QP's floor on
  measured distances, :math:`d_{min} + Z_d + Z_r` (0.075 m,
  :attr:`~qp_psdapf.qp.ProtectiveSeparation.floor`), so stock mink gets the same
  allowance for tracker noise and latency as ours.
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from abc import ABC, abstractmethod
from typing import NamedTuple

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.names import GRIPPER_SITE, HAND_BODY, HEAD_BODY
from ..core.rotations import x_axis_quaternion
from ..human import (
    DEFAULT_HUMAN_FRAME,
    ArmMotionModel,
    FaceState,
    HandState,
    HumanStateEstimator,
    OpenFaceFrame,
)
from ..planners import PlainApf, Psdapf, PsdapfConfig, Sdapf, TaskSpacePlanner
from ..qp import METHODS as QP_METHODS
from ..qp import ControllerConfig, Observation, ProtectiveSeparation, PsdapfController
from ..qp.limits import environment_geoms, human_geoms, robot_collision_geoms

FloatArray = npt.NDArray[np.float64]

PLANNER_METHODS = ("apf", "sdapf", "psdapf")
MINK_METHODS = ("mink_ca", "mink_ca_margin")
METHOD_NAMES: tuple[str, ...] = ("apf", "sdapf", "psdapf", *QP_METHODS, *MINK_METHODS)

#: Methods that read the person's face (the others are told nothing of it).
FACE_METHODS = frozenset({"psdapf", "qp_psdapf", "qp_no_prediction"})


class MethodOutput(NamedTuple):
    """One tick of a method, in the terms the episode log records.

    Attributes:
        q_target: Joint position targets [m, rad], shape (8,).
        predicted_hand: The predicted hand :math:`P_{pre}` [m], or ``None``.
        speed: The method's speed setpoint [m/s].
        velocity_scale: Scale of the joint velocity limits [-].
        step_size: The method's step size [m] (NaN when it has none).
        slack: Largest separation slack [m] (0 when it has none).
        elastic: Whether the psychological limits were lifted for safety.
        active: Number of active constraints.
        fallback: Whether the command is a fallback (not the method's solution).
        face: The face state the method used, or ``None`` for methods without faces.
        tick_us: Wall time of the method's whole tick [µs].
    """

    q_target: FloatArray
    predicted_hand: FloatArray | None
    speed: float
    velocity_scale: float
    step_size: float
    slack: float
    elastic: bool
    active: int
    fallback: bool
    face: FaceState | None
    tick_us: float


class Method(ABC):
    """A controller under comparison.

    Attributes:
        name: The method's name in logs and tables.
        separation: The run's ISO/TS 15066 parameters: the one source of ``d_min``
            for the method, the episode's log (its metadata), the metrics and the
            figures.
    """

    name: str
    separation: ProtectiveSeparation = ProtectiveSeparation()

    @abstractmethod
    def reset(self, q0: FloatArray) -> None:
        """Start an episode from joint positions ``q0``."""

    @abstractmethod
    def step(self, observation: Observation) -> MethodOutput:
        """One control tick."""


class QpMethod(Method):
    """The QP controller (or one of its ablations)."""

    def __init__(
        self, model: mujoco.MjModel, name: str = "qp_psdapf", config: ControllerConfig | None = None
    ) -> None:
        if name not in QP_METHODS:
            raise ConfigError(f"unknown QP method {name!r}; known: {', '.join(QP_METHODS)}")
        base = config or ControllerConfig()
        self.name = name
        self.separation = base.separation
        self.controller = PsdapfController(model, dataclasses.replace(base, method=name))  # type: ignore[arg-type]

    def reset(self, q0: FloatArray) -> None:
        """Reset the controller at ``q0``."""
        self.controller.reset(q0)

    def step(self, observation: Observation) -> MethodOutput:
        """One tick of the controller."""
        start = time.perf_counter()
        command = self.controller.step(observation)
        elapsed = (time.perf_counter() - start) * 1e6
        return MethodOutput(
            q_target=command.q_target,
            predicted_hand=command.predicted_hand,
            speed=command.speed,
            velocity_scale=command.velocity_scale,
            step_size=command.step_size,
            slack=command.slack,
            elastic=command.elastic,
            active=len(command.active_constraints),
            fallback=command.fallback is not None,
            face=command.face,
            tick_us=elapsed,
        )


class _DiffIk:
    """One differential-IK step to a gripper position, with joint and velocity limits.

    It runs on its own commanded configuration (as mink's examples do), not on
    the measured joints: a deadbeat IK step (gain 1) computed from a lagging
    measurement would be repeated by the servo reference every tick and overshoot.
    The commanded configuration is re-anchored to the measured one when they drift
    more than ``resync`` apart (the arm held back by contact).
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


class PlannerMethod(Method):
    """A task-space planner (APF, SDAPF, P-SDAPF) driving TIAGo through plain differential IK."""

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
        self.ik = _DiffIk(model, dt)
        self._face = FaceState(
            t=-math.inf, valid=False, e_x=1, attention=1, lost_reason="no face yet"
        )

    def reset(self, q0: FloatArray) -> None:
        """Reset the planner, the IK and the face estimator at ``q0``."""
        self.ik.reset(q0)
        self.planner.reset(self.ik.gripper())
        self.estimator.reset()
        self._face = FaceState(
            t=-math.inf, valid=False, e_x=1, attention=1, lost_reason="no face yet"
        )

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
                self._face = frame
            face = self._face
            if face.valid:
                hand = self.arm_motion.predict(hand, face, DEFAULT_HUMAN_FRAME)
        plan = self.planner.plan(x, np.asarray(observation.goal, dtype=float), hand, face, self.dt)
        dq, failed = self.ik.solve(plan.waypoint)
        elapsed = (time.perf_counter() - start) * 1e6
        setpoint = self.planner.speed_setpoint
        return MethodOutput(
            q_target=q + dq,
            predicted_hand=None
            if hand.predicted_position is None
            else np.asarray(hand.predicted_position),
            speed=float(setpoint),
            velocity_scale=1.0,
            step_size=float(plan.step_size),
            slack=0.0,
            elastic=False,
            active=0,
            fallback=failed,
            face=face,
            tick_us=elapsed,
        )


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
        self.ik = _DiffIk(model, dt, [avoid])
        self.speed = speed
        self.dt = dt
        self._hand = int(model.body_mocapid[model.body(HAND_BODY).id])
        self._head = int(model.body_mocapid[model.body(HEAD_BODY).id])

    def reset(self, q0: FloatArray) -> None:
        """Reset the IK at ``q0``."""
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
        return MethodOutput(
            q_target=q + dq,
            predicted_hand=None,
            speed=self.speed,
            velocity_scale=1.0,
            step_size=math.nan,
            slack=0.0,
            elastic=False,
            active=0,
            fallback=failed,
            face=None,
            tick_us=elapsed,
        )


def make_method(
    model: mujoco.MjModel, name: str, dt: float = 0.01, config: ControllerConfig | None = None
) -> Method:
    """The method called ``name`` (see :data:`METHOD_NAMES`), for ``model``."""
    base = config or ControllerConfig(dt=dt)
    separation = base.separation
    if name in QP_METHODS:
        return QpMethod(model, name, base)
    if name in PLANNER_METHODS:
        return PlannerMethod(model, name, dt, base.psdapf, separation=separation)
    if name in MINK_METHODS:
        minimum = separation.floor if name == "mink_ca_margin" else separation.d_min
        return MinkCaMethod(model, dt, base.psdapf.speed, minimum, name=name, separation=separation)
    raise ConfigError(f"unknown method {name!r}; known: {', '.join(METHOD_NAMES)}")
