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

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import mink
import mujoco
import numpy as np
import numpy.typing as npt
import qpsolvers
import scipy.sparse as sp
from mink.tasks import BaseTask

from ..exceptions import ConfigError, SolverError
from .limits import NO_BOUND, EndEffectorMotionLimit, RowBlock, ScaledVelocityLimit
from .tasks import ObjectiveTerm

FloatArray = npt.NDArray[np.float64]

_INF = NO_BOUND


@dataclass(frozen=True)
class SolverSettings:
    r"""How the QP is solved.

    Attributes:
        solver: ``"osqp"`` (persistent workspace, the default), ``"daqp"`` (called
            directly on the dense problem) or any other name in
            ``qpsolvers.available_solvers`` (through qpsolvers, from scratch each tick).
        eps_abs: OSQP absolute tolerance [-]. Loose on purpose: ADMM only has to find
            the active set, which polishing then solves exactly.
        eps_rel: OSQP relative tolerance [-].
        polish: OSQP solution polishing: solves the KKT system of the guessed active
            set, giving the exact optimum when the guess is right.
        kkt_tolerance: A polished answer is accepted when its primal and dual
            residuals are below this (the objective is scaled to order one) [-];
            otherwise the ADMM iterations continue to ``refine_eps`` and polish again.
        refine_eps: OSQP tolerances for that refinement [-].
        check_termination: OSQP checks convergence every this many iterations; the
            problem is small, so checking often pays.
        max_iter: OSQP iteration cap.
        slack_quadratic: :math:`\rho_2`, quadratic slack penalty [1/(m² s²)].
        slack_linear: :math:`\rho_1` for rows of the tracked hand and forearm
            [1/(m s²)]; the objective is scaled by :math:`1/\Delta t^2`
            (:attr:`PsdapfQP.cost_scale`). It is an exact penalty (the slack stays
            zero whenever the hard problem is feasible) while it exceeds every row's
            multiplier: at the default weights the largest we saw was 11
            (``head_turn`` at 0.5 and 1.0 m/s), well below 100.
        slack_linear_predicted: :math:`\rho_1` for rows of the predicted hand;
            lower, because a prediction may be wrong while a measurement is not.
        slack_linear_path: :math:`\rho_1` for rows of the hand's path capsule;
            higher than the hand's own: when the arm cannot keep every bound (a hand
            faster than it, a lost track whose reachable set grows faster than the
            arm can back away), getting out of the hand's way comes first, since
            backing along it is what a hand that keeps coming catches.
        damping: Levenberg-Marquardt damping on the diagonal of :math:`H`, as
            ``mink.build_ik``'s ``damping``.
        osqp_options: Further OSQP settings passed to its ``setup`` (e.g. ``rho``).
    """

    solver: str = "osqp"
    eps_abs: float = 1e-3
    eps_rel: float = 1e-3
    polish: bool = True
    kkt_tolerance: float = 1e-7
    refine_eps: float = 1e-7
    check_termination: int = 5
    max_iter: int = 4000
    slack_quadratic: float = 100.0
    slack_linear: float = 1e4
    slack_linear_predicted: float = 10.0
    slack_linear_path: float = 1e5
    damping: float = 1e-12
    osqp_options: dict[str, float | int | bool] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.solver != "osqp" and self.solver not in qpsolvers.available_solvers:
            raise SolverError(
                f"QP solver {self.solver!r} is not available; installed: "
                f"{', '.join(qpsolvers.available_solvers)}"
            )
        for name in (
            "eps_abs",
            "eps_rel",
            "kkt_tolerance",
            "refine_eps",
            "slack_quadratic",
            "slack_linear",
            "slack_linear_predicted",
            "slack_linear_path",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"SolverSettings.{name} must be > 0, got {value!r}")
        if self.check_termination < 1 or self.max_iter < 1:
            raise ConfigError("SolverSettings.check_termination and max_iter must be >= 1")
        if self.damping < 0.0:
            raise ConfigError("SolverSettings.damping must be >= 0")


