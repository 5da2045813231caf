r"""The controller's QP, assembled from mink tasks and limits, solved by a persistent OSQP.

Unknowns: the joint displacement :math:`\Delta q \in \mathbb{R}^{n_v}` of one
tick and one slack :math:`s_k \ge 0` per separation row:

.. math::

    \min_{\Delta q, s}\ & \tfrac12 \Delta q^\top H \Delta q + c^\top \Delta q
        + \sum_k \left(\tfrac12 \rho_2 s_k^2 + \rho_{1,k} s_k\right) \\
    \text{s.t.}\ & \underline{b} \le \Delta q \le \overline{b}
        && \text{(joint positions and scaled velocities, fused)} \\
    & U J_p \Delta q \le b_{ee} && \text{(end-effector speed and step)} \\
    & G_{sep} \Delta q - s \le h_{sep}, \quad s \ge 0 && \text{(hand separation)}

:math:`(H, c)` is exactly what ``mink.build_ik`` assembles from the same tasks
(tested); the linear slack penalty :math:`\rho_1` is an exact penalty, so the
slack stays zero whenever some motion keeps every bound.

The problem has the same rows every tick (inactive separation rows are relaxed to
``G = 0, h = +inf``, not removed), so one OSQP workspace lives as long as the
solver: each tick updates its matrices' values and vectors in place, warm-starts
from the previous solution, and checks termination every few iterations. Any
other qpsolvers back end can be selected by name; it is then called from scratch
each tick on the same problem (:meth:`PsdapfQP.problem`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import mink
import mujoco
import numpy as np
import numpy.typing as npt
import qpsolvers
from mink.tasks import BaseTask

from .daqp_problem import DaqpProblem
from .dense_problem import as_qpsolvers_problem, dense_images, solve_with_qpsolvers
from .joint_box import JointBox
from .limits import (
    NO_BOUND,
    EndEffectorMotionLimit,
    EnvironmentClearanceLimit,
    HumanSeparationLimit,
    RowBlock,
    ScaledVelocityLimit,
)
from .objective import Objective
from .osqp_workspace import OsqpWorkspace
from .row_stack import RowStack
from .solver_settings import SolveResult, SolverSettings
from .tick_assembly import TickAssembly
from .tick_fields import TickFields

FloatArray = npt.NDArray[np.float64]


class PsdapfQP:
    """The QP of one controller: its tasks, its limits and a persistent solver.

    Args:
        model: MuJoCo model (``nv`` unknowns).
        tasks: Cost terms (mink tasks).
        configuration_limit: mink's joint position limit (fused into the box).
        velocity_limit: Scaled joint velocity limit (fused into the box).
        ee_limit: End-effector speed and step bound, or ``None``.
        separation_limits: Row blocks (:class:`~qp_psdapf.qp.limits.RowBlock`: the
            person, the table), stacked in this order; each row gets a slack in the
            elastic problem, weighted by its kind.
        settings: Solver settings.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        tasks: Sequence[BaseTask],
        configuration_limit: mink.ConfigurationLimit,
        velocity_limit: ScaledVelocityLimit,
        ee_limit: EndEffectorMotionLimit | None = None,
        separation_limits: Sequence[RowBlock] = (),
        settings: SolverSettings | None = None,
    ) -> None:
        self.model = model
        self.tasks = list(tasks)
        self.configuration_limit = configuration_limit
        self.velocity_limit = velocity_limit
        self.ee_limit = ee_limit
        self.separation_limits = list(separation_limits)
        self.settings = settings or SolverSettings()

        nv = model.nv
        self.nv = nv
        self.n_ee = len(ee_limit.directions) if ee_limit is not None else 0
        self.n_sep = sum(limit.n_rows for limit in self.separation_limits)
        k = self.n_sep
        self.nx = nv + k
        self.m = nv + self.n_ee + 2 * k
        self._ee_site = ee_limit.site_id if ee_limit is not None else -1

        images = dense_images(nv, self.n_ee, k, self.settings.slack_quadratic)
        self.P, self.q, self.A, self.lower, self.upper, self._p_mask, self._a_mask = images
        self._H, self._c = self.P[:nv, :nv], self.q[:nv]  # views: the objective's
        #: The joint box of this tick :math:`[\underline{b}, \overline{b}]` (views).
        self.box_lower, self.box_upper = self.lower[:nv], self.upper[:nv]
        #: :meth:`assemble`'s one compiled call (:meth:`compile_assembly`), or ``None``.
        self.assembly: TickAssembly | None = None
        self._hard: OsqpWorkspace | None = None
        self._elastic: OsqpWorkspace | None = None
        if self.settings.solver == "osqp" and k:
            # The elastic fallback (DAQP failed in an emergency), built now, not then.
            self._elastic = OsqpWorkspace(
                self, self.nx, self.m, self._p_mask, self._a_mask, ahead=True
            )
        self.elastic = self.limits_lifted = self.elastic_used = False
        self.distances_us = 0.0
        #: Multipliers of the box, end-effector and separation rows at the last
        #: solution (OSQP and DAQP; ``None`` for other back ends): non-zero marks an
        #: active row.
        self.last_dual: FloatArray | None = None

        simple = {int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)}
        self._simple_joints = model.nq == model.nv and all(int(t) in simple for t in model.jnt_type)
        self._jac_ee = np.zeros((3, nv))
        self.joint_box = JointBox(model, configuration_limit)
        #: DAQP's compact problem of this tick (:mod:`~qp_psdapf.qp.daqp_problem`).
        s = self.settings
        keep = s.solver == "daqp" and s.keep_active_set
        self.daqp_problem = DaqpProblem(nv, self.n_ee, self.n_sep, keep, s.kkt_tolerance)
        self.daqp_problem.warm_up(self.P, self.q, self.A, self.lower, self.upper)
        self.objective = Objective(tasks, self._ee_site, self._simple_joints, s.damping, nv)
        self._solution = np.zeros(self.nx)
        self._no_slack = np.zeros(k)
        self._no_slack.setflags(write=False)
        #: The stacked rows' kinds, slack weights and lowest bounds.
        self.stack = RowStack.of(
            self.q[nv:], s.slack_linear, s.slack_linear_predicted, s.slack_linear_path
        )
        self.solves = 0
        #: Ticks the chosen back end did not solve and another did: elastic ticks whose
        #: DAQP answer failed (the OSQP workspace then), or a qpsolvers back end's (DAQP).
        self.retries = 0
        #: Hard ticks OSQP left unfinished (its ``admm_budget``, or uncertified), DAQP solved.
        self.exact_answers = 0
        #: Ticks DAQP solved only at ``daqp_retry_primal_tol``.
        self.daqp_retries = 0

    # -- assembly -------------------------------------------------------------------

    def assemble(
        self, configuration: mink.Configuration, dt: float, joints: FloatArray | None = None
    ) -> None:
        r"""Fill :attr:`P`, :attr:`q`, :attr:`A`, :attr:`lower`, :attr:`upper` for this tick.

        ``configuration`` must hold the current joints, with kinematics up to date
        (``Configuration.update``), or is updated to ``joints`` first (in the
        assembly's compiled call when there is one). The objective is mink's
        (:func:`mink.build_ik`) times :attr:`cost_scale` :math:`= 1/\Delta t^2`:
        mink's objective is in [rad²]-sized units per tick (gradients ~1e-6), and
        OSQP's absolute tolerances need it of order one.
        """
        nv = self.nv
        model, data = self.model, configuration.data
        H, c = self._H, self._c
        jac = self._jac_ee
        scale = 1.0 / (dt * dt)
        self.cost_scale = scale
        if joints is not None and self.assembly is None:
            configuration.update(joints)
            joints = None
        if joints is None and self._ee_site >= 0:  # the kinematics done: the Jacobian
            mujoco.mj_jacSite(model, data, jac, None, self._ee_site)
        if self.assembly is not None:
            t_rows = time.perf_counter()
            if self.assembly.write(configuration, scale, dt, joints):  # (and kinematics)
                self.distances_us = (time.perf_counter() - t_rows) * 1e6
                self._read_lowest()
                return
        self.objective.write(configuration, jac, scale, H, c)

        # Box: joint positions (mink's ConfigurationLimit) and scaled velocities.
        q = data.qpos
        speeds = self.velocity_limit
        lo, hi = self.box_lower, self.box_upper
        self.joint_box.write(q, speeds.velocity, speeds.scale * dt, lo, hi)
        if self.joint_box.out_of_range:
            self.joint_box.add_recovery(q, speeds.bound(dt), scale, self.P, self.q)

        r = nv
        if self.ee_limit is not None:
            self.ee_limit.write_rows(jac, dt, self.A, self.upper, r)
            r += self.n_ee
        if self.separation_limits:
            t_rows = time.perf_counter()
            blocks = self.separation_limits
            self.stack.write_blocks(blocks, configuration, dt, self.A, self.upper, r)
            self.distances_us = (time.perf_counter() - t_rows) * 1e6
            if self._read_lowest():  # the caps start past these rows
                self.joint_box.write(q, speeds.velocity, dt, lo, hi)
                self.upper[nv : nv + self.n_ee] = NO_BOUND

    def _read_lowest(self) -> bool:
        """Whether the limits are lifted, the problem elastic (:class:`RowStack`'s)."""
        self.elastic, self.limits_lifted = self.stack.elastic_and_lifted()
        return self.limits_lifted

    def compile_assembly(
        self, person: HumanSeparationLimit, environment: EnvironmentClearanceLimit,
        fields: TickFields | None = None,
    ) -> bool:  # fmt: skip
        """Whether :meth:`assemble` makes one compiled call (:class:`TickAssembly`) from now on.

        It does (the same numbers) for the blocks ``person`` then ``environment``, an
        end-effector bound and compiled task rows; else it goes on block by block. The
        ``fields`` then run in it, before the rows (:meth:`TickAssembly.write`).
        """
        ee, objective = self.ee_limit, self.objective
        if self.separation_limits != [person, environment] or ee is None or not objective.rows:
            return False
        self.assembly = TickAssembly(
            (self.P, self.q, self.A, self.lower, self.upper), self._jac_ee, objective,
            self.joint_box, self.velocity_limit, ee, person, environment, self.stack, fields,
            self.model,
        )  # fmt: skip
        self._keep_in_assembly()
        return True

    def _keep_in_assembly(self) -> None:
        """The hard problem's kept active set tried in the assembly's call (OSQP's once built)."""
        images, solver = (self.P, self.q, self.A, self.lower, self.upper), self.settings.solver
        if self.assembly is not None and (solver == "daqp" or self._hard is not None):
            kept = self.daqp_problem.kept_set(images) if self._hard is None else self._hard.kept_set
            self.assembly.keep(kept, 2 * self.nv + self.n_ee + self.n_sep)

    def problem(self) -> qpsolvers.Problem:
        """The QP this tick solves, as a qpsolvers problem (:func:`as_qpsolvers_problem`)."""
        return as_qpsolvers_problem(
            self.P, self.q, self.A, self.lower, self.upper, self.nv, self.n_ee, self.n_sep,
            self.elastic,
        )  # fmt: skip

    # -- solving --------------------------------------------------------------------

    @property
    def refinements(self) -> int:
        """OSQP answers ADMM went on to ``refine_eps`` for (hard ticks: DAQP failed them too)."""
        return sum(w.refinements for w in (self._hard, self._elastic) if w is not None)

    @property
    def kept_active_sets(self) -> int:
        """Hard ticks the last active set answered, no solver run (``keep_active_set``)."""
        hard = 0 if self._hard is None else self._hard.kept_active_sets
        return hard + self.daqp_problem.kept_active_sets

    def solve(
        self, configuration: mink.Configuration, dt: float, joints: FloatArray | None = None
    ) -> SolveResult:
        """Assemble (:meth:`assemble`) and solve this tick's QP. Never raises on solver failure."""
        t0 = time.perf_counter()
        self.assemble(configuration, dt, joints)
        t1 = time.perf_counter()
        nv = self.nv
        kept = None if self.assembly is None else self.assembly.kept_answer
        try:
            if kept is not None:
                x, status, iterations = self._took_kept(kept.answer)
            elif self.settings.solver == "osqp":
                x, status, iterations = self._solve_osqp()
            else:
                self.last_dual = None
                daqp = self.settings.solver == "daqp"
                x, status, iterations = self._solve_daqp() if daqp else self._solve_qpsolvers()
        except Exception as error:  # a back end may raise on a degenerate problem
            x, status, iterations = None, f"error: {type(error).__name__}: {error}", 0
        t2 = time.perf_counter()
        if x is not None and not math.isfinite(sum(x.tolist())):
            x, status = None, "non-finite solution"
        self.solves += 1
        assembly_us, solve_us = (t1 - t0) * 1e6, (t2 - t1) * 1e6
        if x is None:
            us = (assembly_us, solve_us, self.distances_us)
            return SolveResult(None, np.zeros(self.n_sep), status, iterations, *us)
        # The back ends hand out fresh arrays: the solution is not copied again. The
        # hard problem's solution has no slacks (``nv`` long).
        self._solution = x
        slack = np.maximum(x[nv:], 0.0) if x.shape[0] > nv else self._no_slack
        found = () if kept is None else (kept.motion, kept.active_rows)  # with the answer
        return SolveResult(
            x[:nv], slack, status, iterations, assembly_us, solve_us, self.distances_us, *found
        )

    @property
    def last_x(self) -> FloatArray:
        r"""The last solution :math:`(\Delta q, s)` (zero slacks for the hard problem)."""
        x = self._solution
        return x if x.shape[0] == self.nx else np.concatenate([x, np.zeros(self.n_sep)])

    def _took_kept(self, answer: FloatArray) -> tuple[FloatArray | None, str, int]:
        """The assembly's call's answer on the kept active set, taken as the solver's."""
        x, y = answer[: self.nv], answer[self.nv :]
        if self._hard is not None:
            self._hard.took_kept(y)
        else:
            self.daqp_problem.took_kept()
        self.elastic_used, self.last_dual = False, y
        return x, "solved", 0

    def _solve_osqp(self) -> tuple[FloatArray | None, str, int]:
        """The hard QP when standing still keeps every bound, else the elastic QP.

        Standing still feasible, the exact-penalty slack would be zero anyway: the
        smaller, better-conditioned hard problem (no slacks) is solved (:meth:`assemble`).
        """
        nv, k = self.nv, self.n_sep
        if not self.elastic:
            hard = self._hard or self._hard_workspace()
            x, status, iterations = hard.solve(refine=False)
            if hard.unfinished:
                # Out of its ADMM budget, or not polished into an optimum (a hand coming at
                # the arm changes the active set fastest): DAQP solves the same problem
                # exactly (SolverSettings.admm_budget); ADMM's refinement if DAQP fails.
                answer = self._solve_daqp(elastic=False)
                if answer[0] is not None:
                    self.exact_answers += 1
                    if self.last_dual is not None:  # the next tick starts from it
                        hard.warm_start(answer[0], self.last_dual)
                    return answer[0], f"{answer[1]} (daqp; osqp: {status})", answer[2]
                x, status, more = hard.refine()
                iterations += more
            if x is not None:
                self.elastic_used = False
                self.last_dual = hard.dual
                return x, status, iterations
        # The elastic problem comes with emergencies (a hand inside its bound, a lost
        # track), where an exact answer matters most and exact-penalty slacks make ADMM
        # crawl: DAQP solves it exactly in microseconds; the OSQP workspace falls back.
        self.elastic_used = True
        self.last_dual = None
        x, status, iterations = self._solve_daqp(elastic=True)
        if x is not None:
            return x, f"{status} (daqp, elastic)", iterations
        self.retries += 1
        if self._elastic is None:
            self._elastic = OsqpWorkspace(self, self.nx, self.m, self._p_mask, self._a_mask)
        result = self._elastic.solve()
        dual = self._elastic.dual
        self.last_dual = None if dual is None else dual[: nv + self.n_ee + k]
        return result[0], f"{result[1]} (daqp: {status})", result[2]

    def _hard_workspace(self) -> OsqpWorkspace:
        """The hard problem's workspace (no slacks), built at its first use."""
        if self._hard is None:
            nv, rows = self.nv, self.nv + self.n_ee + self.n_sep
            self._hard = OsqpWorkspace(
                self, nv, rows, self._p_mask[:nv, :nv], self._a_mask[:rows, :nv], anchor=True,
                dense_polish=True, max_iter=self.settings.admm_budget, warm=True,
            )  # fmt: skip
            self._keep_in_assembly()
        return self._hard

    def _solve_daqp(self, elastic: bool | None = None) -> tuple[FloatArray | None, str, int]:
        """DAQP's dual active-set method, called directly on the dense problem.

        Same problem as OSQP's (hard or elastic), without the rows and slacks that
        cannot change its minimiser (:mod:`~qp_psdapf.qp.daqp_problem`), exact and, this
        small, faster than any first-order method; through its own Python API (no
        conversions). Under DAQP, the last hard answer's active set is tried first.
        """
        elastic = self.elastic if elastic is None else elastic
        images = (self.P, self.q, self.A, self.lower, self.upper)
        answer = self.daqp_problem.answer(images, elastic, self.settings.daqp_retry_primal_tol)
        if answer.x is None:
            return None, answer.status, answer.iterations
        if answer.retried:
            self.daqp_retries += 1
        self.elastic_used = elastic
        self.last_dual = answer.row_multipliers
        return answer.x, answer.status, answer.iterations

    def _solve_qpsolvers(self) -> tuple[FloatArray | None, str, int]:
        """Another qpsolvers back end, from scratch; DAQP's answer when it finds none.

        A back end may fail where DAQP does not (quadprog's dual method on the elastic
        problem, whose bounds are degenerate when a slack is capped at zero): the tick
        then takes DAQP's exact answer to the same problem, not the retreat.
        """
        name = self.settings.solver
        x_found, status = solve_with_qpsolvers(self.problem(), name, self.settings.backend_options)
        if x_found is not None:
            self.elastic_used = self.elastic
            return x_found, "solved", 0
        self.retries += 1
        x, daqp_status, iterations = self._solve_daqp()
        return x, f"{daqp_status} (daqp; {name}: {status})", iterations


__all__ = ["PsdapfQP", "SolveResult", "SolverSettings"]
