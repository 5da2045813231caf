r"""``PsdapfController``: P-SDAPF as a differential-IK QP, one ``step`` per control tick.

Each tick (period :math:`\Delta t`):

1. **Human state.** The face frame (or a ready :class:`~qp_psdapf.human.FaceState`)
   gives expression :math:`E_x` and attention :math:`H, A_h`; the tracked hand gives
   :math:`P_{ot}, v_o`; the arm-motion model gives the predicted hand
   :math:`P_{pre}, V_{pre}` from a head or gaze turn.
2. **Psychological limits.** The P-SDAPF speed and step rules
   (:func:`~qp_psdapf.fields.psdapf_speed`, :func:`~qp_psdapf.fields.psdapf_step_size`)
   give the speed :math:`V` and step :math:`S`; the joint velocity limits are scaled
   by :math:`s = \min(V, S/t_m) / V_{nom}` and the gripper's motion is bounded by
   :math:`\min(V, S/t_m)\Delta t` per tick.
3. **Forces as costs.** :math:`F_{att}`, :math:`F_{rep}` and :math:`F_{rev}` from
   :mod:`qp_psdapf.fields` (at the current and the predicted hand) become the
   attraction task and two work terms (:mod:`qp_psdapf.qp.tasks`).
4. **Separation as constraints.** :class:`~qp_psdapf.qp.limits.HandSeparationLimit`
   keeps every robot geom from the hand, the forearm (and the rest of the person)
   and the predicted hand, to the ISO/TS 15066 protective distance.
5. **Solve** (:mod:`qp_psdapf.qp.solver`), and on failure fall back to a retreat
   along the separation gradient, or to standing still. ``step`` never raises
   because of the solver; it raises :class:`~qp_psdapf.exceptions.ObservationError`
   only for a malformed observation (wrong shapes, non-finite joints or goal, time
   going backwards), which is a caller's bug, not a state of the world.

A lost face (``success = 0``, low confidence, NaN, stale) puts the controller in
its cautious mode: the slowest speed and step at once, and the predicted hand
widened into a sphere of ``lost_face_radius`` around the hand.
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import Literal, NamedTuple

import mink
import mujoco
import numpy as np
import numpy.typing as npt
from mink.tasks import BaseTask

from .. import fields as eq
from ..exceptions import ConfigError, ObservationError
from ..human import (
    DEFAULT_HUMAN_FRAME,
    ArmMotionModel,
    FaceState,
    HandState,
    HumanFrame,
    HumanStateEstimator,
    OpenFaceFrame,
)
from ..human.tracking import HandTracker, TrackerConfig
from ..planners import PsdapfConfig
from ..robot import GRIPPER_SITE
from .limits import (
    HAND_BODY,
    HAND_PATH_BODY,
    HAND_PATH_GEOM,
    HEAD_BODY,
    PREDICTED_HAND_BODY,
    EndEffectorMotionLimit,
    HandSeparationLimit,
    ScaledVelocityLimit,
    capsule_pose,
    environment_geoms,
)
from .separation import ProtectiveSeparation
from .solver import PsdapfQP, SolverSettings
from .tasks import (
    DistanceRepulsionTask,
    GoalAttractionTask,
    SmoothingTask,
    VelocityRepulsionTask,
)

FloatArray = npt.NDArray[np.float64]

Method = Literal["qp_psdapf", "qp_no_prediction", "qp_no_psych"]
METHODS: tuple[str, ...] = ("qp_psdapf", "qp_no_prediction", "qp_no_psych")

#: Where the predicted-hand ghost is parked when there is no prediction [m].
_PARKED = np.array([0.0, 0.0, -100.0])


@dataclass(frozen=True)
class ControllerConfig:
    r"""Parameters of :class:`PsdapfController`, with units.

    Attributes:
        dt: Control period [s]; 0.01 s, the rate of TIAGo's arm controllers.
        method: ``"qp_psdapf"`` (everything), ``"qp_no_prediction"`` (no predicted
            hand: forces and constraints at the current hand only) or
            ``"qp_no_psych"`` (no emotion or attention scaling: nominal speed and step).
        psdapf: The P-SDAPF gains, radii, speed and step rules (shared with the
            task-space planner :class:`~qp_psdapf.planners.Psdapf`).
        separation: ISO/TS 15066 protective separation parameters.
        damper_gain: :math:`\xi`, fraction of the excess separation that may close per tick [-].
        max_separation_rows: Robot–human pairs kept as rows each tick (the closest).
        environment_clearance: Distance kept from the table and the floor [m].
        environment_rows: Robot–environment pairs kept as rows each tick (0: none).
        max_robot_point_speed: Largest speed of any robot point [m/s], for the
            detection distance; the gripper is held to ``psdapf.speed`` but the elbow
            of a 7-DOF arm can move faster while the tool moves slowly.
        attraction_cost: Weight of the goal attraction residual [1/m].
        k_att: Attraction gain [1/s] (replaces ``psdapf.k_att`` in the QP, where forces
            are velocities).
        repulsion_weight: Individual weight :math:`\lambda` of :math:`F_{rep}` [-].
        velocity_repulsion_weight: Individual weight :math:`\lambda` of :math:`F_{rev}` [-].
        posture_cost: Weight of the posture regulariser [1/rad].
        posture_gain: Fraction of the posture error the regulariser asks to close per
            tick [-]; small, so the null space drifts back to the start posture over
            about half a second instead of jumping there.
        damping_cost: Weight of the joint damping regulariser, for a joint as fast as
            the mean URDF velocity limit [1/rad]; each joint's weight is scaled by the
            mean limit over its own, so slow joints (the torso lift) are damped more.
        smoothing_cost: Weight of the joint acceleration regulariser, the same for
            every joint (:class:`~qp_psdapf.qp.tasks.SmoothingTask`) [1/rad]; 0: none.
        ee_polytope: Normals approximating the Euclidean speed ball (``"26"`` or ``"14"``).
        solver: QP solver settings.
        arm_motion: The hand-motion model (:math:`P_{pre}`).
        human_frame: The person's left and up in the world.
        lost_face_radius: Radius of the predicted-hand sphere while the face is lost [m].
        hand_radius: Radius of the predicted-hand sphere otherwise, and of the hand's
            path capsule [m].
        tracker: The hand tracker (:class:`~qp_psdapf.human.tracking.HandTracker`: a
            Kalman filter on the measured positions, outliers gated, a reachable set
            growing at 2 m/s when the track is lost); ``None`` believes the
            observation's positions and velocities as given (and holds still on a
            stale or non-finite one).
        path_horizon: How far ahead the hand's path capsule reaches, at the tracked
            velocity [s]; 0: no path rows. 0.3 s: about the time the arm needs to
            clear a hand's way at full speed (0.17 m sideways at 1 m/s) plus the
            perception latency.
        path_min_speed: Below this tracked hand speed there is no path capsule [m/s];
            above the tracker's velocity noise for a still hand (about 0.07 m/s).
        path_acceleration: The capsule reaches as far as a hand speeding up at this
            rate goes over the horizon [m/s²]: at the start of a fast strike the hand
            accelerates at up to 11 m/s² and the tracker's velocity lags it.
        max_hand_age: Without a tracker: a hand measurement older than this is stale [s].
        extrapolate_hand: Without a tracker: move the measured hand (and forearm)
            forward to the tick's time by the tracked velocity times the
            measurement's age (the tracker always does).
        max_face_age: Without a new face frame for this long the face counts as lost [s].
        prediction_hold: How long a prediction stays in force after the head/gaze
            turn that made it [s]. The paper's direction :math:`P_t - P_{t-1}` exists
            only while the head moves, but the reach it announces follows the turn
            (people look, then reach): the last :math:`P_{pre}` is held, still in the
            world, for this long. 0 uses each prediction for its own tick only.
        goal_tolerance: Distance at which the goal counts as reached [m].
    """

    dt: float = 0.01
    method: Method = "qp_psdapf"
    psdapf: PsdapfConfig = dc_field(default_factory=PsdapfConfig)
    separation: ProtectiveSeparation = dc_field(default_factory=ProtectiveSeparation)
    damper_gain: float = 0.4
    max_separation_rows: int = 8
    environment_clearance: float = 0.02
    environment_rows: int = 4
    max_robot_point_speed: float = 1.0
    attraction_cost: float = 1.0
    k_att: float = 4.0
    repulsion_weight: float = 1.0
    velocity_repulsion_weight: float = 1.0
    posture_cost: float = 1e-2
    posture_gain: float = 0.02
    damping_cost: float = 0.1
    smoothing_cost: float = 0.5
    ee_polytope: Literal["26", "14"] = "26"
    solver: SolverSettings = dc_field(default_factory=SolverSettings)
    arm_motion: ArmMotionModel = dc_field(default_factory=ArmMotionModel)
    human_frame: HumanFrame = DEFAULT_HUMAN_FRAME
    lost_face_radius: float = 0.12
    hand_radius: float = 0.045
    tracker: TrackerConfig | None = dc_field(default_factory=TrackerConfig)
    path_horizon: float = 0.3
    path_min_speed: float = 0.25
    path_acceleration: float = 5.0
    max_hand_age: float = 0.25
    extrapolate_hand: bool = True
    max_face_age: float = 0.5
    prediction_hold: float = 1.0
    goal_tolerance: float = 0.005

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ConfigError(f"method must be one of {METHODS}, got {self.method!r}")
        positive = (
            "dt",
            "attraction_cost",
            "k_att",
            "lost_face_radius",
            "hand_radius",
            "max_hand_age",
            "max_face_age",
            "goal_tolerance",
        )
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"ControllerConfig.{name} must be > 0, got {value!r}")
        for name in (
            "repulsion_weight",
            "velocity_repulsion_weight",
            "posture_cost",
            "damping_cost",
            "smoothing_cost",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"ControllerConfig.{name} must be >= 0, got {value!r}")
        for name in ("path_horizon", "path_min_speed", "path_acceleration"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"ControllerConfig.{name} must be >= 0, got {value!r}")
        if not (math.isfinite(self.prediction_hold) and self.prediction_hold >= 0.0):
            raise ConfigError(
                f"ControllerConfig.prediction_hold must be >= 0, got {self.prediction_hold!r}"
            )
        if not 0.0 <= self.posture_gain <= 1.0:
            raise ConfigError(
                f"ControllerConfig.posture_gain must be in [0, 1], got {self.posture_gain!r}"
            )
        if not 0.0 < self.damper_gain <= 1.0:
            raise ConfigError(
                f"ControllerConfig.damper_gain must be in (0, 1], got {self.damper_gain!r}"
            )
        if self.max_separation_rows < 1:
            raise ConfigError("ControllerConfig.max_separation_rows must be >= 1")

    @property
    def uses_prediction(self) -> bool:
        """Whether the predicted hand shapes forces and constraints."""
        return self.method != "qp_no_prediction"

    @property
    def uses_psychology(self) -> bool:
        """Whether expression and attention scale speed and step."""
        return self.method != "qp_no_psych"


class TrackedPoint(NamedTuple):
    """A tracked point of the person.

    Attributes:
        t: Time of the measurement [s] (the controller's clock).
        position: World position [m], shape (3,).
        velocity: World velocity [m/s], shape (3,); ``None``: the controller
            differentiates successive positions.
    """

    t: float
    position: npt.ArrayLike
    velocity: npt.ArrayLike | None = None


class Observation(NamedTuple):
    """What the controller perceives at one tick.

    Attributes:
        t: Current time [s].
        q: Joint positions, ``model.nq`` values [rad, m].
        goal: Gripper goal position [m], shape (3,).
        hand: The tracked hand centre.
        elbow: The tracked elbow (the forearm runs from the hand to it), or ``None``.
        head: The tracked head centre, or ``None``.
        face: A new OpenFace frame, a ready face state, or ``None`` (no new frame
            this tick: the last one holds until it is ``max_face_age`` old).
    """

    t: float
    q: npt.ArrayLike
    goal: npt.ArrayLike
    hand: TrackedPoint
    elbow: TrackedPoint | None = None
    head: TrackedPoint | None = None
    face: OpenFaceFrame | FaceState | None = None


class TickTiming(NamedTuple):
    """Wall time of the parts of one tick [µs].

    Attributes:
        human_us: Observation checks, face state and hand tracking.
        kinematics_us: Human bodies into the model, prediction, forward kinematics.
        assembly_us: QP assembly (tasks, limits), distances included.
        solve_us: The QP solver.
        total_us: The whole tick, from the observation to the command.
        distances_us: Robot–human distances and their gradients (part of assembly).
    """

    human_us: float
    kinematics_us: float
    assembly_us: float
    solve_us: float
    total_us: float
    distances_us: float = 0.0


class Command(NamedTuple):
    r"""The controller's answer for one tick.

    Attributes:
        t: Time of the observation [s].
        dq: Joint displacement over the tick [rad, m].
        qdot: Joint velocity ``dq / dt`` [rad/s, m/s].
        q_target: Position targets ``q + dq`` [rad, m].
        velocity_scale: :math:`s`, scale of the joint velocity limits [-].
        speed: The P-SDAPF speed :math:`V` [m/s].
        step_size: The P-SDAPF step :math:`S` [m].
        ee_bound: The gripper's speed bound, :math:`\min(V, S/t_m)` [m/s].
        active_constraints: Names of the constraints tight at the solution.
        slack: Largest separation slack used [m] (0 when every bound holds).
        min_separation: Smallest robot–human surface distance among the rows [m]
            (``inf`` when no pair is near).
        predicted_hand: :math:`P_{pre}` [m], or ``None``.
        net_force: The P-SDAPF net force :math:`F_{att} + \lambda F_{rep} + \lambda F_{rev}`
            at the gripper [m/s].
        elastic: Whether this tick solved the elastic problem: the hand came in faster
            than the damper allows, so the psychological limits were lifted and the
            separation rows given slack (see :class:`~qp_psdapf.qp.solver.PsdapfQP`).
        face: The face state used.
        fallback: Why the QP answer was not used (``None`` when it was).
        status: The solver status.
        reached: Whether the gripper is within ``goal_tolerance`` of the goal.
        timing: Wall time of the tick's parts.
        hand_state: The hand tracker's state: ``"tracking"``, ``"lost"`` (the
            reachable set grows) or ``"none"`` (never seen: holding still).
        hand_uncertainty: Radius of the hand's reachable set beyond the usual [m].
    """

    t: float
    dq: FloatArray
    qdot: FloatArray
    q_target: FloatArray
    velocity_scale: float
    speed: float
    step_size: float
    ee_bound: float
    active_constraints: tuple[str, ...]
    slack: float
    min_separation: float
    predicted_hand: FloatArray | None
    net_force: FloatArray
    elastic: bool
    face: FaceState
    fallback: str | None
    status: str
    reached: bool
    timing: TickTiming
    hand_state: str = "tracking"
    hand_uncertainty: float = 0.0


_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)


def _finite(array: FloatArray) -> bool:
    """Whether every entry is finite (a list sum: cheaper than numpy on a few values)."""
    return math.isfinite(sum(array.tolist()))


def _vector(name: str, value: npt.ArrayLike, size: int) -> FloatArray:
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (size,):
        return value
    try:
        array = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as error:
        raise ObservationError(f"{name} must be {size} numbers, got {value!r}") from error
    if array.shape != (size,):
        raise ObservationError(f"{name} must have {size} values, got shape {np.shape(value)}")
    return array


class PsdapfController:
    """QP-P-SDAPF: the paper's planner recast as a differential-IK quadratic program.

    Args:
        model: MuJoCo model of the robot and the person, e.g.
            ``qp_psdapf.load_scene("table")``; the controller keeps its own copy.
        config: Parameters (defaults documented in :class:`ControllerConfig`).

    Example:
        >>> controller = PsdapfController(load_scene("table"))        # doctest: +SKIP
        >>> command = controller.step(observation)                      # doctest: +SKIP
        >>> data.ctrl[:8] = command.q_target                            # doctest: +SKIP
    """

    def __init__(self, model: mujoco.MjModel, config: ControllerConfig | None = None) -> None:
        self.config = cfg = config or ControllerConfig()
        self.model = copy.copy(model)  # ours to change (the predicted hand's radius)
        model = self.model
        for body in (HAND_BODY, PREDICTED_HAND_BODY):
            body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
            if body_id < 0 or model.body_mocapid[body_id] < 0:
                raise ConfigError(
                    f"model has no mocap body {body!r}; "
                    "scenes built by qp_psdapf.load_scene have it"
                )
        self._mocap = {
            name: int(model.body_mocapid[model.body(name).id])
            for name in (HAND_BODY, HEAD_BODY, PREDICTED_HAND_BODY, HAND_PATH_BODY)
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0
        }
        has_path = (
            HAND_PATH_BODY in self._mocap
            and mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, HAND_PATH_GEOM) >= 0
        )
        self._hand_body = model.body(HAND_BODY).id
        self._head_body = (
            model.body(HEAD_BODY).id
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, HEAD_BODY) >= 0
            else -1
        )
        self._site = model.site(GRIPPER_SITE).id

        self.configuration = mink.Configuration(model)
        self.estimator = HumanStateEstimator()
        self.tracker = HandTracker(cfg.tracker) if cfg.tracker is not None else None
        self.attraction = GoalAttractionTask(model, cost=cfg.attraction_cost, k_att=cfg.k_att)
        reference = cfg.attraction_cost**2
        self.repulsion = DistanceRepulsionTask(model, cfg.repulsion_weight, reference)
        self.velocity_repulsion = VelocityRepulsionTask(
            model, cfg.velocity_repulsion_weight, reference
        )
        self.posture = (
            mink.PostureTask(model, cost=cfg.posture_cost, gain=cfg.posture_gain)
            if cfg.posture_cost > 0
            else None
        )
        # Damping per joint in proportion to how slow the joint is, so the QP does not
        # lean on the slow torso lift (0.07 m/s) as hard as on the arm (2-4.6 rad/s).
        speed_limits = ScaledVelocityLimit(model).velocity
        self.damping = (
            mink.DampingTask(
                model, cost=cfg.damping_cost * float(speed_limits.mean()) / speed_limits
            )
            if cfg.damping_cost > 0
            else None
        )
        self.smoothing = (
            SmoothingTask(model, cfg.smoothing_cost) if cfg.smoothing_cost > 0 else None
        )
        tasks: list[BaseTask] = [self.attraction, self.repulsion, self.velocity_repulsion]
        tasks += [t for t in (self.posture, self.damping, self.smoothing) if t is not None]
        self.tasks = tasks

        self.configuration_limit = mink.ConfigurationLimit(model)
        self.velocity_limit = ScaledVelocityLimit(model)
        self.ee_limit = EndEffectorMotionLimit(model, directions=cfg.ee_polytope)
        self.separation_limit = HandSeparationLimit(
            model,
            separation=cfg.separation,
            gain=cfg.damper_gain,
            max_rows=cfg.max_separation_rows,
            max_robot_speed=cfg.max_robot_point_speed,
            environment=environment_geoms(model) if cfg.environment_rows > 0 else (),
            environment_clearance=cfg.environment_clearance,
            environment_rows=cfg.environment_rows,
            hand_path=HAND_PATH_GEOM if has_path else None,
        )
        self._path_body = self.separation_limit.path_body
        self.qp = PsdapfQP(
            model,
            tasks,
            self.configuration_limit,
            self.velocity_limit,
            ee_limit=self.ee_limit,
            separation_limit=self.separation_limit,
            settings=cfg.solver,
        )
        self._predicted_radius = -1.0
        self._dof_names = [
            f"joint:{model.joint(int(model.dof_jntid[i])).name}" for i in range(model.nv)
        ]
        self._geom_names = [
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
            for g in range(model.ngeom)
        ]
        self.fallbacks = 0
        self.ticks = 0
        self.reset()

    # -- state ---------------------------------------------------------------------

    def reset(self, q: npt.ArrayLike | None = None) -> None:
        """Forget the past: nominal speed and maximum step, no hand or face history."""
        f = self.config.psdapf
        self._speed = f.speed
        self._step = f.step_max
        self._t_prev: float | None = None
        self._hand_prev: tuple[float, FloatArray] | None = None
        self._hand_velocity = np.zeros(3)
        self._x_prev: FloatArray | None = None
        self._held_prediction: tuple[float, FloatArray, FloatArray] | None = None
        self._face = FaceState(
            t=-math.inf, valid=False, e_x=1, attention=1, lost_reason="no face yet"
        )
        self.estimator.reset()
        if self.tracker is not None:
            self.tracker.reset()
        self._hand_uncertainty = 0.0
        self._path_uncertainty = 0.0
        self._hand_heading = np.zeros(3)
        self._hand_lost_for = 0.0
        self._hand_state = "none"
        self._forearm_quat: FloatArray | None = None
        if self.smoothing is not None:
            self.smoothing.set_previous(None)
        self.fallbacks = 0
        self.ticks = 0
        if q is not None:
            qv = _vector("q", q, self.model.nq)
            self.configuration.update(qv)
            if self.posture is not None:
                self.posture.set_target(qv)
            self._x_prev = self.configuration.data.site_xpos[self._site].copy()

    @property
    def face(self) -> FaceState:
        """The face state used at the last tick."""
        return self._face

    # -- the tick ----------------------------------------------------------------------

    def step(self, observation: Observation) -> Command:
        """Compute the command for one tick.

        Raises:
            ObservationError: For a malformed observation (shapes, non-finite joints
                or goal, time not after the previous tick's).
        """
        t0 = time.perf_counter()
        cfg = self.config
        dt = cfg.dt
        obs_t = float(observation.t)
        if not math.isfinite(obs_t):
            raise ObservationError(f"observation time must be finite, got {observation.t!r}")
        if self._t_prev is not None and not obs_t > self._t_prev:
            raise ObservationError(
                f"observation time {obs_t:.6f} s is not after "
                f"the previous tick's {self._t_prev:.6f} s"
            )
        q = _vector("q", observation.q, self.model.nq)
        goal = _vector("goal", observation.goal, 3)
        if not (_finite(q) and _finite(goal)):
            raise ObservationError("q and goal must be finite")
        self._t_prev = obs_t

        # 1. The person.
        face = self._face_state(observation.face, obs_t)
        hand_problem = self._update_hand(observation.hand, obs_t)
        t1 = time.perf_counter()

        # 2. Psychological limits.
        self._advance_speed_and_step(face, dt)
        f = cfg.psdapf
        ee_bound = min(self._speed, self._step / f.t_m)
        velocity_scale = min(1.0, ee_bound / f.speed)

        # 3. Human bodies into our copy of the data, then kinematics.
        data = self.configuration.data
        mocap = self._mocap
        if self.tracker is not None:
            hand, age = self._tracked_hand(obs_t)
        elif self._hand_prev is None:
            hand, age = _PARKED, 0.0
        else:
            age = obs_t - self._hand_prev[0] if cfg.extrapolate_hand else 0.0
            hand = self._hand_prev[1]
            if age > 0.0:
                hand = hand + self._hand_velocity * age
        data.mocap_pos[mocap[HAND_BODY]] = hand
        if observation.elbow is not None:
            elbow = _vector("elbow.position", observation.elbow.position, 3)
            if _finite(elbow) and self._hand_state != "lost":
                if age > 0.0:  # the forearm moves with the hand
                    elbow = elbow + self._hand_velocity * age
                self._forearm_quat = _x_axis_to(elbow - hand)
        if self._forearm_quat is not None:
            data.mocap_quat[mocap[HAND_BODY]] = self._forearm_quat
        self._place_hand_path(hand)
        head_velocity = _ZERO3
        if observation.head is not None and HEAD_BODY in mocap:
            head = _vector("head.position", observation.head.position, 3)
            if _finite(head):
                data.mocap_pos[mocap[HEAD_BODY]] = head
            if observation.head.velocity is not None:
                hv = _vector("head.velocity", observation.head.velocity, 3)
                if _finite(hv):
                    head_velocity = hv
        known = self._hand_prev is not None if self.tracker is None else self._hand_state != "none"
        predicted = self._predict(face, hand, obs_t) if known else None
        data.mocap_pos[mocap[PREDICTED_HAND_BODY]] = _PARKED if predicted is None else predicted[0]
        radius = cfg.hand_radius if face.valid else cfg.lost_face_radius
        if radius != self._predicted_radius:
            self.separation_limit.set_predicted_radius(radius)
            self._predicted_radius = radius
        self.configuration.update(q)
        x = data.site_xpos[self._site].copy()
        v_ee = _ZERO3 if self._x_prev is None else (x - self._x_prev) * (1.0 / dt)
        self._x_prev = x
        t2 = time.perf_counter()

        # 4. Forces -> task parameters; limits.
        f_rep, f_rev = self._repulsion(x, v_ee, goal, hand, predicted)
        f_att = eq.attractive_force(x, goal, cfg.k_att)
        f_net = (
            f_att + cfg.repulsion_weight * f_rep + cfg.velocity_repulsion_weight * f_rev
        ).tolist()
        net = math.sqrt(f_net[0] * f_net[0] + f_net[1] * f_net[1] + f_net[2] * f_net[2])
        sigma = 1.0 if net <= ee_bound else ee_bound / net
        self.attraction.goal = goal  # validated above
        self.attraction.set_scale(sigma, dt)
        self.repulsion.set_force(f_rep, sigma, dt)
        self.velocity_repulsion.set_force(f_rev, sigma, dt)
        if self.posture is not None and self.posture.target_q is None:
            self.posture.set_target(q)
        self.velocity_limit.scale = max(velocity_scale, 1e-6)
        self.ee_limit.speed, self.ee_limit.step_rate = ee_bound, self._step / f.t_m
        limit = self.separation_limit
        limit.set_body_velocity_by_id(self._hand_body, self._hand_velocity)
        limit.set_body_uncertainty(self._hand_body, self._hand_uncertainty)
        if self._path_body >= 0:
            limit.set_body_velocity_by_id(self._path_body, self._hand_velocity)
            limit.set_body_uncertainty(self._path_body, self._path_uncertainty)
        if self._head_body >= 0:
            self.separation_limit.set_body_velocity_by_id(self._head_body, head_velocity)

        # 5. Solve, or fall back.
        result = self.qp.solve(self.configuration, dt)
        fallback = hand_problem
        if hand_problem is not None:
            dq = np.zeros(self.model.nv)
            status = result.status
        elif result.dq is None:
            dq, fallback = self._retreat(dt), f"solver: {result.status}"
            status = result.status
        else:
            dq, status = result.dq, result.status
        if fallback is not None:
            self.fallbacks += 1
        if self.smoothing is not None:
            self.smoothing.set_previous(dq)
        self.ticks += 1
        t3 = time.perf_counter()

        min_sep = self.separation_limit.min_measured_distance()
        timing = TickTiming(
            (t1 - t0) * 1e6,
            (t2 - t1) * 1e6,
            result.assembly_us,
            result.solve_us,
            (t3 - t0) * 1e6,
            result.distances_us,
        )
        slack = float(result.slack.max()) if result.slack.size else 0.0
        reached = math.sqrt(float((x - goal) @ (x - goal))) <= cfg.goal_tolerance
        return Command(
            t=obs_t,
            dq=dq,
            qdot=dq / dt,
            q_target=q + dq,
            velocity_scale=velocity_scale,
            speed=self._speed,
            step_size=self._step,
            ee_bound=ee_bound,
            active_constraints=self._active(dq, result.slack, dt) if fallback is None else (),
            slack=slack,
            min_separation=min_sep,
            predicted_hand=None if predicted is None else predicted[0],
            net_force=np.array(f_net),
            elastic=self.qp.elastic,
            face=face,
            fallback=fallback,
            status=status,
            reached=reached,
            timing=timing,
            hand_state=self._hand_state,
            hand_uncertainty=self._hand_uncertainty,
        )

    # -- pieces of the tick --------------------------------------------------------

    def _face_state(self, face: OpenFaceFrame | FaceState | None, now: float) -> FaceState:
        if isinstance(face, FaceState):
            state = face
        elif face is not None:
            state = self.estimator.update(face, now=now)
        else:
            state = self._face
        if state.valid and now - state.t > self.config.max_face_age:
            state = FaceState(
                t=state.t,
                valid=False,
                expression=state.expression,
                e_x=1,
                expression_confidence=0.0,
                attention=1,
                lost_reason=f"no face frame for {now - state.t:.2f} s",
            )
        self._face = state
        return state

    def _update_hand(self, hand: TrackedPoint, now: float) -> str | None:
        """Take the hand measurement; return why the arm must hold still, or ``None``.

        With the tracker, a non-finite, stale or out-of-order measurement is only
        not believed (the track coasts, then its reachable set grows); the arm holds
        still only while no hand was ever seen.
        """
        position = _vector("hand.position", hand.position, 3)
        t = float(hand.t)
        if self.tracker is not None:
            if t <= now + 1e-9:  # a measurement from the future is not believed either
                self.tracker.update(t, position, now)
            if not self.tracker.started:
                self._hand_state = "none"
                return "no hand measurement yet: holding still"
            return None
        if not (_finite(position) and math.isfinite(t)):
            return "hand measurement is not finite: holding still"
        if now - t > self.config.max_hand_age:
            return f"hand measurement is {now - t:.3f} s old: holding still"
        previous = self._hand_prev
        if previous is not None and t < previous[0]:
            return "hand measurement is older than the previous one: holding still"
        if hand.velocity is not None:
            velocity = _vector("hand.velocity", hand.velocity, 3)
            if _finite(velocity):
                self._hand_velocity = velocity
        elif previous is not None and t > previous[0]:
            self._hand_velocity = (position - previous[1]) * (1.0 / (t - previous[0]))
        self._hand_prev = (t, position.copy())
        return None

    def _tracked_hand(self, now: float) -> tuple[FloatArray, float]:
        """The tracker's hand at ``now``: ``(position, age)``; sets velocity and uncertainty."""
        assert self.tracker is not None
        estimate = self.tracker.estimate(now)
        self._hand_state = estimate.state
        if estimate.state == "none":
            self._hand_velocity = np.zeros(3)
            self._hand_uncertainty = 0.0
            return _PARKED, 0.0
        # A camera noisier than the separation's Z_d allows for (three sigma): the
        # rest goes on the uncertainty.
        noisy = max(3.0 * estimate.noise - self.config.separation.human_uncertainty, 0.0)
        self._hand_velocity = estimate.velocity
        self._hand_uncertainty = estimate.radius + noisy
        self._hand_heading = estimate.heading
        self._hand_lost_for = estimate.lost_for
        self._path_uncertainty = (
            estimate.radius - self.tracker.config.max_speed * estimate.lost_for + noisy
        )
        if estimate.state == "tracking":
            # A perception later than usual lengthens the reaction time of the bound.
            late = self.tracker.delay(now) - self.tracker.config.nominal_age
            self.separation_limit.set_extra_delay(
                min(max(late, 0.0), 0.5), self.tracker.config.max_acceleration
            )
        return estimate.position, 0.0

    def _place_hand_path(self, hand: FloatArray) -> None:
        """The hand's path capsule, ``path_horizon`` ahead at the tracked velocity, or parked."""
        if self._path_body < 0:
            return
        cfg = self.config
        data = self.configuration.data
        mocap = self._mocap[HAND_PATH_BODY]
        # While lost, the way the hand was going: the path reaches on from where it was
        # last seen, as far as the fastest hand could have gone since (plus the horizon).
        lost = self._hand_state == "lost"
        v = self._hand_heading if lost else self._hand_velocity
        speed = math.sqrt(float(v @ v))
        if cfg.path_horizon <= 0.0 or self._hand_state == "none" or speed < cfg.path_min_speed:
            data.mocap_pos[mocap] = _PARKED
            return
        if lost and self.tracker is not None:
            v = v * (self.tracker.config.max_speed / speed)
        horizon = cfg.path_horizon + self._hand_lost_for
        # A hand on its way may still be speeding up (and the tracker lags it): the
        # path reaches on as far as an acceleration of path_acceleration takes it.
        reach = speed * horizon + 0.5 * cfg.path_acceleration * horizon * horizon
        if lost and self.tracker is not None:
            reach = self.tracker.config.max_speed * horizon
        end = hand + v * (reach / speed)
        self.separation_limit.set_hand_path(hand, end, cfg.hand_radius)
        centre, quat = capsule_pose(hand, end)
        data.mocap_pos[mocap] = centre
        data.mocap_quat[mocap] = quat

    def _advance_speed_and_step(self, face: FaceState, dt: float) -> None:
        f = self.config.psdapf
        if not self.config.uses_psychology:
            self._speed, self._step = f.speed, f.step_max
            return
        if not face.valid:  # cautious mode: slowest at once
            self._speed, self._step = f.speed_min, f.step_min
            return
        a_h = face.a_h if math.isfinite(face.a_h) else math.pi / 2.0
        self._speed = float(
            eq.psdapf_speed(
                self._speed,
                f.v_max * dt,
                a_h,
                face.e_x,
                f.v_b * dt,
                face.attention,
                speed_min=f.speed_min,
                speed_max=f.speed,
                v_up=f.v_up * dt,
            )
        )
        self._step = float(
            eq.psdapf_step_size(
                self._step,
                face.abnormal,
                f.step_min,
                f.step_max,
                f.step_decrement * dt,
                f.step_increment * dt,
            )
        )

    def _predict(
        self, face: FaceState, hand: FloatArray, now: float
    ) -> tuple[FloatArray, FloatArray] | None:
        """:math:`(P_{pre}, V_{pre})` for this tick, or ``None``.

        Fresh from a turn, held (``prediction_hold``), or the current hand widened
        when the face is lost.
        """
        cfg = self.config
        if not cfg.uses_prediction:
            return None
        if not face.valid:
            return hand.copy(), self._hand_velocity.copy()
        state = None
        if face.attention or not cfg.arm_motion.require_attention:
            state = cfg.arm_motion.predict(
                HandState(t=face.t, position=hand, velocity=self._hand_velocity),
                face,
                cfg.human_frame,
            )
        if state is not None and state.predicted_position is not None:
            p_pre = np.asarray(state.predicted_position)
            v_pre = np.asarray(state.predicted_velocity)
            self._held_prediction = (now, p_pre, v_pre)
            return p_pre, v_pre
        held = self._held_prediction
        if held is not None and now - held[0] <= cfg.prediction_hold:
            return held[1], held[2]
        self._held_prediction = None
        return None

    def _repulsion(
        self,
        x: FloatArray,
        v_ee: FloatArray,
        goal: FloatArray,
        hand: FloatArray,
        predicted: tuple[FloatArray, FloatArray] | None,
    ) -> tuple[FloatArray, FloatArray]:
        """:math:`F_{rep}` and :math:`F_{rev}` summed over the obstacle points."""
        f = self.config.psdapf
        points = [(hand, self._hand_velocity)]
        if predicted is not None:
            points.append(predicted)
        # Both fields vanish beyond their influence radii: skip far obstacles cheaply.
        f_rep, f_rev = _ZERO3, _ZERO3
        for x_o, v_o in points:
            p = _distance(x, x_o)
            if p < f.p0:
                f_rep = f_rep + eq.repulsive_force(x, goal, x_o, f.k_rep, f.p0, f.n)
            if p < f.p_max:
                f_rev = f_rev + eq.velocity_repulsive_force_safe(
                    x, v_ee, x_o, v_o, f.k_ro, f.p_min, f.p_max, f.gamma
                )
        return f_rep, f_rev

    def _retreat(self, dt: float) -> FloatArray:
        """Move the robot's witness points away from the person, within the box; else stop."""
        limit = self.separation_limit
        nv = self.model.nv
        if limit.n_active == 0:
            return np.zeros(nv)
        weights = np.array([1.0 / max(r.distance, 1e-3) for r in limit.rows])
        direction = -(weights @ limit.G[: limit.n_active])
        lo, hi = self.qp.lower[:nv], self.qp.upper[:nv]
        if not np.all(np.isfinite(direction)) or not np.any(direction):
            return np.zeros(nv)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratios = np.where(
                direction > 0, hi / direction, np.where(direction < 0, lo / direction, np.inf)
            )
        scale = float(np.min(ratios))
        if not (math.isfinite(scale) and scale > 0.0):
            return np.zeros(nv)
        return np.asarray(direction * scale)

    def _active(self, dq: FloatArray, slack: FloatArray, dt: float) -> tuple[str, ...]:
        """Names of the constraints active at the solution.

        From OSQP's multipliers when available (non-zero = active), else from the
        primal: rows within 1e-6 of their bound.
        """
        qp = self.qp
        nv, n_ee = self.model.nv, qp.n_ee
        limit = self.separation_limit
        count = limit.n_active
        dual = qp.last_dual
        if dual is not None:
            active = np.flatnonzero(np.abs(dual) > 1e-9).tolist()
        else:
            tol = 1e-6
            rows = (
                np.concatenate([dq >= qp.upper[:nv] - tol, dq <= qp.lower[:nv] + tol])
                .reshape(2, nv)
                .any(axis=0)
            )
            active = np.flatnonzero(rows).tolist()
            if n_ee and not qp.elastic:
                ee = qp.A[nv : nv + n_ee, :nv] @ dq >= self.ee_limit.bound(dt) - tol
                active += (nv + np.flatnonzero(ee)).tolist()
            if count:
                tight = limit.G[:count] @ dq - slack[:count] >= limit.h[:count] - tol
                active += (nv + n_ee + np.flatnonzero(tight)).tolist()
        if not active:
            return ()
        names: list[str] = []
        ee_named = False
        for row in active:
            if row < nv:
                names.append(self._dof_names[row])
            elif row < nv + n_ee:
                if not ee_named:
                    names.append(self.ee_limit.binding)
                    ee_named = True
            else:
                i = row - nv - n_ee
                for limit in qp.separation_limits:
                    if i < limit.n_rows:
                        pair = limit.row_geoms(i)
                        if pair is not None:
                            robot, other = self._geom_names[pair[0]], self._geom_names[pair[1]]
                            names.append(f"separation:{robot}/{other}")
                        break
                    i -= limit.n_rows
        return tuple(names)


def _distance(a: FloatArray, b: FloatArray) -> float:
    """Euclidean distance of two 3-vectors, in plain floats (cheaper than numpy here)."""
    dx, dy, dz = float(a[0] - b[0]), float(a[1] - b[1]), float(a[2] - b[2])
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def _x_axis_to(direction: FloatArray) -> FloatArray:
    """Quaternion (w, x, y, z) turning the local +x axis onto ``direction``."""
    dx, dy, dz = float(direction[0]), float(direction[1]), float(direction[2])
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm < 1e-9:
        return np.array([1.0, 0.0, 0.0, 0.0])
    c = dx / norm
    if c < -1.0 + 1e-9:  # opposite: half a turn about z
        return np.array([0.0, 0.0, 0.0, 1.0])
    # axis = x × d = (0, -dz, dy) / norm; q = (1 + c, axis) normalised
    w, y, z = 1.0 + c, -dz / norm, dy / norm
    n = math.sqrt(w * w + y * y + z * z)
    return np.array([w / n, 0.0, y / n, z / n])
