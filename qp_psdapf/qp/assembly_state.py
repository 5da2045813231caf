r"""The fixed arrays of the tick's assembly, held by compiled code as one value.

numba unboxes every array argument of a compiled call (some 60 ns each); the
assembly (:mod:`~qp_psdapf.qp.tick_assembly`) reads some eighty arrays that change
only with the blocks' buffers or the simulation's data. They are kept in one
:class:`AssemblyState` (a numba structure), built once (:func:`assembly_state`) and
passed as one argument: its fields are the kernels' arguments of the same names
(``h_`` the person's rows', ``e_`` the table's, ``f_`` the P-SDAPF fields', which
:func:`~qp_psdapf.qp.assembly_kernel.fields_and_assembly` runs first, ``mj_`` MuJoCo's
model and data, whose kinematics it may run before them, and the solver's kept active set,
which it tries after them).
"""

from __future__ import annotations

from typing import Any

import numba
from numba.experimental import structref

from .fixed_fields import (
    FLAGS2,
    FLOAT,
    FLOATS1,
    FLOATS2,
    FLOATS2_ANY,
    INDEX,
    INDICES1,
    FixedFieldsType,
)
from .kept_set import KEPT_SET


@structref.register
class AssemblyStateType(FixedFieldsType):
    """numba's type of :class:`AssemblyState`."""


class AssemblyState(structref.StructRefProxy):
    """The assembly's fixed arrays (:data:`FIELDS`), as compiled code holds them."""


structref.define_boxing(AssemblyStateType, AssemblyState)


#: The fields: the assembly kernels' fixed arguments, by their names there.
FIELDS = (
    ("term_kinds", INDICES1),
    ("site_x", FLOATS1),
    ("qpos", FLOATS1),
    ("jac", FLOATS2),
    ("parts_buffer", FLOATS1),
    ("damping", FLOAT),
    ("H", FLOATS2_ANY),
    ("c", FLOATS1),
    ("q_lower", FLOATS1),
    ("q_upper", FLOATS1),
    ("box_gain", FLOAT),
    ("speed", FLOATS1),
    ("box_lo", FLOATS1),
    ("box_hi", FLOATS1),
    ("directions", FLOATS2),
    ("A", FLOATS2),
    ("upper", FLOATS1),
    ("penalties", FLOATS1),
    ("row_kinds", INDICES1),
    ("kind_weight", FLOATS1),
    ("lowest", FLOATS1),
    ("environment_offset", INDEX),
    ("h_shape_geoms", INDICES1),
    ("h_shape_kind", INDICES1),
    ("h_shape_size", FLOATS2),
    ("h_shape_offset", FLOATS2),
    ("h_shape_rbound", FLOATS1),
    ("h_shape_bodies", INDICES1),
    ("geom_pos", FLOATS2),
    ("geom_mat", FLOATS2),
    ("chain", FLAGS2),
    ("dof_kind", INDICES1),
    ("dof_joint", INDICES1),
    ("dof_axis", INDICES1),
    ("joint_body", INDICES1),
    ("xanchor", FLOATS2),
    ("xaxis", FLOATS2),
    ("xmat", FLOATS2),
    ("acceleration", FLOATS1),
    ("robot_velocity", FLOATS2),
    ("h_pair_distance", FLOATS1),
    ("h_pair_point", FLOATS2),
    ("h_pair_normal", FLOATS2),
    ("h_pair_shape", INDICES1),
    ("h_pair_part", INDICES1),
    ("h_chosen", INDICES1),
    ("h_G", FLOATS2),
    ("h_h", FLOATS1),
    ("h_bound", FLOATS1),
    ("h_kinds", INDICES1),
    ("h_closest_measured", FLOATS1),
    ("e_shape_geoms", INDICES1),
    ("e_shape_kind", INDICES1),
    ("e_shape_size", FLOATS2),
    ("e_shape_offset", FLOATS2),
    ("e_shape_rbound", FLOATS1),
    ("e_capsule_geoms", INDICES1),
    ("e_capsule_bodies", INDICES1),
    ("e_local_start", FLOATS2),
    ("e_local_end", FLOATS2),
    ("e_capsule_radius", FLOATS1),
    ("e_allowed", FLAGS2),
    ("e_reach", FLOATS1),
    ("e_clearance", FLOAT),
    ("e_gain", FLOAT),
    ("e_start", FLOATS2),
    ("e_end", FLOATS2),
    ("e_pair_distance", FLOATS1),
    ("e_pair_point", FLOATS2),
    ("e_pair_normal", FLOATS2),
    ("e_pair_shape", INDICES1),
    ("e_pair_part", INDICES1),
    ("e_chosen", INDICES1),
    ("e_G", FLOATS2),
    ("e_h", FLOATS1),
    ("e_row_distance", FLOATS1),
    ("e_kinds", INDICES1),
    ("f_inputs", FLOATS1),
    ("f_rules", FLOATS1),
    ("f_force_params", FLOATS1),
    ("f_gains", FLOATS1),
    ("f_vectors", FLOATS2),
    ("f_previous", FLOATS1),
    ("f_out", FLOATS1),
    ("f_forces", FLOATS2),
    ("f_attraction_row", FLOATS1),
    ("f_repulsion_row", FLOATS1),
    ("f_velocity_repulsion_row", FLOATS1),
    ("mj_model", INDEX),
    ("mj_data", INDEX),
    ("site", INDEX),
    ("kept", KEPT_SET),
    ("active_rows", INDICES1),
)
_STATE = AssemblyStateType(list(FIELDS))


