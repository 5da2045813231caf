"""The closed loop: MuJoCo steps the scene, a method controls TIAGo on what it perceives.

Each control tick (``control_dt``, 100 Hz by default, like TIAGo's arm
controllers):

1. the person (:class:`~qp_psdapf.sim.person.Person`) is sampled at ``t`` and the
   mocap bodies ``human_hand`` and ``human_head`` are moved there;
2. the robot perceives the person through :class:`Perception`: hand, elbow and
   head positions measured by a camera at ``camera_rate`` with ``latency`` and
   Gaussian ``position_noise``, velocities low-pass filtered from successive
   measurements, and the face frames the face source delivered since the last
   tick (latest one passed on);
3. the method computes position targets from that observation; MuJoCo's position
   servos track them for the ``control_dt / timestep`` physics steps of the tick;
4. everything is logged (:class:`~qp_psdapf.sim.log.EpisodeLog`), including the
   *true* separation between every robot collision geom and every human geom.

Runs are deterministic for a given seed: the person, the face stream and the
perception noise draw from generators seeded from it, identically for every
method.
"""

from __future__ import annotations

import gc
import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from ..core.names import GRIPPER_SITE, HAND_BODY, HEAD_BODY, PREDICTED_HAND_BODY, SECOND_HAND_BODY
from ..core.rotations import x_axis_quaternion
from ..human import OpenFaceFrame
from ..human.bodies import HumanBodies
from ..qp import Observation, TrackedPoint
from ..qp.separation import ProtectiveSeparation
from ..robot.servo import ServoReference
from ..safety.meter import SEPARATION_CAP, SeparationMeter
from .config import DROPOUT_DELAY, RANDOM_FAULTS, SimConfig, random_faults
from .log import EpisodeLog
from .methods import FACE_METHODS, Method
from .perception import Measurement, Perception
from .person import PersonSample
from .recorder import EpisodeRecorder

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class EpisodeSpec:
    """Everything an episode needs besides the method (built by a scenario).

    Attributes:
        scenario: Scenario name.
        seed: Random seed.
        person: The person (``sample(t) -> PersonSample``).
        face: The face source (``frames(t_from, t_to)``).
        goals: Successive gripper goals [m], each (3,).
        duration: Episode length [s].
        q0: Initial joint positions [m, rad], (8,).
        goal_tolerance: Distance at which a goal counts as reached and the next one
            becomes current [m].
        hold: Time the gripper stays at each intermediate goal before the next [s].
        attach: Optional callback ``(t, data, goal_index, reached) -> None`` moving
            scenery (a grasped object following the gripper, a cup in the hand).
        meta: Extra metadata recorded in the log.
        hazard_start: When the scenario's hazard begins (a strike's onset) [s]; a
            perception dropout with no start of its own begins here.
    """

    scenario: str
    seed: int
    person: object
    face: object
    goals: tuple[FloatArray, ...]
    duration: float
    q0: FloatArray
    goal_tolerance: float = 0.01
    hold: float = 0.3
    attach: Callable[..., None] | None = None
    meta: dict[str, object] | None = None
    hazard_start: float | None = None


