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
:class:`~qp_psdapf.qp.tick_fields.TickFields` drives it.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max, py_min
from .compiled_rules import speed_rule_compiled, step_rule_compiled
from .forces import point_forces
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
    comfort_weight,
    motion_bounds,
    nearest_measured_part,
    weighted_speed_and_step,
)
from .tasks.cartesian_force import write_force_row
from .tasks.goal_attraction import write_attraction_row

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
#: ``inputs`` (:meth:`TickFields.prepare`): :func:`tick_fields`' ``mode`` to
#: ``last_step``, then ``count`` and ``k_att``, as floats.
INPUT_SIZE = 12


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
def prepared_fields(
    inputs: FloatArray,
    dt: float,
    rules: FloatArray,
    force_params: FloatArray,
    gains: FloatArray,
    vectors: FloatArray,
    previous: FloatArray,
    start: FloatArray,
    end: FloatArray,
    radius: FloatArray,
    kind: npt.NDArray[np.intp],
    out: FloatArray,
    forces: FloatArray,
    attraction_row: FloatArray,
    repulsion_row: FloatArray,
    velocity_repulsion_row: FloatArray,
) -> bool:
    """:func:`tick_fields` with its scalars from ``inputs`` (:data:`INPUT_SIZE`)."""
    i = inputs
    return tick_fields(
        int(i[0]), i[1] != 0.0, i[2], i[3], i[4], i[5] != 0.0, i[6], i[7], i[8], i[9], dt,
        rules, force_params, gains, vectors, int(i[10]), previous, start, end, radius, kind,
        out, forces, i[11], attraction_row, repulsion_row, velocity_repulsion_row,
    )  # fmt: skip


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


__all__ = [
    "ADVANCE",
    "CAUTIOUS",
    "INPUT_SIZE",
    "NOMINAL",
    "OUT_SIZE",
    "net_force_and_scale",
    "prepared_fields",
    "tick_fields",
]
