r"""The P-SDAPF rules, bounds and forces of a tick: their buffers and their values.

:class:`TickFields` holds the arrays of the compiled call
(:func:`~qp_psdapf.qp.fields_kernel.tick_fields`: the rules, the bounds where the gripper
is, the forces), writes each tick's inputs into them, and hands the results on: the
forces into the attraction and repulsion tasks, the bounds into the velocity limit and
the end-effector bound, the rules into the controller's psychology.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np
import numpy.typing as npt

from ..human import FaceState
from ..human.bodies import HumanBodies
from .config import ControllerConfig
from .fields_kernel import (
    ADVANCE,
    CAUTIOUS,
    EE_BOUND,
    F_NET,
    F_REP,
    F_REV,
    FIRST_POINT,
    GOAL,
    GOAL_DISTANCE,
    GRIPPER,
    GRIPPER_VELOCITY,
    INPUT_SIZE,
    NOMINAL,
    OUT_SIZE,
    SIGMA,
    SPEED,
    STEP,
    STEP_RATE,
    VELOCITY_SCALE,
    WEIGHTED_SPEED,
    WEIGHTED_STEP,
    net_force_and_scale,
    prepared_fields,
)
from .forces import force_parameters, repulsive_forces
from .limits import EndEffectorMotionLimit, ScaledVelocityLimit
from .psychological_limits import MotionBounds, PsychologicalLimits
from .tasks.cartesian_force import CartesianForceTask
from .tasks.goal_attraction import GoalAttractionTask

FloatArray = npt.NDArray[np.float64]

#: :meth:`TickFields.prepare`'s inputs, packed as ``prepared_fields`` reads them.
_INPUTS = struct.Struct(f"{INPUT_SIZE}d")


class TickFields:
    r"""The buffers of :func:`tick_fields`, and the values it hands the controller.

    A tick is :meth:`prepare`, then :meth:`run` (or the assembly's compiled call, which
    runs the same kernel first: :func:`~qp_psdapf.qp.assembly_kernel.fields_and_assembly`,
    then :meth:`finish`), then :meth:`take`; :meth:`compute` does the three.

    Args:
        config: The controller's parameters (the P-SDAPF gains, the psychology).
        attraction: The task the goal and :math:`\sigma` go into (``None``: none).
        repulsion: The task :math:`F_{rep}` and :math:`\sigma` go into.
        velocity_repulsion: The task :math:`F_{rev}` and :math:`\sigma` go into.
        limits: The scaled joint velocity limit and the end-effector bound the bounds
            go into (``None``: none), as ``(velocity_limit, ee_limit)``.

    Attributes:
        forces: :math:`F_{rep}`, :math:`F_{rev}` and the net force of the last
            :meth:`compute` [m/s], (3, 3), rows ``F_REP``, ``F_REV``, ``F_NET``.
        gripper_velocity: The gripper's velocity at the last :meth:`compute` [m/s].
        pending: Whether the inputs of a :meth:`prepare` wait for their run.
        count: The obstacle points prepared (0: not 3-vectors of numbers).
    """

    def __init__(
        self,
        config: ControllerConfig,
        attraction: GoalAttractionTask | None = None,
        repulsion: CartesianForceTask | None = None,
        velocity_repulsion: CartesianForceTask | None = None,
        limits: tuple[ScaledVelocityLimit, EndEffectorMotionLimit] | None = None,
    ) -> None:
        self.config = config
        self._terms = attraction, repulsion, velocity_repulsion
        self._limits = limits
        self._rows = tuple(np.zeros(8) if t is None else t.row for t in self._terms)
        self._gains = np.array(
            (config.k_att, config.repulsion_weight, config.velocity_repulsion_weight), dtype=float
        )
        self._force_params = force_parameters(config.psdapf)
        self._weighted = config.psych != "paper"
        self._psychological = config.uses_psychology
        self._vectors = np.zeros((7, 3))
        self._previous = np.zeros(4)
        self._out = np.zeros(OUT_SIZE)
        self._inputs = np.zeros(INPUT_SIZE)
        self.forces = np.zeros((3, 3))
        self.gripper_velocity = self._vectors[GRIPPER_VELOCITY]
        self.pending, self.count = False, 0
        self._rules = np.zeros(0)
        self._fixed: tuple[Any, ...] = ()
        self._tick: tuple[Any, ...] = ()
        self._values: list[float] = [0.0] * OUT_SIZE
        self._sigma = 1.0

    def reset(self, gripper: FloatArray | None = None) -> None:
        """Forget the gripper's last position, or start from ``gripper`` [m]."""
        self._previous[:] = 0.0
        if gripper is not None:
            self._previous[:3] = gripper
            self._previous[3] = 1.0

    def compute(
        self,
        psychology: PsychologicalLimits,
        face: FaceState,
        gripper: FloatArray,
        goal: FloatArray,
        points: list[tuple[FloatArray, FloatArray]],
        bodies: HumanBodies,
    ) -> tuple[MotionBounds, float, float]:
        r"""One tick: the rules advanced in ``psychology``, the bounds and the forces.

        Args:
            psychology: Its rules advance one period; its weighted speed and step move.
            face: This tick's face state.
            gripper: The gripper [m].
            goal: The goal [m].
            points: ``(position [m], velocity [m/s])`` of the hand, and of the predicted
                hand when there is one.
            bodies: The person's parts (the nearest measured one weights the bounds).

        Returns:
            ``(bounds, sigma, distance to the goal [m])``; the forces in :attr:`forces`.
        """
        self.prepare(psychology, face, gripper, goal, points, bodies)
        self.run()
        return self.take()

    def prepare(
        self,
        psychology: PsychologicalLimits,
        face: FaceState,
        gripper: FloatArray,
        goal: FloatArray,
        points: list[tuple[FloatArray, FloatArray]],
        bodies: HumanBodies,
    ) -> None:
        """This tick's inputs (:meth:`compute`'s arguments), for the run that follows.

        ``gripper`` may be a view the robot's kinematics update before the run: the run
        reads it then (the assembly's call reads the gripper where its kinematics put
        it).
        """
        mode = (ADVANCE if face.valid else CAUTIOUS) if self._psychological else NOMINAL
        vectors = self._vectors
        vectors[GOAL] = goal
        count = len(points)
        try:
            vectors[FIRST_POINT], vectors[FIRST_POINT + 1] = points[0]
            vectors[FIRST_POINT + 2], vectors[FIRST_POINT + 3] = points[-1]
        except (TypeError, ValueError):  # not 3-vectors of numbers: the fields say why
            count = 0
        rules = psychology.speed_step
        last_speed, last_step = psychology.weighted
        attraction = self._terms[0]
        e_x, attention = float(face.e_x), float(face.attention)
        _INPUTS.pack_into(
            self._inputs.data, 0, mode, self._weighted, e_x, attention, float(face.a_h),
            bool(e_x or attention), float(rules.speed), float(rules.step), last_speed, last_step,
            max(count, 1), 1.0 if attraction is None else attraction.k_att,
        )  # fmt: skip
        if psychology.rule_parameters is not self._rules:
            self._rules = psychology.rule_parameters
            self._fixed = (
                self._inputs, self._rules, self._force_params, self._gains, vectors,
                self._previous, self._out, self.forces, *self._rows,
            )  # fmt: skip
        self._tick = (psychology, goal, points, bodies, gripper)
        self.pending, self.count = True, count

    def fixed_arrays(self) -> tuple[Any, ...]:
        """The arrays of :func:`prepared_fields` that stay (the same tuple while they do).

        ``(inputs, rules, force_params, gains, vectors, previous, out, forces, rows...)``;
        empty before the first :meth:`prepare`.
        """
        return self._fixed

    def run(self) -> None:
        """The prepared tick's compiled call, then :meth:`finish`."""
        bodies, gripper = self._tick[3:]
        inputs, rules, params, gains, vectors, previous, out, forces, *rows = self._fixed
        vectors[GRIPPER] = gripper
        computed = prepared_fields(
            inputs, self.config.dt, rules, params, gains, vectors, previous, bodies.start,
            bodies.end, bodies.radius, bodies.kind, out, forces, *rows,
        )  # fmt: skip
        self.finish(computed)

    def finish(self, computed: bool) -> None:
        """After the compiled call: its outputs read, the bounds into the limits.

        When it could not compute the forces (``computed`` false, or no points), the
        fields' functions do, propagating NaN, and the tasks' setters take them.
        """
        self.pending = False
        values = self._values = self._out.tolist()
        self._sigma = values[SIGMA]
        if not (computed and self.count):
            vectors, forces = self._vectors, self.forces
            _, goal, points, *_ = self._tick
            x, v_ee = vectors[GRIPPER].copy(), vectors[GRIPPER_VELOCITY].copy()
            f = self.config.psdapf
            forces[F_REP], forces[F_REV] = repulsive_forces(f, x, v_ee, goal, points)
            ee_bound = values[EE_BOUND]
            self._sigma = net_force_and_scale(x, vectors[GOAL], forces, self._gains, ee_bound)
            self._set_terms(goal, self._sigma)
        if self._limits is not None:
            velocity_limit, ee_limit = self._limits
            velocity_limit.scale = max(values[VELOCITY_SCALE], 1e-6)
            ee_limit.speed, ee_limit.step_rate = values[EE_BOUND], values[STEP_RATE]

    def take(self) -> tuple[MotionBounds, float, float]:
        """The run's rules into the psychology; ``(bounds, sigma, distance to the goal [m])``."""
        values, psychology = self._values, self._tick[0]
        rules = psychology.speed_step
        rules.speed, rules.step = values[SPEED], values[STEP]
        if self._weighted:
            psychology.weighted = (values[WEIGHTED_SPEED], values[WEIGHTED_STEP])
        bounds = MotionBounds(values[EE_BOUND], values[VELOCITY_SCALE], values[STEP_RATE])
        return bounds, self._sigma, values[GOAL_DISTANCE]

    def _set_terms(self, goal: FloatArray, sigma: float) -> None:
        """The forces into the tasks through their setters (the compiled call writes them)."""
        attraction, repulsion, velocity_repulsion = self._terms
        dt = self.config.dt
        if attraction is not None:
            attraction.goal = goal
            attraction.set_scale(sigma, dt)
        if repulsion is not None:
            repulsion.set_force(self.forces[F_REP], sigma, dt)
        if velocity_repulsion is not None:
            velocity_repulsion.set_force(self.forces[F_REV], sigma, dt)


__all__ = ["F_NET", "F_REP", "F_REV", "TickFields"]