def run_episode(
    model: mujoco.MjModel,
    spec: EpisodeSpec,
    method: Method,
    config: SimConfig | None = None,
    separation: ProtectiveSeparation | None = None,
) -> EpisodeLog:
    """Run one method through one episode and log it.

    Args:
        model: The scene (``load_scene("table")``).
        spec: The episode (person, face source, goals, duration).
        method: The method under test (reset here).
        config: Simulation settings.
        separation: ISO/TS 15066 parameters of the logged protective distance and
            ``d_min``; default the method's own (:attr:`Method.separation`), so the
            controller, the log, the metrics and the figures share one ``d_min``.

    Returns:
        The episode log.
    """
    cfg = config or SimConfig()
    sep = separation or method.separation
    data = mujoco.MjData(model)
    q0 = np.asarray(spec.q0, dtype=float)
    data.qpos[:8] = q0
    data.ctrl[:8] = q0
    mujoco.mj_forward(model, data)
    method.reset(q0)
    servo = ServoReference(model, cfg.max_reference_lag)
    servo.reset(q0)
    perception = Perception(
        spec.person,
        cfg,
        np.random.default_rng([spec.seed, 1]),
        fault_rng=np.random.default_rng([spec.seed, 3]),
        dropout_start=0.0 if spec.hazard_start is None else spec.hazard_start + DROPOUT_DELAY,
        human_uncertainty=sep.human_uncertainty,
    )
    meter = SeparationMeter(model)
    bodies = _PersonBodies(model)
    site = model.site(GRIPPER_SITE).id
    reads_face = method.name in FACE_METHODS
    log = EpisodeRecorder(round(spec.duration / cfg.control_dt))
    phases = _GoalPhases(spec)
    face_t = -math.inf
    ee_speed = _Speed(cfg.control_dt)
    hand_speed = _Speed(cfg.control_dt)

    # What the episode set up stays out of the cyclic collector while it runs, so a
    # full collection cannot land in the loop; released after. (No collection first:
    # in a long-lived worker it costs tens of ms an episode.)
    gc.freeze()
    try:
        for k in range(log.n):
            t = k * cfg.control_dt
            truth: PersonSample = spec.person.sample(t)  # type: ignore[attr-defined]
            bodies.place(data, truth)
            ee = data.site_xpos[site].copy()
            goal = phases.update(t, ee)
            if spec.attach is not None:
                spec.attach(t, data, phases.index, phases.reached)
            measurement = perception.observe(t, ee)
            frames = spec.face.frames(face_t, t) if reads_face else []  # type: ignore[attr-defined]
            face_t = t
            observation = _observation(
                t, data, goal, measurement, frames[-1] if frames else None, perception.others(t)
            )
            output = method.step(observation)
            bodies.show_prediction(data, output.predicted_hand)
            # True separation and the protective distance at this tick.
            closest = meter.closest(data.qpos, data.mocap_pos, data.mocap_quat, data.qvel)
            ee_now = ee_speed.update(ee)
            protective = sep.distance(hand_speed.update(truth.hand), ee_now)
            log.record(
                t, data, servo.value, ee, goal, truth, measurement, closest, protective, output
            )
            # The servos track an integrated reference (qp_psdapf.servo).
            dq = np.asarray(output.q_target, dtype=float) - observation.q
            servo.advance(dq, data.qpos[:8])
            servo.step(data, cfg.control_dt, cfg.physics)
    finally:
        gc.unfreeze()
    return log.finish(_meta(spec, method, cfg, sep, phases, perception, bodies.hands, data))


def _norm(v: FloatArray) -> float:
    """Euclidean norm of a 3-vector (plain floats: cheaper than numpy's)."""
    x, y, z = v.tolist()
    return math.sqrt(x * x + y * y + z * z)


class _GoalPhases:
    """The gripper's successive goals: the next becomes current once this one is reached and held.

    Args:
        spec: The episode (its goals [m], ``goal_tolerance`` [m] and ``hold`` [s]).
    """

    def __init__(self, spec: EpisodeSpec) -> None:
        self.goals = [np.asarray(g, dtype=float) for g in spec.goals]
        self.tolerance = spec.goal_tolerance
        self.hold = spec.hold
        self.index = 0
        self.reached_at: float | None = None

    @property
    def reached(self) -> bool:
        """Whether the gripper is at the current goal (held there since ``reached_at``)."""
        return self.reached_at is not None

    def update(self, t: float, ee: FloatArray) -> FloatArray:
        """The goal at ``t`` [s] for the gripper at ``ee`` [m]: moves on once held long enough."""
        goal = self.goals[self.index]
        last = self.index + 1 >= len(self.goals)
        if _norm(ee - goal) <= self.tolerance:
            if self.reached_at is None:
                self.reached_at = t
            if not last and t - self.reached_at >= self.hold:
                self.index += 1
                goal = self.goals[self.index]
                self.reached_at = None
        elif not last:
            self.reached_at = None
        return goal


