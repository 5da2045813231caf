r"""The controller's tick in one compiled call: kinematics, fields, rows, the kept set.

What :meth:`~qp_psdapf.qp.solver.PsdapfQP.assemble` does block by block, for the
blocks of :class:`~qp_psdapf.qp.controller.PsdapfController` (the person's
:class:`~qp_psdapf.qp.limits.HumanSeparationLimit`, then the table's
:class:`~qp_psdapf.qp.limits.EnvironmentClearanceLimit`), in the same order and
with the same kernels (:func:`assemble_tick`):

1. the objective :math:`(H, c)` (:func:`~qp_psdapf.qp.objective.objective_from_rows`);
2. the joint box (:func:`~qp_psdapf.qp.joint_box.box_bounds`);
3. the end-effector rows :math:`U J_p \Delta q \le b_{ee}`
   (:func:`~qp_psdapf.qp.limits.end_effector_motion.directed_rows`);
4. the person's rows, then the table's, each stacked with its slack weights
   (:func:`~qp_psdapf.qp.limits.fused_rows.human_rows`,
   :func:`~qp_psdapf.qp.limits.fused_rows.environment_rows`,
   :func:`~qp_psdapf.qp.row_stack.stack_block`);
5. when a measured part's row needs it, the limits lifted (the box at full joint
   speeds, no end-effector bound); the elastic slack caps
   (:func:`~qp_psdapf.qp.row_stack.elastic_caps`).

With the controller's fields (:class:`~qp_psdapf.qp.tick_fields.TickFields`), the
same call first runs them (:func:`fields_and_assembly`): the rules, the bounds and
the forces, whose bounds the box and the end-effector rows then take; before them,
given the joints, the robot's kinematics (:func:`~qp_psdapf.qp.mujoco_c.kinematics`);
after the rows, the solver's kept active set (:mod:`~qp_psdapf.qp.kept_set`), and when
it answers, the tick's motion and the active rows.

One call instead of nine saves the Python between them and numba's entry into each;
the arrays that stay from tick to tick reach it as one value
(:class:`~qp_psdapf.qp.assembly_state.AssemblyState`), not as eighty arguments
unboxed each tick. The numbers written are the same, bit for bit (tested against the
block-by-block path). :class:`~qp_psdapf.qp.tick_assembly.TickAssembly` drives it.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max, py_min
from .fields_kernel import EE_BOUND, GRIPPER, STEP_RATE, VELOCITY_SCALE, prepared_fields
from .joint_box import box_bounds
from .kept_set import (
    ACTIVE_MULTIPLIER,
    KEPT_SIZE,
    active_rows,
    answer_on_kept_set,
)
from .limits.base import NO_BOUND
from .limits.end_effector_motion import directed_rows
from .limits.fused_rows import environment_rows, human_rows
from .mujoco_c import kinematics
from .objective import objective_from_rows
from .row_stack import elastic_caps, stack_block
from .tick_motion import tick_motion

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]

#: :func:`fields_and_assembly`'s ``refused`` when the fields' call could not compute
#: the forces (nothing else is then written).
FIELDS_REFUSED = -2


@numba.njit(cache=True)
def assemble_tick(
    s: Any,
    term_rows: tuple[FloatArray, ...],
    scale: float,
    speed_factor: float,
    dt: float,
    ee_bound: float,
    part_start: FloatArray,
    part_end: FloatArray,
    part_radius: FloatArray,
    part_velocity: FloatArray,
    part_uncertainty: FloatArray,
    part_kind: IntArray,
    allowed: BoolArray,
    detection: float,
    max_uncertainty: float,
    every_part: bool,
    params: FloatArray,
) -> tuple[int, bool, int, int]:
    """The assembly of the module docstring into the QP's images.

    Args:
        s: The fixed arrays, an :class:`~qp_psdapf.qp.assembly_state.AssemblyState`
            (its :data:`~qp_psdapf.qp.assembly_state.FIELDS` are the kernels'
            arguments of the same names; ``h_`` the person's rows', ``e_`` the
            table's).
        term_rows: Each objective term's row.
        scale: The objective's scale.
        speed_factor: The period times the speed scale [s] (the joint box).
        dt: The period [s] (the box of lifted limits).
        ee_bound: The end-effector rows' bound [m].
        part_start: The person's parts, as :func:`human_rows` takes them (through
            ``part_kind``), with the pairs ``allowed``, the ``detection`` distance
            [m], ``max_uncertainty`` [m], ``every_part`` and the rows' ``params``.
        part_end: See ``part_start``.
        part_radius: See ``part_start``.
        part_velocity: See ``part_start``.
        part_uncertainty: See ``part_start``.
        part_kind: See ``part_start``.
        allowed: See ``part_start``.
        detection: See ``part_start``.
        max_uncertainty: See ``part_start``.
        every_part: See ``part_start``.
        params: See ``part_start``.

    Returns:
        ``(refused, out_of_range, person rows, table rows)``: ``refused`` is the
        objective's (-1, or the term that cannot be added; nothing else is then
        written), ``out_of_range`` the joint box's.
    """
    refused = objective_from_rows(
        s.term_kinds, term_rows, s.site_x, s.qpos, s.jac, s.parts_buffer, s.damping, scale,
        s.H, s.c,
    )  # fmt: skip
    if refused >= 0:
        return refused, False, 0, 0
    qpos, A, upper = s.qpos, s.A, s.upper
    outside = box_bounds(
        s.q_lower, s.q_upper, s.box_gain, qpos, s.speed, speed_factor, s.box_lo, s.box_hi
    )
    nv = qpos.shape[0]
    n_ee = s.directions.shape[0]
    first = nv + n_ee
    directed_rows(s.directions, s.jac, ee_bound, A, upper, nv)
    k_person = human_rows(
        s.h_shape_geoms, s.h_shape_kind, s.h_shape_size, s.h_shape_offset, s.h_shape_rbound,
        s.h_shape_bodies, s.geom_pos, s.geom_mat, part_start, part_end, part_radius,
        part_velocity, part_uncertainty, part_kind, allowed, detection, max_uncertainty,
        every_part, s.chain, s.dof_kind, s.dof_joint, s.dof_axis, s.joint_body, s.xanchor, s.xaxis,
        s.xmat, s.acceleration, s.robot_velocity, params, s.h_pair_distance, s.h_pair_point,
        s.h_pair_normal, s.h_pair_shape, s.h_pair_part, s.h_chosen, s.h_G, s.h_h, s.h_bound,
        s.h_kinds, s.h_closest_measured,
    )  # fmt: skip
    penalties, row_kinds, kind_weight, lowest = s.penalties, s.row_kinds, s.kind_weight, s.lowest
    stack_block(
        s.h_G, s.h_h, s.h_kinds, k_person, A, upper, penalties, row_kinds, first, 0,
        kind_weight, lowest,
    )  # fmt: skip
    k_table = environment_rows(
        s.e_shape_geoms, s.e_shape_kind, s.e_shape_size, s.e_shape_offset, s.e_shape_rbound,
        s.e_capsule_geoms, s.e_capsule_bodies, s.e_local_start, s.e_local_end,
        s.e_capsule_radius, s.geom_pos, s.geom_mat, s.e_allowed, s.e_reach, s.chain,
        s.dof_kind, s.dof_joint, s.dof_axis, s.joint_body, s.xanchor, s.xaxis, s.xmat,
        s.e_clearance, s.e_gain, s.e_start, s.e_end, s.e_pair_distance, s.e_pair_point,
        s.e_pair_normal, s.e_pair_shape, s.e_pair_part, s.e_chosen, s.e_G, s.e_h,
        s.e_row_distance,
    )  # fmt: skip
    stack_block(
        s.e_G, s.e_h, s.e_kinds, k_table, A, upper, penalties, row_kinds, first,
        s.environment_offset, kind_weight, lowest,
    )  # fmt: skip
    if lowest[1] < 0.0:  # a measured part's row: the limits lifted
        box_bounds(s.q_lower, s.q_upper, s.box_gain, qpos, s.speed, dt, s.box_lo, s.box_hi)
        for k in range(n_ee):
            upper[nv + k] = NO_BOUND
    elastic_caps(upper, first, row_kinds)
    return -1, outside, k_person, k_table


@numba.njit(cache=True)
def fields_and_assembly(
    s: Any,
    answer: FloatArray,
    motion: FloatArray,
    q: FloatArray,
    kinematics_here: bool,
    term_rows: tuple[FloatArray, ...],
    scale: float,
    dt: float,
    part_start: FloatArray,
    part_end: FloatArray,
    part_radius: FloatArray,
    part_velocity: FloatArray,
    part_uncertainty: FloatArray,
    part_kind: IntArray,
    allowed: BoolArray,
    detection: float,
    max_uncertainty: float,
    every_part: bool,
    params: FloatArray,
) -> tuple[int, bool, int, int, int]:
    r"""Kinematics, the fields, the assembly and the kept set, in one call.

    With ``kinematics_here``, the robot's kinematics at the joints ``q`` come first
    (:func:`~qp_psdapf.qp.mujoco_c.kinematics`: mink's update, the gripper's Jacobian).
    The fields (:func:`~qp_psdapf.qp.fields_kernel.prepared_fields`) take the gripper
    where the kinematics put it. The bounds they give are the ones
    :meth:`TickFields.finish` sets into the limits: the joint box at
    :math:`\max(s, 10^{-6})\,\Delta t` times the speeds, the end-effector rows at
    :math:`\min(b_{ee}, S/t_m)\,\Delta t` (no bound when not finite). When the
    problem written is the hard one (standing still keeps every row) and no joint is
    out of its range (whose recovery term Python adds), the solver's kept active set
    (``s.kept``, a :class:`~qp_psdapf.qp.kept_set.KeptSet`; one whose size is -1 is
    never tried) is tried on it (:func:`~qp_psdapf.qp.kept_set.answer_on_kept_set`).
    When it answers, ``answer`` holds :math:`(x, y)`, ``motion`` the tick's motion
    (:func:`~qp_psdapf.qp.tick_motion.tick_motion` of :math:`x`) and ``s.active_rows``
    the rows of non-zero multipliers (:func:`~qp_psdapf.qp.kept_set.active_rows`).

    Arguments as :func:`assemble_tick`'s, the fields' arrays in ``s`` (``f_``).
    Returns :func:`assemble_tick`'s values, or ``refused`` :data:`FIELDS_REFUSED`, and
    the number of active rows when the kept set answered (-1: it did not).
    """
    if kinematics_here:
        kinematics(s.mj_model, s.mj_data, s.qpos, q, s.jac, s.site)
    s.f_vectors[GRIPPER, :] = s.site_x
    if not prepared_fields(
        s.f_inputs, dt, s.f_rules, s.f_force_params, s.f_gains, s.f_vectors, s.f_previous,
        part_start, part_end, part_radius, part_kind, s.f_out, s.f_forces,
        s.f_attraction_row, s.f_repulsion_row, s.f_velocity_repulsion_row,
    ):  # fmt: skip
        return FIELDS_REFUSED, False, 0, 0, False
    out = s.f_out
    speed_factor = py_max(out[VELOCITY_SCALE], 1e-6) * dt
    bound = py_min(out[EE_BOUND], out[STEP_RATE]) * dt
    refused, outside, k_person, k_table = assemble_tick(
        s, term_rows, scale, speed_factor, dt, bound if math.isfinite(bound) else NO_BOUND,
        part_start, part_end, part_radius, part_velocity, part_uncertainty, part_kind,
        allowed, detection, max_uncertainty, every_part, params,
    )  # fmt: skip
    kept = s.kept
    if (
        refused >= 0
        or outside
        or not s.lowest[0] >= 0.0
        or kept.kept[KEPT_SIZE] < 0
        or not answer_on_kept_set(kept, answer)
    ):
        return refused, outside, k_person, k_table, -1
    n = kept.n
    tick_motion(answer[:n], s.box_lo, s.box_hi, True, s.qpos, dt, motion)
    active = active_rows(answer[n : n + kept.m], ACTIVE_MULTIPLIER, s.active_rows)
    return refused, outside, k_person, k_table, active


__all__ = ["FIELDS_REFUSED", "assemble_tick", "fields_and_assembly"]