class SolveResult(NamedTuple):
    """The outcome of one solve.

    Attributes:
        dq: Joint displacement [rad or m], or ``None`` when the solver failed.
        slack: Slack of each separation row [m] (zeros when none is used).
        status: The solver's status string (``"solved"`` on success).
        iterations: Solver iterations (0 when unknown).
        assembly_us: Time spent assembling the problem, distances included [µs].
        solve_us: Time spent in the solver [µs].
        distances_us: The part of ``assembly_us`` spent on robot–human distances [µs].
    """

    dq: FloatArray | None
    slack: FloatArray
    status: str
    iterations: int
    assembly_us: float
    solve_us: float
    distances_us: float = 0.0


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

        # Dense images of P (upper triangle used) and A; the CSC values are read
        # from them through fixed index maps, so the sparsity never changes.
        self.P = np.zeros((self.nx, self.nx))
        self.q = np.zeros(self.nx)
        self.A = np.zeros((self.m, self.nx))
        self.lower = np.full(self.m, -_INF)
        self.upper = np.full(self.m, _INF)
        self.A[:nv, :nv] = np.eye(nv)
        r0 = nv + self.n_ee
        if k:
            self.A[r0 : r0 + k, nv:] = -np.eye(k)
            self.A[r0 + k :, nv:] = np.eye(k)
            self.lower[r0 + k :] = 0.0
            self.P[nv:, nv:] = self.settings.slack_quadratic * np.eye(k)

        p_mask = np.zeros((self.nx, self.nx), dtype=bool)
        p_mask[:nv, :nv] = np.triu(np.ones((nv, nv), dtype=bool))
        p_mask[nv:, nv:] = np.eye(k, dtype=bool)
        a_mask = self.A != 0.0
        a_mask[nv : nv + self.n_ee, :nv] = True
        a_mask[r0 : r0 + k, :nv] = True
        self._p_mask = p_mask
        self._a_mask = a_mask
        self._hard: _OsqpWorkspace | None = None
        self._elastic: _OsqpWorkspace | None = None
        self.elastic = False
        self.limits_lifted = False
        self.elastic_used = False
        self.distances_us = 0.0
        #: Multipliers of the box, end-effector and separation rows at the last
        #: solution (OSQP only; ``None`` otherwise): non-zero marks an active row.
        self.last_dual: FloatArray | None = None

        simple = {int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)}
        self._simple_joints = model.nq == model.nv and all(int(t) in simple for t in model.jnt_type)
        self._jac_ee = np.zeros((3, nv))
        # Joint ranges per degree of freedom (+-1e30 where unlimited), for the box.
        limit = configuration_limit
        self._q_lower = np.full(nv, -_INF)
        self._q_upper = np.full(nv, _INF)
        if limit.indices.size:
            qpos = self._dof_to_qpos(limit.indices)
            self._q_lower[limit.indices] = limit.lower[qpos]
            self._q_upper[limit.indices] = limit.upper[qpos]
        #: Weight of the range-recovery cost (:meth:`_range_recovery`) [1/rad²].
        self.range_recovery_cost = 10.0
        self._plan_objective()
        self.last_x = np.zeros(self.nx)
        self.solves = 0
        #: Elastic ticks whose DAQP answer failed and the OSQP workspace solved instead.
        self.retries = 0

    # -- assembly -------------------------------------------------------------------

    def assemble(self, configuration: mink.Configuration, dt: float) -> None:
        r"""Fill :attr:`P`, :attr:`q`, :attr:`A`, :attr:`lower`, :attr:`upper` for this tick.

        ``configuration`` must hold the current joints and the person's bodies, with
        kinematics up to date (``Configuration.update``). The objective is mink's
        (:func:`mink.build_ik`) times :attr:`cost_scale` :math:`= 1/\Delta t^2`:
        mink's objective is in [rad²]-sized units per tick (gradients ~1e-6), and
        OSQP's absolute tolerances need it of order one.
        """
        nv = self.nv
        model, data = self.model, configuration.data
        H = self.P[:nv, :nv]
        c = self.q[:nv]
        jac = self._jac_ee
        if self._ee_site >= 0:
            mujoco.mj_jacSite(model, data, jac, None, self._ee_site)
        scale = 1.0 / (dt * dt)
        self.cost_scale = scale
        if self._fast:
            self._objective_fast(configuration, jac, scale, H, c)
        else:
            self._objective_generic(configuration, jac, scale, H, c)

        # Box: joint positions (mink's ConfigurationLimit) and scaled velocities.
        q = data.qpos
        velocity = self.velocity_limit.bound(dt)
        gain = self.configuration_limit.gain
        lo = self.lower[:nv]
        hi = self.upper[:nv]
        self._joint_box(q, velocity, gain, lo, hi)
        self._range_recovery(q, velocity, gain, scale)

        r = nv
        if self.ee_limit is not None:
            b = self.ee_limit.bound(dt)
            self.A[r : r + self.n_ee, :nv] = self.ee_limit.directions @ jac
            self.upper[r : r + self.n_ee] = b if math.isfinite(b) else _INF
            r += self.n_ee
        if self.separation_limits:
            t_rows = time.perf_counter()
            penalties = self.q[nv:]
            penalties[:] = self.settings.slack_linear
            lowest = lowest_measured = math.inf
            offset = 0
            predicted_rows: list[int] = []
            for limit in self.separation_limits:
                count = limit.compute_rows(configuration, dt)
                k = limit.n_rows
                self.A[r + offset : r + offset + k, :nv] = limit.G
                self.upper[r + offset : r + offset + k] = limit.h
                if count:
                    bounds = limit.h[:count].tolist()
                    for i, kind in enumerate(limit.row_kind):
                        if kind == "environment":
                            continue  # never negative (see EnvironmentClearanceLimit)
                        if kind == "path":
                            penalties[offset + i] = self.settings.slack_linear_path
                        elif kind == "predicted":
                            penalties[offset + i] = self.settings.slack_linear_predicted
                            predicted_rows.append(offset + i)
                        lowest = min(lowest, bounds[i])
                        if kind != "predicted":
                            lowest_measured = min(lowest_measured, bounds[i])
                offset += k
            self.distances_us = (time.perf_counter() - t_rows) * 1e6
            # Standing still (dq = 0) is inside the box and the end-effector bound
            # always; it keeps every separation row exactly when all h >= 0. If not,
            # the elastic problem (a slack on every separation row) is solved. When a
            # row of the measured hand or forearm needs it (the person comes in faster
            # than the damper allows, or is inside the bound), physical safety comes
            # first and the psychological limits are lifted too (full URDF joint
            # speeds, no end-effector speed or step bound). A prediction that appears
            # on top of the arm is only an expectation: its rows yield, cheaply, but
            # do not make the arm leap away.
            self.elastic = lowest < 0.0
            self.limits_lifted = lowest_measured < 0.0
            if self.limits_lifted:
                self._joint_box(q, self.velocity_limit.velocity * dt, gain, lo, hi)
                self.upper[nv : nv + self.n_ee] = _INF
            # In the elastic problem a measured body's row may give way (slack) only as
            # far as standing still: s <= max(-h, 0), so G dq <= max(h, 0) and the arm
            # never closes on a body it cannot keep its distance from (it stays still or
            # leaves, ISO/TS 15066's rule at contact). Predicted-hand rows may yield fully.
            caps = self.upper[r + self.n_sep : r + 2 * self.n_sep]
            np.maximum(-self.upper[r : r + self.n_sep], 0.0, out=caps)
            for i in predicted_rows:
                caps[i] = _INF

    def _joint_box(
        self, q: FloatArray, velocity: FloatArray, gain: float, lo: FloatArray, hi: FloatArray
    ) -> None:
        r"""Fill the joint box: positions (mink's ``ConfigurationLimit``) and speeds.

        .. math::

            \operatorname{clip}(k (q_{min} - q), -\bar v \Delta t, 0) \le \Delta q
                \le \operatorname{clip}(k (q_{max} - q), 0, \bar v \Delta t)

        Both ends stay within the velocity limit, and standing still is always in
        the box: a joint read outside its range may not go further out, but is not
        forced back (that would make the QP infeasible against the other rows); the
        range-recovery cost brings it back (:meth:`_range_recovery`).
        """
        np.multiply(self._q_lower - q, gain, out=lo)
        np.clip(lo, -velocity, 0.0, out=lo)
        np.multiply(self._q_upper - q, gain, out=hi)
        np.clip(hi, 0.0, velocity, out=hi)

    def _range_recovery(
        self, q: FloatArray, velocity: FloatArray, gain: float, scale: float
    ) -> None:
        r"""A cost bringing joints read outside their range back, at a bounded speed.

        For each such joint, :math:`\tfrac12 w_r (\Delta q_j - r_j)^2` with
        :math:`r_j = \operatorname{clip}(k (q_{lim} - q_j), \pm \bar v_j \Delta t)`
        towards the violated limit (``range_recovery_cost`` :math:`w_r`, ten times the
        attraction's weight): the joint comes back at most at its (scaled) speed
        limit, as fast as the hard rows allow.
        """
        below = q < self._q_lower
        above = q > self._q_upper
        if not (below.any() or above.any()):
            return
        w = self.range_recovery_cost * scale
        for j in np.flatnonzero(below | above).tolist():
            limit = self._q_lower[j] if below[j] else self._q_upper[j]
            target = min(max(gain * (limit - q[j]), -velocity[j]), velocity[j])
            self.P[j, j] += w
            self.q[j] -= w * target

    def _objective_fast(
        self,
        configuration: mink.Configuration,
        jac: FloatArray,
        scale: float,
        H: FloatArray,
        c: FloatArray,
    ) -> None:
        """Every task adds itself in place (:class:`~qp_psdapf.qp.tasks.ObjectiveTerm`).

        The same numbers as :meth:`_objective_generic` (tested); the terms acting
        through the end-effector site are summed as one 3-vector first.
        """
        H[:] = 0.0
        c[:] = 0.0
        force = self._site_force
        force[:] = 0.0
        for term in self._terms:
            term.add_to_objective(configuration, jac, H, c, force)
        c += force @ jac
        H.flat[:: self.nv + 1] += self.settings.damping
        H *= scale
        c *= scale

    def _objective_generic(
        self,
        configuration: mink.Configuration,
        jac: FloatArray,
        scale: float,
        H: FloatArray,
        c: FloatArray,
    ) -> None:
        """Mink's objective through mink's contract, task by task (any mink task)."""
        nv = self.nv
        H[:] = 0.0
        c[:] = 0.0
        mu_total = 0.0
        for task in self.tasks:
            residual = task.compute_qp_residual(configuration)
            if residual is None:
                H_task, c_task = task.compute_qp_objective(configuration)
                H += H_task
                c += c_task
            else:
                wj, we, mu = residual
                H += wj.T @ wj
                c -= we @ wj
                mu_total += mu
        H.flat[:: nv + 1] += self.settings.damping + mu_total
        H *= scale
        c *= scale

    def _plan_objective(self) -> None:
        """Whether every task can add itself in place (the fast path)."""
        terms = [t for t in self.tasks if isinstance(t, ObjectiveTerm)]
        self._terms = terms
        self._site_force = np.zeros(3)
        self._fast = (
            self._simple_joints
            and len(terms) == len(self.tasks)
            and all(t.site_id in (-1, self._ee_site) for t in terms)
        )

    def _dof_to_qpos(self, dofs: npt.NDArray[np.int_]) -> npt.NDArray[np.int_]:
        cache = getattr(self, "_qpos_of_dof", None)
        if cache is None:
            model = self.model
            cache = np.zeros(model.nv, dtype=int)
            for j in range(model.njnt):
                cache[model.jnt_dofadr[j]] = model.jnt_qposadr[j]
            self._qpos_of_dof = cache
        return np.asarray(cache[dofs])

    # -- the problem as data --------------------------------------------------------

    def problem(self) -> qpsolvers.Problem:
        """The QP this tick solves, as a qpsolvers problem.

        The hard problem (``dq`` only) or, when :attr:`elastic`, the elastic one
        (slack variables after ``dq``). Box rows become bounds, relaxed rows are
        dropped, ``l <= A x`` rows are flipped into ``G x <= h``.
        """
        if not self.elastic:
            return self._hard_problem()
        nv, k = self.nv, self.n_sep
        P = np.triu(self.P) + np.triu(self.P, 1).T
        rows_G, rows_h = [], []
        for i in range(nv, self.m):
            if self.upper[i] < _INF / 2:
                rows_G.append(self.A[i])
                rows_h.append(self.upper[i])
            if self.lower[i] > -_INF / 2:
                rows_G.append(-self.A[i])
                rows_h.append(-self.lower[i])
        lb = np.concatenate([self.lower[:nv], np.zeros(k)])
        ub = np.concatenate([self.upper[:nv], np.full(k, np.inf)])
        G = np.array(rows_G) if rows_G else None
        h = np.array(rows_h) if rows_h else None
        return qpsolvers.Problem(P, self.q.copy(), G, h, None, None, lb, ub)

    def _hard_problem(self) -> qpsolvers.Problem:
        nv = self.nv
        rows = nv + self.n_ee + self.n_sep
        H = np.triu(self.P[:nv, :nv]) + np.triu(self.P[:nv, :nv], 1).T
        keep = [i for i in range(nv, rows) if self.upper[i] < _INF / 2]
        G = self.A[keep, :nv] if keep else None
        h = self.upper[keep] if keep else None
        return qpsolvers.Problem(
            H, self.q[:nv].copy(), G, h, None, None, self.lower[:nv].copy(), self.upper[:nv].copy()
        )

    # -- solving --------------------------------------------------------------------

    @property
    def refinements(self) -> int:
        """How many OSQP answers polishing could not certify, so ADMM went on (all ticks)."""
        return sum(w.refinements for w in (self._hard, self._elastic) if w is not None)

    def solve(self, configuration: mink.Configuration, dt: float) -> SolveResult:
        """Assemble and solve this tick's QP. Never raises on solver failure."""
        t0 = time.perf_counter()
        self.assemble(configuration, dt)
        t1 = time.perf_counter()
        nv = self.nv
        try:
            if self.settings.solver == "osqp":
                x, status, iterations = self._solve_osqp()
            elif self.settings.solver == "daqp":
                self.last_dual = None
                x, status, iterations = self._solve_daqp()
            else:
                self.last_dual = None
                x, status, iterations = self._solve_qpsolvers()
        except Exception as error:  # a back end may raise on a degenerate problem
            x, status, iterations = None, f"error: {type(error).__name__}: {error}", 0
        t2 = time.perf_counter()
        if x is not None and not math.isfinite(sum(x.tolist())):
            x, status = None, "non-finite solution"
        self.solves += 1
        if x is None:
            return SolveResult(
                None,
                np.zeros(self.n_sep),
                status,
                iterations,
                (t1 - t0) * 1e6,
                (t2 - t1) * 1e6,
                self.distances_us,
            )
        self.last_x = x
        return SolveResult(
            x[:nv].copy(),
            np.maximum(x[nv:], 0.0),
            status,
            iterations,
            (t1 - t0) * 1e6,
            (t2 - t1) * 1e6,
            self.distances_us,
        )

    def _solve_osqp(self) -> tuple[FloatArray | None, str, int]:
        """The hard QP when standing still keeps every bound, else the elastic QP.

        When standing still is feasible the exact-penalty slack would be zero anyway,
        so the smaller, better-conditioned hard problem (no slack variables) is
        solved; see :meth:`assemble` for when the elastic one is.
        """
        nv = self.nv
        k = self.n_sep
        r0 = nv + self.n_ee
        if not self.elastic:
            if self._hard is None:
                self._hard = _OsqpWorkspace(
                    self, nv, r0 + k, self._hard_p_mask(), self._hard_a_mask(), anchor=True
                )
            x, status, iterations = self._hard.solve()
            if x is not None:
                self.elastic_used = False
                self.last_dual = self._hard.dual
                return np.concatenate([x, np.zeros(k)]), status, iterations
        # The elastic problem comes with emergencies (a hand inside its bound, a lost
        # track), where an exact answer matters most and its exact-penalty slacks make
        # ADMM crawl: DAQP's active-set method solves it exactly in microseconds. The
        # persistent OSQP workspace is the fallback.
        self.elastic_used = True
        self.last_dual = None
        x, status, iterations = self._solve_daqp(elastic=True)
        if x is not None:
            return x, f"{status} (daqp, elastic)", iterations
        self.retries += 1
        if self._elastic is None:
            self._elastic = _OsqpWorkspace(self, self.nx, self.m, self._p_mask, self._a_mask)
        result = self._elastic.solve()
        dual = self._elastic.dual
        self.last_dual = None if dual is None else dual[: nv + self.n_ee + k]
        return result[0], f"{result[1]} (daqp: {status})", result[2]

    def _hard_p_mask(self) -> npt.NDArray[np.bool_]:
        return self._p_mask[: self.nv, : self.nv]

    def _hard_a_mask(self) -> npt.NDArray[np.bool_]:
        return self._a_mask[: self.nv + self.n_ee + self.n_sep, : self.nv]

    def _solve_daqp(self, elastic: bool | None = None) -> tuple[FloatArray | None, str, int]:
        """DAQP's dual active-set method, called directly on the dense problem.

        Same problem as OSQP's (hard or elastic); DAQP is exact and, for a problem
        this small, faster than any first-order method. Called through its own
        Python API rather than qpsolvers to skip the conversions.
        """
        import daqp

        nv, k = self.nv, self.n_sep
        rows = nv + self.n_ee + k
        elastic = self.elastic if elastic is None else elastic
        n = self.nx if elastic else nv
        H = np.triu(self.P[:n, :n])
        H = H + np.triu(H, 1).T
        if elastic:
            A = self.A[nv : self.m, :n]
            upper = np.concatenate([self.upper[:nv], np.full(k, _INF), self.upper[nv : self.m]])
            lower = np.concatenate([self.lower[:nv], np.zeros(k), self.lower[nv : self.m]])
        else:
            A = self.A[nv:rows, :n]
            upper = np.concatenate([self.upper[:nv], self.upper[nv:rows]])
            lower = np.concatenate([self.lower[:nv], self.lower[nv:rows]])
        x, _, exitflag, info = daqp.solve(
            H,
            self.q[:n].copy(),
            np.ascontiguousarray(A),
            upper,
            lower,
            np.zeros(len(upper), dtype=np.int32),
        )
        iterations = int(info.get("iterations", 0)) if isinstance(info, dict) else 0
        if exitflag < 1:
            return None, f"daqp exit flag {exitflag}", iterations
        x = np.asarray(x, dtype=float)
        if not elastic:
            x = np.concatenate([x, np.zeros(k)])
        self.elastic_used = elastic
        return x, "solved", iterations

    def _solve_qpsolvers(self) -> tuple[FloatArray | None, str, int]:
        problem = self.problem()
        solution = qpsolvers.solve_problem(problem, solver=self.settings.solver)
        if not solution.found or solution.x is None:
            return None, "not found", 0
        x = np.asarray(solution.x, dtype=float)
        if not self.elastic:
            x = np.concatenate([x, np.zeros(self.n_sep)])
        self.elastic_used = self.elastic
        return x, "solved", 0


