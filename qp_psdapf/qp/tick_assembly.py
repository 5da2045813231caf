r"""The controller's rows and objective in one compiled call.

What :meth:`~qp_psdapf.qp.solver.PsdapfQP.assemble` does block by block, for the
blocks of :class:`~qp_psdapf.qp.controller.PsdapfController` (the person's
:class:`~qp_psdapf.qp.limits.HumanSeparationLimit`, then the table's
:class:`~qp_psdapf.qp.limits.EnvironmentClearanceLimit`), in the same order and
with the same kernels:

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
the forces, whose bounds the box and the end-effector rows then take.

One call instead of nine saves the Python between them and numba's entry into each;
the arrays that stay from tick to tick reach it as one value
(:class:`~qp_psdapf.qp.assembly_state.AssemblyState`), not as eighty arguments
unboxed each tick. The numbers written are the same, bit for bit (tested against the
block-by-block path).
"""

from __future__ import annotations

import math
from typing import Any

import mink
import mujoco
import numba
import numpy as np
import numpy.typing as npt

from ..core.python_minmax import py_max, py_min
from .active_set_polish import PolishWork
from .assembly_state import AssemblyState, assembly_state
from .fields_kernel import EE_BOUND, GRIPPER, STEP_RATE, VELOCITY_SCALE, prepared_fields
from .joint_box import JointBox, box_bounds
from .kept_set import KEPT_SIZE, KeptSet, answer_on_kept_set, kept_set
from .limits import (
    EndEffectorMotionLimit,
    EnvironmentClearanceLimit,
    HumanSeparationLimit,
    ScaledVelocityLimit,
)
from .limits.base import NO_BOUND
from .limits.end_effector_motion import directed_rows
from .limits.fused_rows import environment_rows, human_rows
from .mujoco_c import addresses, c_kinematics, kinematics
from .objective import Objective, objective_from_rows
from .row_stack import RowStack, elastic_caps, stack_block
from .tick_fields import TickFields

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]

