r"""``PsdapfController``: P-SDAPF as a differential-IK QP, one ``step`` per control tick.

Each tick (period :math:`\Delta t`):

1. **Human state.** The face frame (or a ready :class:`~qp_psdapf.human.FaceState`)
   gives expression :math:`E_x` and attention :math:`H, A_h`; the tracked hand gives
   :math:`P_{ot}, v_o`; the arm-motion model gives the predicted hand
   :math:`P_{pre}, V_{pre}` from a head or gaze turn.
2. **Psychological limits.** The P-SDAPF speed and step rules
   (:func:`~qp_psdapf.fields.psdapf_speed`, :func:`~qp_psdapf.fields.psdapf_step_size`)
   give the speed :math:`V` and step :math:`S`, weighted by the gripper's distance to
   the person (:mod:`~qp_psdapf.qp.psychological_limits`); the joint velocity limits
   are scaled by :math:`s = \min(V, S/t_m) / V_{nom}`, the gripper's speed bounded by
   :math:`\min(V, S/t_m)`.
3. **Forces as costs.** :math:`F_{att}`, :math:`F_{rep}` and :math:`F_{rev}` from
   :mod:`qp_psdapf.fields` (at the current and the predicted hand) become the
   attraction task and two work terms (:mod:`qp_psdapf.qp.tasks`).
4. **Separation as constraints.** :class:`~qp_psdapf.qp.limits.HumanSeparationLimit`
   keeps every robot geom from the hand, the forearm (and the rest of the person)
   and the predicted hand, to the ISO/TS 15066 protective distance.
5. **Solve** (:mod:`qp_psdapf.qp.solver`), and on failure fall back to a retreat
   along the separation gradient, or to standing still. ``step`` never raises
   because of the solver; it raises :class:`~qp_psdapf.core.exceptions.ObservationError`
   only for a malformed observation (wrong shapes, non-finite joints or goal, time
   going backwards), which is a caller's bug, not a state of the world.

A lost face (``success = 0``, low confidence, NaN, stale) puts the controller in
its cautious mode: the slowest speed and step at once, and the predicted hand
widened into a sphere of ``lost_face_radius`` around the hand.
"""

from __future__ import annotations

import time

import mink
import mujoco
import numpy as np
import numpy.typing as npt
from mink.tasks import BaseTask

from ..core.names import GRIPPER_SITE
from ..human import FaceState
from ..human.bodies import HumanBodies
from ..human.tracking import MAX_HAND_ACCELERATION, TrackerConfig
from ..speed_step import SpeedAndStep
from .active_constraints import active_constraints
from .config import ControllerConfig
from .limits import (
    EndEffectorMotionLimit,
    EnvironmentClearanceLimit,
    HumanSeparationLimit,
    RowBlock,
    ScaledVelocityLimit,
)
from .part_paths import with_paths
from .perceived_person import PerceivedPerson
from .psychological_limits import PsychologicalLimits
from .remembered_parts import RememberedParts
from .retreat import retreat
from .solver import PsdapfQP
from .solver_settings import SolveResult
from .tasks import (
    DampingTask,
    DistanceRepulsionTask,
    GoalAttractionTask,
    PostureTask,
    SmoothingTask,
    VelocityRepulsionTask,
)
from .tick_fields import F_NET, TickFields
from .tick_motion import tick_motion
from .values import (
    Command,
    Observation,
    TickTiming,
    TrackedPoint,
    checked_observation,
    checked_vector,
)

FloatArray = npt.NDArray[np.float64]

#: The longest gap between two ticks whose joints give the arm's velocity [s].
MAX_RATE_GAP = 0.1

