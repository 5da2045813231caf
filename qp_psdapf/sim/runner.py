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
from ..human import FaceState, OpenFaceFrame
from ..qp import Observation, TrackedPoint
from ..qp.separation import ProtectiveSeparation
from ..robot.servo import ServoReference
from ..safety.meter import SEPARATION_CAP, SeparationMeter
from .config import DROPOUT_DELAY, RANDOM_FAULTS, SimConfig, random_faults
from .log import EpisodeLog
from .methods import FACE_METHODS, Method
from .perception import Perception, second_hand_part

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
    rng = np.random.default_rng([spec.seed, 1])
    perception = Perception(
        spec.person,
        cfg,
        rng,
        fault_rng=np.random.default_rng([spec.seed, 3]),
        dropout_start=0.0 if spec.hazard_start is None else spec.hazard_start + DROPOUT_DELAY,
    )
    meter = SeparationMeter(model)
    hand_mocap = int(model.body_mocapid[model.body(HAND_BODY).id])
    head_mocap = int(model.body_mocapid[model.body(HEAD_BODY).id])
    ghost = int(model.body_mocapid[model.body(PREDICTED_HAND_BODY).id])
    second_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, SECOND_HAND_BODY)
    second_mocap = int(model.body_mocapid[second_body]) if second_body >= 0 else -1
    hands = 1
    site = model.site(GRIPPER_SITE).id
    reads_face = method.name in FACE_METHODS
    n = round(spec.duration / cfg.control_dt)
    log = _Recorder(n)
    goal_index = 0
    reached_at: float | None = None
    goals = [np.asarray(g, dtype=float) for g in spec.goals]
    face_t = -math.inf
    ee_previous = data.site_xpos[site].copy()
    hand_previous: FloatArray | None = None

    # What the episode set up stays out of the cyclic collector while it runs, so a
    # full collection cannot land in the loop; released after. (No collection first:
    # in a long-lived worker it costs tens of ms an episode.)
    gc.freeze()
    try:
        for k in range(n):
            t = k * cfg.control_dt
            truth = spec.person.sample(t)  # type: ignore[attr-defined]
            data.mocap_pos[hand_mocap] = truth.hand
            data.mocap_quat[hand_mocap] = x_axis_quaternion(truth.elbow - truth.hand)
            data.mocap_pos[head_mocap] = truth.head
            data.mocap_quat[head_mocap] = truth.head_quat
            if truth.second_hand is not None and second_mocap >= 0:
                data.mocap_pos[second_mocap] = truth.second_hand
                hands = 2

            # Goal phases: the next goal becomes current once this one is reached and held.
            ee = data.site_xpos[site].copy()
            goal = goals[goal_index]
            if _norm(ee - goal) <= spec.goal_tolerance:
                if reached_at is None:
                    reached_at = t
                if goal_index + 1 < len(goals) and t - reached_at >= spec.hold:
                    goal_index += 1
                    goal = goals[goal_index]
                    reached_at = None
            else:
                reached_at = None if goal_index + 1 < len(goals) else reached_at
            if spec.attach is not None:
                spec.attach(t, data, goal_index, reached_at is not None)

            t_capture, measured, velocity = perception.observe(t, ee)
            frames = spec.face.frames(face_t, t) if reads_face else []  # type: ignore[attr-defined]
            face_t = t
            face_frame: OpenFaceFrame | None = frames[-1] if frames else None
            observation = Observation(
                t=t,
                q=data.qpos[:8].copy(),
                goal=goal,
                hand=TrackedPoint(t_capture, measured["hand"], velocity["hand"]),
                elbow=TrackedPoint(t_capture, measured["elbow"]),
                head=TrackedPoint(t_capture, measured["head"], velocity["head"]),
                face=face_frame,
                others=second_hand_part(t, t_capture, measured, velocity),
            )
            output = method.step(observation)
            predicted = output.predicted_hand
            data.mocap_pos[ghost] = predicted if predicted is not None else (0.0, 0.0, -100.0)

            # True separation and the protective distance at this tick.
            clearance, _, closing = meter.closest(
                data.qpos, data.mocap_pos, data.mocap_quat, data.qvel
            )
            ee_speed = _norm(ee - ee_previous) / cfg.control_dt if k else 0.0
            hand_speed = (
                0.0 if hand_previous is None else _norm(truth.hand - hand_previous) / cfg.control_dt
            )
            hand_previous = truth.hand.copy()
            ee_previous = ee
            face = output.face
            log.append(
                t=t,
                q=data.qpos[:8],
                qvel=data.qvel[:8],
                reference=servo.value,
                ee=ee,
                goal=goal,
                hand=truth.hand,
                elbow=truth.elbow,
                hand_measured=measured["hand"],
                hand_measured_t=t_capture,
                hand_velocity_measured=velocity["hand"],
                predicted_hand=predicted,
                head=truth.head,
                separation=clearance,
                closing_speed=closing,
                protective=sep.distance(hand_speed, ee_speed),
                face=face,
                true_expression=int(truth.expression),
                true_attentive=bool(truth.attentive),
                turn_angle=float(truth.turn_angle),
                output=output,
            )

            # The servos track an integrated reference (qp_psdapf.servo).
            dq = np.asarray(output.q_target, dtype=float) - observation.q
            servo.advance(dq, data.qpos[:8])
            servo.step(data, cfg.control_dt, cfg.physics)
    finally:
        gc.unfreeze()

    meta = {
        "scenario": spec.scenario,
        "seed": spec.seed,
        "method": method.name,
        "dt": cfg.control_dt,
        "d_min": sep.d_min,
        "goal_tolerance": spec.goal_tolerance,
        "goals": [g.tolist() for g in goals],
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
    return log.finish(meta)


def _norm(v: FloatArray) -> float:
    """Euclidean norm of a 3-vector (plain floats: cheaper than numpy's)."""
    x, y, z = v.tolist()
    return math.sqrt(x * x + y * y + z * z)


class _Recorder:
    """Preallocated arrays for the episode log."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.k = 0
        z3 = lambda: np.full((n, 3), np.nan)  # noqa: E731
        self.arrays: dict[str, np.ndarray] = {
            "t": np.zeros(n),
            "q": np.zeros((n, 8)),
            "qvel": np.zeros((n, 8)),
            "reference": np.zeros((n, 8)),
            "ee": z3(),
            "goal": z3(),
            "hand": z3(),
            "elbow": z3(),
            "hand_measured": z3(),
            "hand_measured_t": np.zeros(n),
            "hand_velocity_measured": z3(),
            "predicted_hand": z3(),
            "head": z3(),
            "separation": np.zeros(n),
            "closing_speed": np.zeros(n),
            "protective": np.zeros(n),
            "face_valid": np.zeros(n, dtype=bool),
            "expression": np.full(n, -1, dtype=np.int64),
            "true_expression": np.zeros(n, dtype=np.int64),
            "true_attentive": np.zeros(n, dtype=bool),
            "e_x": np.zeros(n, dtype=np.int64),
            "attention": np.zeros(n, dtype=np.int64),
            "turn_angle": np.zeros(n),
            "speed": np.zeros(n),
            "velocity_scale": np.zeros(n),
            "step_size": np.zeros(n),
            "slack": np.zeros(n),
            "elastic": np.zeros(n, dtype=bool),
            "active": np.zeros(n, dtype=np.int64),
            "fallback": np.zeros(n, dtype=bool),
            "tick_us": np.zeros(n),
        }

    def append(
        self,
        *,
        t: float,
        q: FloatArray,
        qvel: FloatArray,
        reference: FloatArray,
        ee: FloatArray,
        goal: FloatArray,
        hand: FloatArray,
        elbow: FloatArray,
        hand_measured: FloatArray,
        hand_measured_t: float,
        hand_velocity_measured: FloatArray,
        predicted_hand: FloatArray | None,
        head: FloatArray,
        separation: float,
        closing_speed: float,
        protective: float,
        face: FaceState | None,
        true_expression: int,
        true_attentive: bool,
        turn_angle: float,
        output: object,
    ) -> None:
        a, k = self.arrays, self.k
        a["t"][k] = t
        a["q"][k] = q
        a["qvel"][k] = qvel
        a["reference"][k] = reference
        a["ee"][k] = ee
        a["goal"][k] = goal
        a["hand"][k] = hand
        a["elbow"][k] = elbow
        a["hand_measured"][k] = hand_measured
        a["hand_measured_t"][k] = hand_measured_t
        a["hand_velocity_measured"][k] = hand_velocity_measured
        if predicted_hand is not None:
            a["predicted_hand"][k] = predicted_hand
        a["head"][k] = head
        a["separation"][k] = separation
        a["closing_speed"][k] = closing_speed
        a["protective"][k] = protective
        if face is not None:
            a["face_valid"][k] = face.valid
            a["expression"][k] = int(face.expression)
            a["e_x"][k] = face.e_x
            a["attention"][k] = face.attention
        a["true_expression"][k] = true_expression
        a["true_attentive"][k] = true_attentive
        a["turn_angle"][k] = turn_angle
        out = output
        a["speed"][k] = out.speed  # type: ignore[attr-defined]
        a["velocity_scale"][k] = out.velocity_scale  # type: ignore[attr-defined]
        a["step_size"][k] = out.step_size  # type: ignore[attr-defined]
        a["slack"][k] = out.slack  # type: ignore[attr-defined]
        a["elastic"][k] = out.elastic  # type: ignore[attr-defined]
        a["active"][k] = out.active  # type: ignore[attr-defined]
        a["fallback"][k] = out.fallback  # type: ignore[attr-defined]
        a["tick_us"][k] = out.tick_us  # type: ignore[attr-defined]
        self.k += 1

    def finish(self, meta: dict[str, object]) -> EpisodeLog:
        k = self.k
        values = {name: array[:k].copy() for name, array in self.arrays.items()}
        log = EpisodeLog(**values, meta=meta)
        log.validate()
        return log


__all__ = [
    "DROPOUT_DELAY",
    "RANDOM_FAULTS",
    "SEPARATION_CAP",
    "EpisodeSpec",
    "SimConfig",
    "random_faults",
    "run_episode",
]
