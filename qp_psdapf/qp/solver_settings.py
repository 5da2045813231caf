"""How the controller's QP is solved, and what one solve returns."""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt
import qpsolvers

from ..core.exceptions import ConfigError, SolverError
from ..core.vectors import check_count

FloatArray = npt.NDArray[np.float64]


#: Tolerances asked of the qpsolvers back ends known here [-] (their option names).
_TIGHT_TOLERANCES: dict[str, dict[str, float | int | bool]] = {
    "proxqp": {"eps_abs": 1e-9, "eps_rel": 0.0},
    "clarabel": {"tol_feas": 1e-9, "tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9},
}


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
        polish: Solution polishing. The KKT system of the active set ADMM guessed is
            solved exactly, giving the exact optimum when the guess is right: on the
            dense problem for the hard QP (:mod:`~qp_psdapf.qp.active_set_polish`,
            which also checks the multipliers' signs), by OSQP for the elastic one.
        kkt_tolerance: A polished answer is accepted when its primal and dual
            residuals are below this (the objective is scaled to order one) [-];
            otherwise the hard QP goes to DAQP (``admm_budget``), and the ADMM
            iterations continue to ``refine_eps`` only if DAQP fails too (the elastic
            workspace: at once), polishing again.
        refine_eps: OSQP tolerances for that refinement [-].
        daqp_retry_primal_tol: DAQP's primal feasibility tolerance for a second try
            when it reports a problem infeasible (or fails otherwise) [m, the rows'
            units]. The elastic problem is feasible by construction (standing still,
            each slack at its cap), but its caps make that point a degenerate vertex
            on which DAQP, at its default 1e-6, can report infeasibility; at 1e-5 it
            solves most of them, and 10 µm on a separation row is far inside the
            bound's margins (and tighter than the OSQP workspace tried next). An
            elastic problem it fails too (an arm cornered with its shoulder at its
            limits, 13 rows and caps binding at once) is tried a third time with each
            cap raised by this much: a gap may then close by 10 µm in the tick.
        check_termination: OSQP checks convergence every this many iterations in the
            hard problem's workspace, warm-started each tick (the elastic workspace
            and a refinement, which start from far, check every 5 with OSQP's own
            relaxation and step adaptation). 1: from the last tick's answer and
            without over-relaxation, ADMM has found the active set after one
            iteration at most ticks, and polishing makes the answer exact.
        alpha: OSQP's relaxation parameter :math:`\alpha \in (0, 2)` in the hard
            problem's workspace [-]. OSQP's default of 1.6 over-relaxes, which speeds
            ADMM from a cold start; from the last tick's solution it overshoots. On
            the benchmark's stream of 3000 ticks ADMM took 9.3 iterations a tick at
            the mean with 1.6 and a check every 5, 1.1 with 1.0 and a check every
            iteration, with the same polished answers to the bit and no more ticks
            left to DAQP.
        adaptive_rho_interval: OSQP adapts its step :math:`\rho` every this many ADMM
            iterations [-]. Above ``admm_budget``, so a hard tick's ADMM runs at the
            step of the setup; a long solve (a refinement, the elastic workspace)
            adapts it, and the workspace sets it back afterwards. A step adapted in one
            solve and kept slowed the warm starts of the ticks after it (on the strike
            suite's 56 strikes of seed 0, 4 ADMM iterations a hard tick at the median
            with OSQP's interval of 50 and a budget of 50, against 1).
        scaling: OSQP's Ruiz equilibration iterations. OSQP redoes them at every
            matrix update, each tick; the objective is already scaled to order one
            (:attr:`PsdapfQP.cost_scale`), so one is enough: at OSQP's default of 10
            they were a fifth of the solve (55 against 44 µs median on the
            benchmark's stream), and the polished answers agree to 1e-9.
        keep_active_set: Try the last tick's active set before ADMM, in the hard
            problem's workspace (:mod:`~qp_psdapf.qp.osqp_tick`). The rows that bind
            rarely change from one tick to the next: when the equality problem of last
            tick's active rows has a KKT point (to ``kkt_tolerance``, multipliers'
            signs checked), that is this tick's optimum, and OSQP does not run; else
            OSQP solves, warm-started from that last answer. ``False``: OSQP every tick.
            Under ``solver = "daqp"``, likewise before DAQP.
        max_iter: OSQP iteration cap.
        admm_budget: ADMM iterations the hard QP gets per tick [-] (it needs 1 at the
            median). Its problem goes to DAQP when ADMM has not converged by then, or
            its answer cannot be polished into an optimum: DAQP's exact active-set
            method, on the same dense problem, in microseconds. Only if DAQP fails
            does ADMM go on, to ``max_iter`` and ``refine_eps``. On the strike suite's
            ticks it bounded the solve's tail: an uncertified tick took 0.5 ms at the
            median and 4.8 ms at worst when ADMM refined it. On those 56 strikes,
            the hard ticks ADMM had not finished by 20 iterations it had not by 50
            either, and the solve's p99 was 234 µs with 10 against 360 µs with 50.
            3: with the last tick's active set tried first (``keep_active_set``),
            OSQP runs where the binding rows change; on those strikes the 479 hard
            ticks it answered took 3 iterations at most (the same 479, and 1467
            DAQP answers, with a budget of 3 or 10), on 40 random episodes the 128
            it answered 2 at most, and the DAQP-answered ticks' solve took 108
            against 130 µs at the median.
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
        qpsolvers_options: Settings passed to another qpsolvers back end's solve, over
            the tight tolerances asked of those known (:attr:`backend_options`); tried
            on a one-variable QP here, so that settings it rejects raise ConfigError.
    """

    solver: str = "osqp"
    eps_abs: float = 1e-3
    eps_rel: float = 1e-3
    polish: bool = True
    kkt_tolerance: float = 1e-7
    refine_eps: float = 1e-7
    daqp_retry_primal_tol: float = 1e-5
    check_termination: int = 1
    alpha: float = 1.0
    adaptive_rho_interval: int = 25
    scaling: int = 1
    keep_active_set: bool = True
    max_iter: int = 4000
    admm_budget: int = 3
    slack_quadratic: float = 100.0
    slack_linear: float = 1e4
    slack_linear_predicted: float = 10.0
    slack_linear_path: float = 1e5
    damping: float = 1e-12
    osqp_options: dict[str, float | int | bool] = dataclasses.field(default_factory=dict)
    qpsolvers_options: dict[str, float | int | bool] = dataclasses.field(default_factory=dict)

    @property
    def backend_options(self) -> dict[str, float | int | bool]:
        """The settings of a back end other than OSQP and DAQP: tolerances, ``qpsolvers_options``.

        A separation row must hold to the solver's tolerance: the back ends' defaults
        (1e-5 for ProxQP) would let it slip by micrometres, so the ones known here are
        asked for 1e-9.
        """
        return {**_TIGHT_TOLERANCES.get(self.solver, {}), **self.qpsolvers_options}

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
            "daqp_retry_primal_tol",
            "slack_quadratic",
            "slack_linear",
            "slack_linear_predicted",
            "slack_linear_path",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"SolverSettings.{name} must be > 0, got {value!r}")
        # OSQP takes these as integers: a float failed at its setup, not here.
        check_count("SolverSettings.scaling", self.scaling, 0, 1000)
        check_count("SolverSettings.check_termination", self.check_termination, 1, 10**6)
        if not (math.isfinite(self.alpha) and 0.0 < self.alpha < 2.0):
            raise ConfigError(f"SolverSettings.alpha must be in (0, 2), got {self.alpha!r}")
        check_count("SolverSettings.max_iter", self.max_iter, 1, 10**8)
        check_count("SolverSettings.admm_budget", self.admm_budget, 1, 10**8)
        check_count("SolverSettings.adaptive_rho_interval", self.adaptive_rho_interval, 1, 10**8)
        if not (math.isfinite(self.damping) and self.damping >= 0.0):
            # A NaN made every tick's objective NaN: every tick a fall-back.
            raise ConfigError(f"SolverSettings.damping must be >= 0, got {self.damping!r}")
        if self.solver not in ("osqp", "daqp"):
            self._check_backend_options()

    def _check_backend_options(self) -> None:
        """A one-variable QP through the back end: settings it rejects fail here, not each tick."""
        problem = qpsolvers.Problem(np.eye(1), np.zeros(1), lb=-np.ones(1), ub=np.ones(1))
        options: dict[str, Any] = self.backend_options
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # qpsolvers' dense-to-sparse notices
                qpsolvers.solve_problem(problem, solver=self.solver, **options)
        except Exception as error:  # each back end rejects settings its own way
            raise ConfigError(
                f"SolverSettings.qpsolvers_options {self.qpsolvers_options!r}: {self.solver} "
                f"rejects them ({type(error).__name__}: {error})"
            ) from error


class SolveResult(NamedTuple):
    """The outcome of one solve.

    Attributes:
        dq: Joint displacement [rad or m], or ``None`` when the solver failed.
        slack: Slack of each separation row [m] (zeros when none is used).
        status: The solver's status string (``"solved"`` on success).
        iterations: Solver iterations (0 when unknown).
        assembly_us: Time spent assembling the problem, distances included [µs].
        solve_us: Time spent in the solver [µs].
        distances_us: The part of ``assembly_us`` spent on robot–human distances [µs] (the
            whole compiled call when the assembly is one).
        motion: When the kept active set answered in the assembly's compiled call, the
            tick's motion, rate and target it found with ``dq``
            (:func:`~qp_psdapf.qp.tick_motion.tick_motion`), (3, nv); else ``None``.
        active_rows: Then also the rows of non-zero multipliers, in order; else ``None``.
    """

    dq: FloatArray | None
    slack: FloatArray
    status: str
    iterations: int
    assembly_us: float
    solve_us: float
    distances_us: float = 0.0
    motion: FloatArray | None = None
    active_rows: list[int] | None = None


__all__ = ["SolveResult", "SolverSettings"]