#: Where the forces see a hand never seen: far away [m].
_PARKED = np.array([0.0, 0.0, -100.0])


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
        self.model = model
        self.person = PerceivedPerson(model, cfg)
        self.tracker = self.person.tracker
        self.others = RememberedParts((cfg.tracker or TrackerConfig()).max_speed)
        self._site = model.site(GRIPPER_SITE).id

        self.configuration = mink.Configuration(model)
        # Views into its data, taken once: MuJoCo makes a new array at each attribute read.
        data = self.configuration.data
        self._gripper, self._qpos = data.site_xpos[self._site], data.qpos
        self.psychology = PsychologicalLimits(cfg)
        self.attraction = GoalAttractionTask(model, cost=cfg.attraction_cost, k_att=cfg.k_att)
        reference = cfg.attraction_cost**2
        self.repulsion = DistanceRepulsionTask(model, cfg.repulsion_weight, reference)
        self.velocity_repulsion = VelocityRepulsionTask(
            model, cfg.velocity_repulsion_weight, reference
        )
        self.posture = (
            PostureTask(model, cost=cfg.posture_cost, gain=cfg.posture_gain)
            if cfg.posture_cost > 0
            else None
        )
        # Damping per joint in proportion to how slow the joint is, so the QP does not
        # lean on the slow torso lift (0.07 m/s) as hard as on the arm (2-4.6 rad/s).
        speed_limits = ScaledVelocityLimit(model).velocity
        self.damping = (
            DampingTask(model, cost=cfg.damping_cost * float(speed_limits.mean()) / speed_limits)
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
        # The fields' compiled call writes the forces into the attraction and repulsion
        # tasks, the bounds into the limits: in the assembly's call when there is one.
        self.fields = TickFields(
            cfg, self.attraction, self.repulsion, self.velocity_repulsion,
            (self.velocity_limit, self.ee_limit),
        )  # fmt: skip
        self.separation_limit = HumanSeparationLimit(
            model,
            separation=cfg.separation,
            gain=cfg.damper_gain,
            max_rows=2 * cfg.max_separation_rows,  # as many again for Observation.others
            max_robot_speed=cfg.max_robot_point_speed,
            human_acceleration=(
                MAX_HAND_ACCELERATION if cfg.tracker is None else cfg.tracker.max_acceleration
            ),
        )
        blocks: list[RowBlock] = [self.separation_limit]
        self.environment_limit: EnvironmentClearanceLimit | None = None
        if cfg.environment_rows > 0:
            self.environment_limit = EnvironmentClearanceLimit(
                model,
                clearance=cfg.environment_clearance,
                max_rows=cfg.environment_rows,
                max_robot_speed=cfg.max_robot_point_speed,
            )
            blocks.append(self.environment_limit)
        self.qp = PsdapfQP(
            model,
            tasks,
            self.configuration_limit,
            self.velocity_limit,
            ee_limit=self.ee_limit,
            separation_limits=blocks,
            settings=cfg.solver,
        )
        if self.environment_limit is not None:
            self.qp.compile_assembly(self.separation_limit, self.environment_limit, self.fields)
        self._dof_names = [
            f"joint:{model.joint(int(model.dof_jntid[i])).name}" for i in range(model.nv)
        ]
        self.reset()
        self._warm_up()

    def _warm_up(self) -> None:
        """One tick on a still scene, then forget it: the first real tick is not slow.

        It builds the solver's workspace and loads the compiled kernels. (A loop that
        must not meet a full garbage collection freezes what it set up, as the
        simulator's episode loop does: ``gc.freeze()`` before, ``gc.unfreeze()`` after.)
        """
        q = (
            np.clip(
                self.model.qpos0,
                np.where(self.model.jnt_limited, self.model.jnt_range[:, 0], -np.inf),
                np.where(self.model.jnt_limited, self.model.jnt_range[:, 1], np.inf),
            )
            if self.model.nq == self.model.njnt
            else self.model.qpos0.copy()
        )
        self.configuration.update(q)
        x = self.configuration.data.site_xpos[self._site].copy()
        far = x + np.array([0.0, 0.0, 100.0])
        others = HumanBodies.hand(far + 1.0, (1.0, 0.0, 0.0))  # their paths' kernel too
        elbow = TrackedPoint(0.0, far + np.array([0.25, 0.0, 0.0]))  # the forearm's too
        self.step(
            Observation(t=0.0, q=q, goal=x, hand=TrackedPoint(0.0, far), elbow=elbow, others=others)
        )
        # Then without others: the structures are made for the rows' usual budget now,
        # not at the first tick.
        dt = self.config.dt
        self.others.reset()
        self.step(Observation(t=dt, q=q, goal=x, hand=TrackedPoint(dt, far), elbow=elbow))
        self.reset()
        if self.posture is not None:
            self.posture.target_q = None

    # -- state ---------------------------------------------------------------------

    def reset(self, q: npt.ArrayLike | None = None) -> None:
        """Forget the past: nominal speed and maximum step, no hand or face history."""
        self.psychology.reset()
        self._t_prev: float | None = None
        self.fields.reset()
        self.person.reset()
        self.others.reset()
        if self.smoothing is not None:
            self.smoothing.set_previous(None)
        self._commanded_qdot = np.zeros(self.model.nv)
        self._q_prev: FloatArray | None = None
        self.fallbacks = 0
        self.ticks = 0
        if q is not None:
            qv = checked_vector("q", q, self.model.nq)
            self.configuration.update(qv)
            if self.posture is not None:
                self.posture.set_target(qv)
            self.fields.reset(self.configuration.data.site_xpos[self._site])

    @property
    def face(self) -> FaceState:
        """The face state used at the last tick."""
        return self.psychology.face

    @property
    def speed_step(self) -> SpeedAndStep:
        """The P-SDAPF speed and step rules (their state after the last tick)."""
        return self.psychology.speed_step

    # -- the tick ----------------------------------------------------------------------

    def step(self, observation: Observation) -> Command:
        """Compute the command for one tick.

        Raises:
            ObservationError: For a malformed observation (shapes, non-finite joints
                or goal, time not after the previous tick's).
        """
        t0 = time.perf_counter()
        dt = self.config.dt
        obs_t, q, goal, hand_at, others, measured_qdot = checked_observation(
            observation, self._t_prev, self.model.nq, self.model.nv
        )
        if not self.config.carry_on:
            measured_qdot = None
        elif measured_qdot is None:
            measured_qdot = self._joint_rate(q, obs_t)
        self._q_prev = q.copy()
        self._t_prev = obs_t
        # 1. The face; 2. the person: tracked, predicted, their parts.
        face = self.psychology.read_face(observation.face, obs_t)
        radius = self.config.hand_radius if face.valid else self.config.lost_face_radius
        hand_problem, seen, predicted, bodies = self.person.perceive(
            observation.hand, hand_at, obs_t, (observation.elbow, observation.head), face, radius
        )
        t1 = time.perf_counter()

        # 3. The parts into the separation limit; the fields' inputs: the kinematics at
        # q, the rules, the bounds where the gripper is and the forces run in the
        # assembly's call (TickFields), which puts the forces into the tasks, the bounds
        # into the limits. 4. Solve, or fall back.
        hand = _PARKED if seen is None else seen  # where the forces see a hand never seen
        self._take_parts(bodies, self.others.update(others, obs_t))
        self.separation_limit.set_robot_motion(measured_qdot, self._commanded_qdot)
        points = [(hand, self.person.hand_velocity)] + ([] if predicted is None else [predicted])
        fields = self.fields
        fields.prepare(
            self.psychology, face, self._gripper, goal, points, self.separation_limit.bodies
        )
        joints: FloatArray | None = q
        if self.qp.assembly is None:
            self.configuration.update(q)
            fields.run()
            joints = None
        if self.posture is not None and not self.posture.has_target:
            self.posture.set_target(q)
        t2 = time.perf_counter()
        result = self.qp.solve(self.configuration, dt, joints)
        bounds, _, goal_distance = fields.take()
        dq, fallback = self._displacement(result, hand_problem)
        motion = result.motion if fallback is None else None  # found with the answer
        if motion is None:  # the joints as the configuration holds them (q's values)
            motion = np.empty((3, self.model.nv))
            tick_motion(
                dq, self.qp.box_lower, self.qp.box_upper, fallback is None,
                self._qpos, dt, motion,
            )  # fmt: skip
        dq, qdot, q_target = motion
        if fallback is not None:
            self.fallbacks += 1
        if self.smoothing is not None:
            self.smoothing.set_previous(dq)
        self._commanded_qdot = qdot
        self.ticks += 1
        t3 = time.perf_counter()
        timing = TickTiming(
            (t1 - t0) * 1e6,
            (t2 - t1) * 1e6,
            result.assembly_us,
            result.solve_us,
            (t3 - t0) * 1e6,
            result.distances_us,
        )
        rules = self.psychology.speed_step
        active = (
            active_constraints(self.qp, dq, result.slack, dt, self._dof_names, result.active_rows)
            if fallback is None
            else ()
        )
        slack = max(result.slack.tolist(), default=0.0) if self.qp.elastic_used else 0.0
        # In the fields' order: built from keywords, the command took 1.3 µs more a tick.
        return Command(
            obs_t,  # t
            dq,
            qdot,
            q_target,
            bounds.velocity_scale,
            rules.speed,
            rules.step,  # step_size
            bounds.ee_bound,
            active,  # active_constraints
            slack,
            self.separation_limit.min_measured_distance(),  # min_separation
            None if predicted is None else predicted[0],  # predicted_hand
            self.fields.forces[F_NET].copy(),  # net_force
            self.qp.elastic,
            face,
            fallback,
            result.status,
            goal_distance <= self.config.goal_tolerance,  # reached
            timing,
            self.person.hand_state,
            self.person.hand_uncertainty,
        )

    # -- pieces of the tick --------------------------------------------------------

    def _joint_rate(self, q: FloatArray, t: float) -> FloatArray | None:
        """The joints' velocity from the last tick's joints, when none is measured [rad/s].

        ``None`` (the arm taken to move as commanded) at the first tick, after a gap of
        more than :data:`MAX_RATE_GAP`, or for a model whose positions are not its
        velocities' integrals (``nq != nv``).
        """
        q_prev, t_prev = self._q_prev, self._t_prev
        if q_prev is None or t_prev is None or not 0.0 < t - t_prev <= MAX_RATE_GAP:
            return None
        if q.shape != (self.model.nv,):
            return None
        return (q - q_prev) / (t - t_prev)

    def _take_parts(self, bodies: HumanBodies, others: HumanBodies | None) -> None:
        """The person's parts (and ``others``, with their paths) into the separation limit."""
        rows = self.config.max_separation_rows
        if others is not None:
            bodies, rows = bodies.merged(with_paths(others, self.config)), 2 * rows
        self.separation_limit.update(bodies, trusted=True, rows=rows, every_part=others is not None)

    def _displacement(
        self, result: SolveResult, hand_problem: str | None
    ) -> tuple[FloatArray, str | None]:
        r"""The tick's :math:`\Delta q` and, when it is not the QP's answer, why."""
        if hand_problem is not None:
            return np.zeros(self.model.nv), hand_problem
        if result.dq is None:
            return retreat(self.separation_limit, self.qp), f"solver: {result.status}"
        return result.dq, None  # kept inside the joint box by tick_motion


__all__ = ["Command", "ControllerConfig", "Observation", "PsdapfController", "TrackedPoint"]
