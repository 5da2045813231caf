"""The controller's parameters, with units: :class:`ControllerConfig`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import Literal

from ..core.exceptions import ConfigError
from ..core.vectors import check_count
from ..human import DEFAULT_HUMAN_FRAME, ArmMotionModel, HumanFrame
from ..human.tracking import TrackerConfig
from ..planners import PsdapfConfig
from .separation import ProtectiveSeparation
from .solver_settings import SolverSettings

#: The most rows a block of pairs may keep each tick.
MAX_ROWS = 1024

Method = Literal["qp_psdapf", "qp_no_prediction", "qp_no_psych"]
METHODS: tuple[str, ...] = ("qp_psdapf", "qp_no_prediction", "qp_no_psych")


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
            As many again when ``Observation.others`` has parts: with 8 for two
            hands, the first hand, its forearm and path took them all, and the arm
            escaping them was driven into the second.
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
            growing at 2 m/s when the track is lost); the head and the elbow each get
            a tracker of their own with the same parameters. ``None`` believes the
            observation's positions and velocities as given (a velocity not given or
            not finite: the positions'), and holds still on a stale or non-finite hand.
        path_horizon: How far ahead the hand's path capsule reaches, at the tracked
            velocity [s]; 0: no path rows. 0.3 s: about the time the arm needs to
            clear a hand's way at full speed (0.17 m sideways at 1 m/s) plus the
            perception latency.
        path_min_speed: Below this tracked hand speed there is no path capsule [m/s];
            a resting hand is tracked faster in about 5 % of the ticks at 3 mm noise
            (the arm then steps aside from a path that is not there), but a hand
            starting from rest beside the arm is tracked at half its speed or less,
            and 0.25 m/s drew its path too late (docs/qp_controller.md).
        path_acceleration: The capsule reaches as far as a hand speeding up at this
            rate goes over the horizon [m/s²]: at the start of a fast strike the hand
            accelerates at up to 11 m/s² and the tracker's velocity lags it.
        unseen_head_room: How far from the scene's head a head never measured may be
            [m]: until its first measurement, the head's rows keep the arm from that
            whole set (unknown means dangerous), not from the scene's head alone. 0.3 m:
            a person at the table leaning in or turning; a head once measured is
            tracked, and while its track is lost its set grows at the largest speed.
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
        psych: How the psychological limits depend on where the person is.
            ``"distance"`` (the default): the P-SDAPF reduction of speed and step
            applies in full while the gripper is within ``comfort_near`` of the
            person and fades (smoothstep) to none at ``comfort_far``
            (:mod:`qp_psdapf.qp.psychological_limits`); ``"paper"``: in full
            wherever the arm is, the paper's literal rule.
        comfort_near: Within this distance of the person (the gripper to the
            surface of their nearest measured part) the reduction applies in full
            [m]. 0.2 m, chosen from 100-episode Monte Carlo runs (``docs/results.md``):
            at 0.5 m (the radius of the ``near_abnormal`` metrics) the arm still
            reaches both goals in only 65 % of the episodes, at 0.3 m in 80 %, at
            0.2 m in 96 %.
        comfort_far: Beyond this distance there is no reduction [m]; 0.35 m.
        carry_on: Whether the person's rows count the robot's share for the speed a
            robot point is measured to close at past its command (``Observation.qdot``,
            else the joints' change since the last tick): the servos' lag, an escape's
            momentum. ``False`` is an ablation: a 0.1 m/s strike then went to 4.5 cm.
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
    path_min_speed: float = 0.15
    path_acceleration: float = 5.0
    unseen_head_room: float = 0.3
    max_hand_age: float = 0.25
    extrapolate_hand: bool = True
    max_face_age: float = 0.5
    prediction_hold: float = 1.0
    goal_tolerance: float = 0.005
    psych: Literal["distance", "paper"] = "distance"
    comfort_near: float = 0.2
    comfort_far: float = 0.35
    carry_on: bool = True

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
        for name in ("path_horizon", "path_min_speed", "path_acceleration", "unseen_head_room"):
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
        self._check_rows()
        self._check_psych()

    def _check_rows(self) -> None:
        # A NaN here silently dropped the table's rows; a huge count fails to allocate.
        for name, low in (("max_separation_rows", 1), ("environment_rows", 0)):
            check_count(f"ControllerConfig.{name}", getattr(self, name), low, MAX_ROWS)

    def _check_psych(self) -> None:
        if self.psych not in ("distance", "paper"):
            raise ConfigError(
                f"ControllerConfig.psych must be 'distance' or 'paper', got {self.psych!r}"
            )
        if not (0.0 <= self.comfort_near < self.comfort_far < math.inf):
            raise ConfigError(
                "ControllerConfig needs 0 <= comfort_near < comfort_far (finite), got "
                f"{self.comfort_near!r}, {self.comfort_far!r}"
            )

    @property
    def uses_prediction(self) -> bool:
        """Whether the predicted hand shapes forces and constraints."""
        return self.method != "qp_no_prediction"

    @property
    def uses_psychology(self) -> bool:
        """Whether expression and attention scale speed and step."""
        return self.method != "qp_no_psych"


__all__ = ["MAX_ROWS", "METHODS", "ControllerConfig", "Method"]