class _Speed:
    """A point's speed by finite differences over the control period (0 at the first tick).

    Args:
        dt: Control period [s].
    """

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.previous: list[float] | None = None

    def update(self, position: FloatArray) -> float:
        """The speed [m/s] from the previous ``position`` [m] to this one."""
        now = position.tolist()
        previous, self.previous = self.previous, now
        if previous is None:
            return 0.0
        dx, dy, dz = now[0] - previous[0], now[1] - previous[1], now[2] - previous[2]
        return math.sqrt(dx * dx + dy * dy + dz * dz) / self.dt


class _PersonBodies:
    """The mocap bodies the closed loop moves: the person's and the predicted hand.

    Args:
        model: The scene (a second hand is optional).

    Attributes:
        hands: How many hands the episode has shown so far (1 or 2).
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.hand = int(model.body_mocapid[model.body(HAND_BODY).id])
        self.head = int(model.body_mocapid[model.body(HEAD_BODY).id])
        self.ghost = int(model.body_mocapid[model.body(PREDICTED_HAND_BODY).id])
        second = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, SECOND_HAND_BODY)
        self.second = int(model.body_mocapid[second]) if second >= 0 else -1
        self.hands = 1

    def place(self, data: mujoco.MjData, truth: PersonSample) -> None:
        """Move the person's bodies to their true state (the forearm along hand to elbow)."""
        data.mocap_pos[self.hand] = truth.hand
        data.mocap_quat[self.hand] = x_axis_quaternion(truth.elbow - truth.hand)
        data.mocap_pos[self.head] = truth.head
        data.mocap_quat[self.head] = truth.head_quat
        if truth.second_hand is not None and self.second >= 0:
            data.mocap_pos[self.second] = truth.second_hand
            self.hands = 2

    def show_prediction(self, data: mujoco.MjData, predicted: FloatArray | None) -> None:
        """Draw the predicted hand [m], or park it out of sight (none)."""
        data.mocap_pos[self.ghost] = predicted if predicted is not None else (0.0, 0.0, -100.0)


def _observation(
    t: float,
    data: mujoco.MjData,
    goal: FloatArray,
    measurement: Measurement,
    face: OpenFaceFrame | None,
    others: HumanBodies | None,
) -> Observation:
    """What the method sees at ``t`` [s]: its joints, its goal [m], the person as perceived."""
    t_capture, measured, velocity = measurement
    return Observation(
        t=t,
        q=data.qpos[:8].copy(),
        goal=goal,
        hand=TrackedPoint(t_capture, measured["hand"], velocity["hand"]),
        elbow=TrackedPoint(t_capture, measured["elbow"]),
        head=TrackedPoint(t_capture, measured["head"], velocity["head"]),
        face=face,
        others=others,
        qdot=data.qvel[:8].copy(),
    )


def _meta(
    spec: EpisodeSpec,
    method: Method,
    cfg: SimConfig,
    sep: ProtectiveSeparation,
    phases: _GoalPhases,
    perception: Perception,
    hands: int,
    data: mujoco.MjData,
) -> dict[str, object]:
    """The log's metadata: the episode, the method, the settings and what happened."""
    meta: dict[str, object] = {
        "scenario": spec.scenario,
        "seed": spec.seed,
        "method": method.name,
        "dt": cfg.control_dt,
        "d_min": sep.d_min,
        "goal_tolerance": spec.goal_tolerance,
        "goals": [g.tolist() for g in phases.goals],
        "physics": cfg.physics,
        "perception": cfg.faults(),
        "hazard_start": spec.hazard_start,
        "outliers_delivered": perception.outliers,
        "hands": hands,
        "warnings": {
            mujoco.mjtWarning(i).name: int(data.warning[i].number)
            for i in range(len(data.warning))
            if data.warning[i].number
        },
    }
    meta.update(spec.meta or {})
    return meta


__all__ = [
    "DROPOUT_DELAY",
    "RANDOM_FAULTS",
    "SEPARATION_CAP",
    "EpisodeSpec",
    "SimConfig",
    "random_faults",
    "run_episode",
]