class _OsqpWorkspace:
    r"""One OSQP workspace over the top-left block of a :class:`PsdapfQP`'s data.

    Its sparsity is fixed at construction (from the masks); each :meth:`solve`
    copies the current values in through fixed index maps and warm-starts from the
    previous solution.

    With ``anchor``, one decoupled variable :math:`z` is appended,
    :math:`\min \tfrac12 z^2 - z` s.t. :math:`z \le 0`: its constraint is always active
    (multiplier 1), so OSQP's solution polishing always has an active set to work
    on. Without it, OSQP prints "Polishing not needed" to stdout from C on every
    tick at which no constraint is active.
    """

    _SOLVED = (1, 2)  # OSQP_SOLVED, OSQP_SOLVED_INACCURATE

    def __init__(
        self,
        qp: PsdapfQP,
        n: int,
        m: int,
        p_mask: npt.NDArray[np.bool_],
        a_mask: npt.NDArray[np.bool_],
        anchor: bool = False,
    ) -> None:
        import osqp

        self.qp = qp
        self.n = n
        self.m = m
        self.anchor = anchor
        extra = 1 if anchor else 0
        self._q = np.zeros(n + extra)
        self._lower = np.zeros(m + extra)
        self._upper = np.zeros(m + extra)
        if anchor:
            self._q[n] = -1.0
            self._lower[m] = -_INF
            self._upper[m] = 0.0
        p_full = np.zeros((n + extra, n + extra), dtype=bool)
        p_full[:n, :n] = p_mask
        a_full = np.zeros((m + extra, n + extra), dtype=bool)
        a_full[:m, :n] = a_mask
        if anchor:
            p_full[n, n] = True
            a_full[m, n] = True
        p_csc = sp.csc_matrix(p_full.astype(float))
        a_csc = sp.csc_matrix(a_full.astype(float))
        # Index maps read the qp's dense images; the anchor's entries (value 1) are
        # read from a one-element array appended behind them.
        self._p_index = _csc_index(p_csc)
        self._a_index = _csc_index(a_csc)
        self._p_anchor = self._p_index[0] == n
        self._a_anchor = self._a_index[0] == m
        self._px = np.ones(len(self._p_index[0]))
        self._ax = np.ones(len(self._a_index[0]))
        self._p_keep = (self._p_index[0][~self._p_anchor], self._p_index[1][~self._p_anchor])
        self._a_keep = (self._a_index[0][~self._a_anchor], self._a_index[1][~self._a_anchor])
        self._load()
        p_csc.data = self._px.copy()
        a_csc.data = self._ax.copy()
        s = qp.settings
        solver = osqp.OSQP()
        solver.setup(
            P=p_csc,
            q=self._q.copy(),
            A=a_csc,
            l=self._lower.copy(),
            u=self._upper.copy(),
            verbose=False,
            eps_abs=s.eps_abs,
            eps_rel=s.eps_rel,
            polishing=s.polish,
            warm_starting=True,
            check_termination=s.check_termination,
            max_iter=s.max_iter,
            **s.osqp_options,
        )
        self.solver = solver
        # The raw workspace skips the Python wrapper's per-call bookkeeping (tens of
        # µs); fall back to the public interface if a future osqp lacks it.
        raw = getattr(solver, "_solver", None)
        needed = ("update_data_vec", "update_data_mat", "solve", "info", "solution")
        self._raw = raw if raw is not None and all(hasattr(raw, a) for a in needed) else None
        self._fresh = True
        self.refinements = 0
        self.dual: FloatArray | None = None

    def _load(self) -> None:
        """Copy the qp's current values into this workspace's arrays."""
        qp, n, m = self.qp, self.n, self.m
        self._q[:n] = qp.q[:n]
        self._lower[:m] = qp.lower[:m]
        self._upper[:m] = qp.upper[:m]
        if self.anchor:
            self._px[~self._p_anchor] = qp.P[self._p_keep]
            self._ax[~self._a_anchor] = qp.A[self._a_keep]
        else:
            self._px = qp.P[self._p_index]
            self._ax = qp.A[self._a_index]

    def solve(self) -> tuple[FloatArray | None, str, int]:
        raw = self._raw
        if not self._fresh:
            self._load()
            q, lower, upper, px, ax = self._q, self._lower, self._upper, self._px, self._ax
            if raw is not None:
                raw.update_data_vec(q=q, l=lower, u=upper)
                raw.update_data_mat(P_x=px, P_i=None, A_x=ax, A_i=None)
            else:
                self.solver.update(q=q, l=lower, u=upper, Px=px, Ax=ax)
        self._fresh = False
        x, status_val, status, iterations, exact = self._run()
        if not exact and status_val in self._SOLVED and self.qp.settings.polish:
            # Polishing did not certify this answer: tighten the tolerances, finish
            # the ADMM iterations from where they stopped, and restore them.
            s = self.qp.settings
            self.solver.update_settings(eps_abs=s.refine_eps, eps_rel=s.refine_eps)
            x, status_val, status, more, exact = self._run()
            iterations += more
            self.solver.update_settings(eps_abs=s.eps_abs, eps_rel=s.eps_rel)
            self.refinements += 1
        if status_val not in self._SOLVED:
            self.dual = None
            return None, str(status), int(iterations)
        raw = self._raw
        y = raw.solution.y if raw is not None else self.solver.solve(raise_error=False).y
        self.dual = np.array(y[: self.m], dtype=float)
        return np.array(x[: self.n], dtype=float), str(status), int(iterations)

    def _run(self) -> tuple[FloatArray, int, str, int, bool]:
        """One OSQP solve; ``exact`` when polishing produced a KKT point."""
        raw = self._raw
        if raw is not None:
            raw.solve()
            info = raw.info
            x = raw.solution.x
        else:
            result = self.solver.solve(raise_error=False)
            info, x = result.info, result.x
        tol = self.qp.settings.kkt_tolerance
        exact = info.status_polish == 1 and info.prim_res <= tol and info.dual_res <= tol
        return x, int(info.status_val), str(info.status), int(info.iter), bool(exact)


def _csc_index(matrix: sp.csc_matrix) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """(row, column) of every stored entry of a CSC matrix, in storage order."""
    rows = matrix.indices.astype(np.intp)
    cols = np.repeat(np.arange(matrix.shape[1], dtype=np.intp), np.diff(matrix.indptr))
    return rows, cols