@numba.njit(cache=True)
def assembly_state(  # noqa: PLR0915  # one statement a field
    objective: Any,
    box: Any,
    rows: Any,
    person: Any,
    table: Any,
    fields: Any,
    robot: Any,
    kept: Any,
) -> AssemblyState:
    """A new state from its groups: tuples of the fields, in :data:`FIELDS`' order.

    ``objective`` from ``term_kinds`` to ``c``, ``box`` to ``box_hi``, ``rows`` to
    ``environment_offset``, ``person`` (the person's rows' fixed arguments,
    :meth:`~qp_psdapf.qp.limits.HumanSeparationLimit.fixed_row_arguments`) to
    ``h_closest_measured``, ``table`` (the table's,
    :meth:`~qp_psdapf.qp.limits.EnvironmentClearanceLimit.row_arguments`) to
    ``e_kinds``, ``fields`` (:meth:`~qp_psdapf.qp.tick_fields.TickFields.fixed_arrays`)
    to ``f_velocity_repulsion_row``, ``robot`` to ``site``: the addresses of MuJoCo's
    model and data, the gripper site's id (:func:`~qp_psdapf.qp.mujoco_c.kinematics`);
    ``kept`` the rest: the solver's :class:`~qp_psdapf.qp.kept_set.KeptSet` and the
    buffer its answer's active rows are written to.
    """
    state: Any = structref.new(_STATE)  # type: ignore[call-arg]
    state.term_kinds = objective[0]
    state.site_x = objective[1]
    state.qpos = objective[2]
    state.jac = objective[3]
    state.parts_buffer = objective[4]
    state.damping = objective[5]
    state.H = objective[6]
    state.c = objective[7]
    state.q_lower = box[0]
    state.q_upper = box[1]
    state.box_gain = box[2]
    state.speed = box[3]
    state.box_lo = box[4]
    state.box_hi = box[5]
    state.directions = rows[0]
    state.A = rows[1]
    state.upper = rows[2]
    state.penalties = rows[3]
    state.row_kinds = rows[4]
    state.kind_weight = rows[5]
    state.lowest = rows[6]
    state.environment_offset = rows[7]
    state.h_shape_geoms = person[0]
    state.h_shape_kind = person[1]
    state.h_shape_size = person[2]
    state.h_shape_offset = person[3]
    state.h_shape_rbound = person[4]
    state.h_shape_bodies = person[5]
    state.geom_pos = person[6]
    state.geom_mat = person[7]
    state.chain = person[8]
    state.dof_kind = person[9]
    state.dof_joint = person[10]
    state.dof_axis = person[11]
    state.joint_body = person[12]
    state.xanchor = person[13]
    state.xaxis = person[14]
    state.xmat = person[15]
    state.acceleration = person[16]
    state.robot_velocity = person[17]
    state.h_pair_distance = person[18]
    state.h_pair_point = person[19]
    state.h_pair_normal = person[20]
    state.h_pair_shape = person[21]
    state.h_pair_part = person[22]
    state.h_chosen = person[23]
    state.h_G = person[24]
    state.h_h = person[25]
    state.h_bound = person[26]
    state.h_kinds = person[27]
    state.h_closest_measured = person[28]
    state.e_shape_geoms = table[0]
    state.e_shape_kind = table[1]
    state.e_shape_size = table[2]
    state.e_shape_offset = table[3]
    state.e_shape_rbound = table[4]
    state.e_capsule_geoms = table[5]
    state.e_capsule_bodies = table[6]
    state.e_local_start = table[7]
    state.e_local_end = table[8]
    state.e_capsule_radius = table[9]
    state.e_allowed = table[10]
    state.e_reach = table[11]
    state.e_clearance = table[12]
    state.e_gain = table[13]
    state.e_start = table[14]
    state.e_end = table[15]
    state.e_pair_distance = table[16]
    state.e_pair_point = table[17]
    state.e_pair_normal = table[18]
    state.e_pair_shape = table[19]
    state.e_pair_part = table[20]
    state.e_chosen = table[21]
    state.e_G = table[22]
    state.e_h = table[23]
    state.e_row_distance = table[24]
    state.e_kinds = table[25]
    state.f_inputs = fields[0]
    state.f_rules = fields[1]
    state.f_force_params = fields[2]
    state.f_gains = fields[3]
    state.f_vectors = fields[4]
    state.f_previous = fields[5]
    state.f_out = fields[6]
    state.f_forces = fields[7]
    state.f_attraction_row = fields[8]
    state.f_repulsion_row = fields[9]
    state.f_velocity_repulsion_row = fields[10]
    state.mj_model = robot[0]
    state.mj_data = robot[1]
    state.site = robot[2]
    state.kept = kept[0]
    state.active_rows = kept[1]
    return state


__all__ = ["FIELDS", "AssemblyState", "AssemblyStateType", "assembly_state"]
