r"""One tick of the P-SDAPF rules and forces at the gripper, in one compiled call.

In the order of the tick (:class:`~qp_psdapf.qp.controller.PsdapfController`):

1. **The rules.** The speed :math:`V` and the step :math:`S`: nominal without the
   psychology, the slowest at once for a lost face, else one period of the P-SDAPF
   rules (the fields' formulas, :mod:`~qp_psdapf.qp.compiled_rules`; an :math:`A_h` that is not
   finite counts as the largest turn, :math:`\pi/2`).
2. **The bounds.** Weighted by the gripper's distance to the nearest measured part
   (:func:`~qp_psdapf.qp.psychological_limits.weighted_speed_and_step`), then
   :math:`b_{ee}`, :math:`s` and :math:`S/t_m`
   (:func:`~qp_psdapf.qp.psychological_limits.motion_bounds`).
3. **The forces.** The gripper's velocity from its last position, :math:`F_{rep}` and
   :math:`F_{rev}` at the obstacle points (:func:`~qp_psdapf.qp.forces.point_forces`),
   and :func:`net_force_and_scale`.

Each step is the function its module defines, so the tick computes the same bits as
those functions called one by one from Python (tested), in one entry into compiled code.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max, py_min
from ..human import FaceState
from ..human.bodies import HumanBodies
from .compiled_rules import speed_rule_compiled, step_rule_compiled
from .config import ControllerConfig
from .forces import force_parameters, point_forces, repulsive_forces
from .psychological_limits import (
    RULE_FAR,
    RULE_NEAR,
    RULE_SPEED,
    RULE_SPEED_MIN,
    RULE_STEP_DECREMENT,
    RULE_STEP_INCREMENT,
    RULE_STEP_MAX,
    RULE_STEP_MIN,
    RULE_V_B,
    RULE_V_MAX,
    RULE_V_UP,
    MotionBounds,
    PsychologicalLimits,
    comfort_weight,
    motion_bounds,
    nearest_measured_part,
    weighted_speed_and_step,
)
from .tasks.cartesian_force import CartesianForceTask, write_force_row
from .tasks.goal_attraction import GoalAttractionTask, write_attraction_row

FloatArray = npt.NDArray[np.float64]

#: How the rules advance: nominal (no psychology), cautious (a lost face), one period.
NOMINAL, CAUTIOUS, ADVANCE = 0, 1, 2
#: ``out``: the rules' speed [m/s] and step [m], the weighted ones (the next tick's
#: last), :math:`b_{ee}` [m/s], :math:`s` [-], :math:`S/t_m` [m/s], :math:`\sigma` [-],
#: the gripper's distance to the goal [m].
SPEED, STEP, WEIGHTED_SPEED, WEIGHTED_STEP, EE_BOUND, VELOCITY_SCALE, STEP_RATE = range(7)
SIGMA, GOAL_DISTANCE = 7, 8
OUT_SIZE = 9
#: ``vectors`` rows: the gripper [m], its velocity [m/s] (written), the goal [m], then
#: each obstacle point's position [m] and velocity [m/s] (one or two points).
GRIPPER, GRIPPER_VELOCITY, GOAL, FIRST_POINT = 0, 1, 2, 3
#: ``forces`` rows: :math:`F_{rep}`, :math:`F_{rev}`, the net force [m/s].
F_REP, F_REV, F_NET = 0, 1, 2
#: ``gains``: :math:`k_{att}`, :math:`\lambda_{rep}`, :math:`\lambda_{rev}` [-].
K_ATT, W_REP, W_REV = 0, 1, 2


@numba.njit(cache=True)
def tick_fields(
    mode: int,
    weighted: bool,
    e_x: float,
    attention: float,
    a_h: float,
    abnormal: bool,
    speed: float,
    step: float,
    last_speed: float,
    last_step: float,
    dt: float,
    rules: FloatArray,
    force_params: FloatArray,
    gains: FloatArray,
    vectors: FloatArray,
    count: int,
    previous: FloatArray,
    start: FloatArray,
    end: FloatArray,
    radius: FloatArray,
    kind: npt.NDArray[np.intp],
    out: FloatArray,
    forces: FloatArray,
    k_att: float,
    attraction_row: FloatArray,
    repulsion_row: FloatArray,
    velocity_repulsion_row: FloatArray,
) -> bool:
    r"""The rules, the bounds and the forces of one tick (module docstring).

    Args:
        mode: ``NOMINAL``, ``CAUTIOUS`` or ``ADVANCE``.
        weighted: Whether the bounds are weighted by the distance to the person.
        e_x: :math:`E_x` (0 or 1).
        attention: :math:`H` (0 or 1).
        a_h: :math:`A_h` [rad].
        abnormal: Whether the step shrinks.
        speed: The rules' speed before this tick [m/s].
        step: Their step [m].
        last_speed: The last weighted speed [m/s].
        last_step: The last weighted step [m].
        dt: The period [s].
        rules: ``PsychologicalLimits.rule_parameters``.
        force_params: :func:`~qp_psdapf.qp.forces.point_forces`' parameters.
        gains: ``(k_att, w_rep, w_rev)``.
        vectors: (7, 3), rows above; the gripper's velocity is written.
        count: Obstacle points (1 or 2).
        previous: The gripper's last position [m] and 1.0 when there is one, (4,);
            this tick's is written.
        start: The parts' segment starts [m] (the nearest measured part).
        end: Their ends [m].
        radius: Their radii [m].
        kind: Their kinds.
        out: Written, (``OUT_SIZE``,), the entries above.
        forces: Written, (3, 3), the rows above.
        k_att: The attraction task's :math:`k_{att}` [1/s].
        attraction_row: The attraction task's parameters; its goal and
            :math:`\alpha` written (:func:`~.tasks.goal_attraction.write_attraction_row`).
        repulsion_row: The distance repulsion task's; :math:`F_{rep}`, :math:`\sigma`
            and :math:`\Delta t` written (:func:`~.tasks.cartesian_force.write_force_row`).
        velocity_repulsion_row: The velocity repulsion task's; :math:`F_{rev}` ...

    Returns:
        Whether the forces were computed and written into the rows: ``False`` when an
        input of theirs is not finite (the caller then takes the fields' functions,
        which propagate NaN).
    """
    r = rules
    if mode == NOMINAL:
        speed, step = r[RULE_SPEED], r[RULE_STEP_MAX]
    elif mode == CAUTIOUS:
        speed, step = r[RULE_SPEED_MIN], r[RULE_STEP_MIN]
    else:
        if not math.isfinite(a_h):
            a_h = math.pi / 2.0  # an unknown turn counts as the largest one
        # The float paths of fields.rules (speed_update, step_update), compiled.
        recover = r[RULE_V_UP] * dt if (e_x == 0.0 and attention == 0.0) else 0.0
        rates = (e_x, attention, a_h, r[RULE_V_MAX] * dt, r[RULE_V_B] * dt)
        speeds = (r[RULE_SPEED_MIN], r[RULE_SPEED])
        speed = speed_rule_compiled(speed, recover, rates, speeds, py_max, py_min)
        steps = (r[RULE_STEP_MIN], r[RULE_STEP_MAX])
        changes = (r[RULE_STEP_DECREMENT] * dt, r[RULE_STEP_INCREMENT] * dt)
        shrink = 1.0 if abnormal else 0.0
        step = step_rule_compiled(step, shrink, steps, changes, py_max, py_min)
    out[SPEED], out[STEP] = speed, step
    x = vectors[GRIPPER]
    if weighted:
        distance = nearest_measured_part(x, start, end, radius, kind)
        w = comfort_weight(distance, r[RULE_NEAR], r[RULE_FAR])
        speed, step = weighted_speed_and_step(speed, step, w, last_speed, last_step, r, dt)
    out[WEIGHTED_SPEED], out[WEIGHTED_STEP] = speed, step
    ee_bound, scale, step_rate = motion_bounds(speed, step, r)
    out[EE_BOUND], out[VELOCITY_SCALE], out[STEP_RATE] = ee_bound, scale, step_rate

    rate = 1.0 / dt
    for c in range(3):
        vectors[GRIPPER_VELOCITY, c] = (x[c] - previous[c]) * rate if previous[3] else 0.0
        previous[c] = x[c]
    previous[3] = 1.0
    goal = vectors[GOAL]
    e0, e1, e2 = x[0] - goal[0], x[1] - goal[1], x[2] - goal[2]
    out[GOAL_DISTANCE] = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    if not point_forces(vectors, count, force_params, forces):
        return False
    sigma = net_force_and_scale(x, goal, forces, gains, ee_bound)
    out[SIGMA] = sigma
    write_attraction_row(attraction_row, goal, sigma, k_att, dt)
    write_force_row(repulsion_row, forces[F_REP], sigma, dt)
    write_force_row(velocity_repulsion_row, forces[F_REV], sigma, dt)
    return True


@numba.njit(cache=True)
def net_force_and_scale(
    x: FloatArray, goal: FloatArray, forces: FloatArray, gains: FloatArray, ee_bound: float
) -> float:
    r"""The net force into ``forces[F_NET]``; return the forces' scale :math:`\sigma`.

    .. math::

        F = k_{att} (X_g - X) + \lambda_{rep} F_{rep} + \lambda_{rev} F_{rev}, \qquad
        \sigma = \min(1, b_{ee} / |F|)

    Args:
        x: The gripper [m].
        goal: The goal [m].
        forces: :math:`F_{rep}` and :math:`F_{rev}` in its first rows [m/s]; the net
            force is written into the third.
        gains: ``(k_att, w_rep, w_rev)``.
        ee_bound: :math:`b_{ee}` [m/s].
    """
    k_att, w_rep, w_rev = gains[K_ATT], gains[W_REP], gains[W_REV]
    for c in range(3):
        forces[F_NET, c] = (
            k_att * (goal[c] - x[c]) + w_rep * forces[F_REP, c] + w_rev * forces[F_REV, c]
        )
    f0, f1, f2 = forces[F_NET, 0], forces[F_NET, 1], forces[F_NET, 2]
    net = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
    return 1.0 if net <= ee_bound else ee_bound / net


class TickFields:
    r"""The buffers of :func:`tick_fields`, and the values it hands the controller.

    Args:
        config: The controller's parameters (the P-SDAPF gains, the psychology).
        attraction: The task the goal and :math:`\sigma` go into (``None``: none).
        repulsion: The task :math:`F_{rep}` and :math:`\sigma` go into.
        velocity_repulsion: The task :math:`F_{rev}` and :math:`\sigma` go into.

    Attributes:
        forces: :math:`F_{rep}`, :math:`F_{rev}` and the net force of the last
            :meth:`compute` [m/s], (3, 3), rows ``F_REP``, ``F_REV``, ``F_NET``.
        gripper_velocity: The gripper's velocity at the last :meth:`compute` [m/s].
    """

    def __init__(
        self,
        config: ControllerConfig,
        attraction: GoalAttractionTask | None = None,
        repulsion: CartesianForceTask | None = None,
        velocity_repulsion: CartesianForceTask | None = None,
    ) -> None:
        self.config = config
        self._terms = attraction, repulsion, velocity_repulsion
        self._rows = tuple(np.zeros(8) if t is None else t.row for t in self._terms)
        self._gains = np.array(
            (config.k_att, config.repulsion_weight, config.velocity_repulsion_weight), dtype=float
        )
        self._force_params = force_parameters(config.psdapf)
        self._weighted = config.psych != "paper"
        self._vectors = np.zeros((7, 3))
        self._previous = np.zeros(4)
        self._out = np.zeros(OUT_SIZE)
        self.forces = np.zeros((3, 3))
        self.gripper_velocity = self._vectors[GRIPPER_VELOCITY]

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
        cfg = self.config
        dt = cfg.dt
        mode = (ADVANCE if face.valid else CAUTIOUS) if cfg.uses_psychology else NOMINAL
        vectors, forces, out = self._vectors, self.forces, self._out
        vectors[GRIPPER] = gripper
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
        computed = tick_fields(
            mode, self._weighted, float(face.e_x), float(face.attention), float(face.a_h),
            bool(face.abnormal), float(rules.speed), float(rules.step), last_speed, last_step,
            dt, psychology.rule_parameters, self._force_params, self._gains, vectors,
            max(count, 1), self._previous, bodies.start, bodies.end, bodies.radius,
            bodies.kind, out, forces, 1.0 if attraction is None else attraction.k_att, *self._rows,
        )  # fmt: skip
        values = out.tolist()
        rules.speed, rules.step = values[SPEED], values[STEP]
        if self._weighted:
            psychology.weighted = (values[WEIGHTED_SPEED], values[WEIGHTED_STEP])
        ee_bound = values[EE_BOUND]
        bounds = MotionBounds(ee_bound, values[VELOCITY_SCALE], values[STEP_RATE])
        if computed and count:
            return bounds, values[SIGMA], values[GOAL_DISTANCE]
        x, v_ee = vectors[GRIPPER].copy(), vectors[GRIPPER_VELOCITY].copy()
        forces[F_REP], forces[F_REV] = repulsive_forces(cfg.psdapf, x, v_ee, goal, points)
        sigma = net_force_and_scale(vectors[GRIPPER], vectors[GOAL], forces, self._gains, ee_bound)
        self._set_terms(goal, sigma)
        return bounds, sigma, values[GOAL_DISTANCE]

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


__all__ = ["OUT_SIZE", "TickFields", "net_force_and_scale", "tick_fields"]