#: :func:`fields_and_assembly`'s ``refused`` when the fields' call could not compute
#: the forces (nothing else is then written).
FIELDS_REFUSED = -2
#: The fields' arrays of an assembly without fields (never read).
_NO_FIELDS = (
    np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros((1, 3)), np.zeros(1),
    np.zeros(1), np.zeros((1, 3)), np.zeros(1), np.zeros(1), np.zeros(1),
)  # fmt: skip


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
            [m], ``max_uncertainty`` [m] and the rows' ``params``.
        part_end: See ``part_start``.
        part_radius: See ``part_start``.
        part_velocity: See ``part_start``.
        part_uncertainty: See ``part_start``.
        part_kind: See ``part_start``.
        allowed: See ``part_start``.
        detection: See ``part_start``.
        max_uncertainty: See ``part_start``.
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
        s.chain, s.dof_kind, s.dof_joint, s.dof_axis, s.joint_body, s.xanchor, s.xaxis,
        s.xmat, s.acceleration, params, s.h_pair_distance, s.h_pair_point, s.h_pair_normal,
        s.h_pair_shape, s.h_pair_part, s.h_chosen, s.h_G, s.h_h, s.h_bound, s.h_kinds,
        s.h_closest_measured,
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
    kept: Any,
    answer: FloatArray,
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
    params: FloatArray,
) -> tuple[int, bool, int, int, bool]:
    r"""Kinematics, the fields, the assembly and the kept set, in one call.

    With ``kinematics_here``, the robot's kinematics at the joints ``q`` come first
    (:func:`~qp_psdapf.qp.mujoco_c.kinematics`: mink's update, the gripper's Jacobian).
    The fields (:func:`~qp_psdapf.qp.fields_kernel.prepared_fields`) take the gripper
    where the kinematics put it. The bounds they give are the ones
    :meth:`TickFields.finish` sets into the limits: the joint box at
    :math:`\max(s, 10^{-6})\,\Delta t` times the speeds, the end-effector rows at
    :math:`\min(b_{ee}, S/t_m)\,\Delta t` (no bound when not finite). When the
    problem written is the hard one (standing still keeps every row) and no joint is
    out of its range (whose recovery term Python adds), the solver's ``kept`` active
    set is tried on it (:func:`~qp_psdapf.qp.kept_set.answer_on_kept_set`, its answer
    into ``answer``).

    Arguments as :func:`assemble_tick`'s, the fields' arrays in ``s`` (``f_``), and
    ``kept`` a :class:`~qp_psdapf.qp.kept_set.KeptSet` (one whose ``kept`` size is
    -1 is never tried). Returns :func:`assemble_tick`'s values, or ``refused``
    :data:`FIELDS_REFUSED`, and whether the kept set answered.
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
        allowed, detection, max_uncertainty, params,
    )  # fmt: skip
    answered = (
        refused < 0
        and not outside
        and s.lowest[0] >= 0.0
        and kept.kept[KEPT_SIZE] >= 0
        and answer_on_kept_set(kept, answer)
    )
    return refused, outside, k_person, k_table, answered


class TickAssembly:
    """Drives :func:`assemble_tick` for a :class:`~qp_psdapf.qp.solver.PsdapfQP`.

    Args:
        images: The QP's images it writes, ``(P, q, A, lower, upper)``.
        jac: The array the QP computes the end-effector site's Jacobian in, (3, nv).
        objective: The QP's :class:`~qp_psdapf.qp.objective.Objective`; its terms
            must keep their parameters in rows
            (:meth:`~qp_psdapf.qp.objective.Objective.row_arguments`).
        joint_box: The QP's :class:`~qp_psdapf.qp.joint_box.JointBox`.
        velocity_limit: The scaled joint velocity limit.
        ee_limit: The end-effector bound.
        person: The person's block (the first separation rows).
        environment: The table's block (the next).
        stacking: The QP's :class:`~qp_psdapf.qp.row_stack.RowStack`.
        fields: The fields run before the assembly when they wait for it
            (:attr:`TickFields.pending`), in the same call; ``None``: none.
        model: The robot's model; with it (and MuJoCo's library callable from compiled
            code, :func:`~qp_psdapf.qp.mujoco_c.c_kinematics`), a :meth:`write` given
            the joints runs their kinematics in the same call too.
    """

    def __init__(
        self,
        images: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
        jac: FloatArray,
        objective: Objective,
        joint_box: JointBox,
        velocity_limit: ScaledVelocityLimit,
        ee_limit: EndEffectorMotionLimit,
        person: HumanSeparationLimit,
        environment: EnvironmentClearanceLimit,
        stacking: RowStack,
        fields: TickFields | None = None,
        model: mujoco.MjModel | None = None,
    ) -> None:
        P, q, A, lower, upper = images
        nv = jac.shape[1]
        self._P, self._q, self._jac = P, q, jac
        self.objective, self.joint_box = objective, joint_box
        self.velocity_limit, self.ee_limit = velocity_limit, ee_limit
        self.person, self.environment, self.fields = person, environment, fields
        box, speed = joint_box, velocity_limit.velocity
        self._box = (box.lower, box.upper, box.gain, speed, lower[:nv], upper[:nv])
        self._rows = (ee_limit.directions, A, upper, *stacking, person.n_rows)
        self._H_c = (P[:nv, :nv], q[:nv])
        self._state: AssemblyState | None = None
        self._built_from: tuple[Any, ...] = ()
        self._term_rows: tuple[FloatArray, ...] = ()
        self._kept = self._none_kept = kept_set(
            images, 1, 1, PolishWork(1, 1), 1.0, np.array([-1, 0]), (np.zeros(1), np.zeros(1))
        )
        self._answer_size = 1
        #: The kept active set's answer ``(x, y)`` of the last :meth:`write`, or ``None``.
        self.kept_answer: FloatArray | None = None
        self._model, site = model, ee_limit.site_id
        #: Why the joints' kinematics do not run in the compiled call ("": they do).
        self.kinematics_unavailable = "no model" if model is None else c_kinematics(model, site)
        self._no_joints = np.zeros(0 if model is None else model.nq)

    def keep(self, kept: KeptSet | None, size: int = 1) -> None:
        """Try ``kept`` on the problem as soon as it is written (``None``: no kept set).

        ``size``: its answer's, ``n + m``.
        """
        self._kept = self._none_kept if kept is None else kept
        self._answer_size = size

    def write(
        self,
        configuration: mink.Configuration,
        scale: float,
        dt: float,
        q: FloatArray | None = None,
    ) -> bool:
        """This tick's assembly, or ``False`` when the blocks' own path must do it.

        With ``q``, the configuration is first updated to these joints (in the call, or
        through mink) and the gripper's Jacobian computed; else the caller has done
        both. The blocks' path takes a person with no parts (the detection distance
        then stays as it was) and a term that cannot be added (it raises mink's error);
        the kinematics are up to date for it. Fields that wait are run here (with the
        assembly when their points are numbers), so the limits hold their bounds
        whichever path assembles.
        """
        person, fields, data = self.person, self.fields, configuration.data
        self.kept_answer = None
        state = None if person.bodies.radius.shape[0] == 0 else self._state_for(data)
        fused = state is not None and fields is not None and fields.pending and fields.count > 0
        here = q is not None and fused and not self.kinematics_unavailable
        if q is not None and not here:
            configuration.update(q)
            mujoco.mj_jacSite(configuration.model, data, self._jac, None, self.ee_limit.site_id)
        if fields is not None and fields.pending and not fused:
            fields.run()
        if state is None:
            return False
        tick = person.tick_row_arguments(dt)
        refused = FIELDS_REFUSED
        if fused and fields is not None:
            answer = np.empty(self._answer_size)
            joints = self._no_joints if q is None or not here else _contiguous(q)
            refused, outside, k_person, k_table, answered = fields_and_assembly(
                state, self._kept, answer, joints, here, self._term_rows, scale, dt, *tick
            )
            fields.finish(refused != FIELDS_REFUSED)
            if answered:
                self.kept_answer = answer
        speeds = self.velocity_limit
        if refused == FIELDS_REFUSED:
            b = self.ee_limit.bound(dt)
            refused, outside, k_person, k_table = assemble_tick(
                state, self._term_rows, scale, speeds.scale * dt, dt,
                b if math.isfinite(b) else NO_BOUND, *tick,
            )  # fmt: skip
        if refused >= 0:
            return False
        person.rows_written(k_person)
        self.environment.n_active = k_table
        box = self.joint_box
        box.out_of_range = outside
        if outside:
            box.add_recovery(data.qpos, speeds.bound(dt), scale, self._P, self._q)
        return True

    def _state_for(self, data: mujoco.MjData) -> AssemblyState | None:
        """The fixed arrays for ``data``, built again when a block's buffers change."""
        person = self.person.fixed_row_arguments(data)
        table = self.environment.row_arguments(data, shared=False)
        built = self._built_from
        if (
            self._state is not None
            and person is built[0]
            and table is built[1]
            and (self.fields is None or self.fields.fixed_arrays() is built[2])
        ):
            return self._state
        rows = self.objective.row_arguments(data)
        if rows is None:
            return None
        kinds, self._term_rows, x, q = rows
        terms = self.objective
        objective = (kinds, x, q, self._jac, terms.parts_buffer, terms.damping, *self._H_c)
        fixed = () if self.fields is None else self.fields.fixed_arrays()
        model, site = self._model, self.ee_limit.site_id
        robot = (0, 0, site) if model is None else (*addresses(model, data), site)
        state = assembly_state(
            objective, self._box, self._rows, person, table, fixed or _NO_FIELDS, robot
        )
        self._state, self._built_from = state, (person, table, fixed)
        return self._state


def _contiguous(q: FloatArray) -> FloatArray:
    """``q``, or a C-ordered copy of it (the one layout the compiled call takes)."""
    return q if q.flags.c_contiguous else np.ascontiguousarray(q)


__all__ = ["FIELDS_REFUSED", "TickAssembly", "assemble_tick", "fields_and_assembly"]
