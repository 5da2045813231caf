r"""``TickAssembly``: the controller's tick assembled in one compiled call.

For the blocks of :class:`~qp_psdapf.qp.controller.PsdapfController` (the person's
:class:`~qp_psdapf.qp.limits.HumanSeparationLimit`, then the table's
:class:`~qp_psdapf.qp.limits.EnvironmentClearanceLimit`) with its compiled objective,
:class:`TickAssembly` makes what
:meth:`~qp_psdapf.qp.solver.PsdapfQP.assemble` does block by block one call of
:mod:`~qp_psdapf.qp.assembly_kernel` (the robot's kinematics, the P-SDAPF fields, the
objective, the box, the rows, the kept active set), holds its fixed arrays as one value
(:func:`~qp_psdapf.qp.assembly_state.assembly_state`), and takes its outputs back into
the blocks and the limits. The numbers written are the same, bit for bit (tested
against the block-by-block path).
"""

from __future__ import annotations

import math
from typing import Any

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from .active_set_polish import PolishWork
from .assembly_kernel import FIELDS_REFUSED, assemble_tick, fields_and_assembly
from .assembly_state import AssemblyState, assembly_state
from .joint_box import JointBox
from .kept_set import (
    KeptAnswer,
    KeptSet,
    kept_set,
)
from .limits import (
    EndEffectorMotionLimit,
    EnvironmentClearanceLimit,
    HumanSeparationLimit,
    ScaledVelocityLimit,
)
from .limits.base import NO_BOUND
from .mujoco_c import addresses, c_kinematics
from .objective import Objective
from .row_stack import RowStack
from .tick_fields import TickFields

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]

#: The fields' arrays of an assembly without fields (never read).
_NO_FIELDS = (
    np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros((1, 3)), np.zeros(1),
    np.zeros(1), np.zeros((1, 3)), np.zeros(1), np.zeros(1), np.zeros(1),
)  # fmt: skip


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
        self._active_rows = np.zeros(1, dtype=np.intp)
        self._motion_shape = (3, nv)
        #: What the kept active set answered at the last :meth:`write`, or ``None``.
        self.kept_answer: KeptAnswer | None = None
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
        self._active_rows = np.zeros(size, dtype=np.intp)
        self._state = None  # it holds the set: made again at the next write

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
            answer, motion = np.empty(self._answer_size), np.empty(self._motion_shape)
            joints = self._no_joints if q is None or not here else _contiguous(q)
            refused, outside, k_person, k_table, active = fields_and_assembly(
                state, answer, motion, joints, here, self._term_rows, scale, dt, *tick
            )
            fields.finish(refused != FIELDS_REFUSED)
            if active >= 0:
                rows = self._active_rows[:active].tolist()
                self.kept_answer = KeptAnswer(answer, motion, rows)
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
        kept = (self._kept, self._active_rows)
        state = assembly_state(
            objective, self._box, self._rows, person, table, fixed or _NO_FIELDS, robot, kept
        )
        self._state, self._built_from = state, (person, table, fixed)
        return self._state


def _contiguous(q: FloatArray) -> FloatArray:
    """``q``, or a C-ordered copy of it (the one layout the compiled call takes)."""
    return q if q.flags.c_contiguous else np.ascontiguousarray(q)


__all__ = ["TickAssembly"]
