r"""One persistent OSQP workspace over a block of the controller's QP data.

The QP keeps dense images of its matrices (``P``, ``A``) and vectors (``q``,
``lower``, ``upper``) whose sparsity never changes; the workspace reads their
values through fixed index maps each tick and warm-starts from the last solution.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from ..core.exceptions import SolverError
from .active_set_polish import PolishWork, X, Y, active_set_of, is_kkt_point, polish
from .kept_set import KEPT_SIZE, WARM_PENDING, KeptSet, kept_set
from .limits import NO_BOUND as _INF
from .osqp_c import CSolver, c_api
from .osqp_pattern import osqp_pattern
from .osqp_state import OsqpState, osqp_state
from .osqp_tick import KEPT, REFUSED, gather, load_and_solve
from .solver_settings import SolverSettings

FloatArray = npt.NDArray[np.float64]


#: A solve from far (the elastic workspace, a refinement): OSQP's own relaxation, step
#: adaptation, a check every 5 iterations (the warm hard workspace: the settings').
_COLD = {"alpha": 1.6, "check_termination": 5}


class QpData(Protocol):
    """What a workspace reads: the QP's dense images and its settings."""

    P: FloatArray
    q: FloatArray
    A: FloatArray
    lower: FloatArray
    upper: FloatArray
    settings: SolverSettings


class OsqpWorkspace:
    r"""One OSQP workspace over the top-left block of a :class:`PsdapfQP`'s data.

    Its sparsity is fixed at construction (from the masks); each :meth:`solve`
    copies the current values in through fixed index maps and warm-starts from the
    previous solution.

    With ``anchor``, one decoupled variable :math:`z` is appended,
    :math:`\min \tfrac12 z^2 - z` s.t. :math:`z \le 0`: its constraint is always active
    (multiplier 1), so OSQP's polishing always has an active set (without it OSQP prints
    "Polishing not needed" from C every tick no constraint is active), and its cost and
    multiplier put a floor under the norms of OSQP's relative tolerance: ADMM stops
    sooner (10 against 18 iterations a tick on the benchmark's stream, checked every 5,
    the same polished answers).

    With ``ahead``, the workspace is built before its first use (its setup, about a
    millisecond, stays out of the loop): the first :meth:`solve` loads the values of
    that moment, as every later one does.

    With ``warm``, the workspace is solved every tick from the last tick's answer, with
    the settings' ``alpha``, ``check_termination`` and ``adaptive_rho_interval`` (a
    refinement switches to :data:`_COLD`'s for its iterations). Without, OSQP's own
    relaxation and step adaptation, checked every 5 iterations: the elastic problem
    comes with emergencies, from a warm start long past (on 28 strikes' 1523 elastic
    ticks, the warm settings left 44 unsolved at 4000 iterations, these 4).

    With ``dense_polish`` (and the settings' ``polish``), the answer is polished on the
    dense problem (:func:`~qp_psdapf.qp.active_set_polish.polish`) instead of by OSQP:
    the same method without a sparse factorisation, the multipliers' signs checked too
    (7.5 µs inside the tick for the hard problem's 8 unknowns, where OSQP's took 9-12
    µs; the elastic problem's large active set keeps OSQP's). With ``warm`` too, the
    last answer's active set is tried before ADMM (``SolverSettings.keep_active_set``).
    """

    _SOLVED = (1, 2)  # OSQP_SOLVED, OSQP_SOLVED_INACCURATE
    _MAX_ITER_REACHED = 7  # OSQP_MAX_ITER_REACHED (osqp >= 1.0; -2 before)

    def __init__(
        self,
        qp: QpData,
        n: int,
        m: int,
        p_mask: npt.NDArray[np.bool_],
        a_mask: npt.NDArray[np.bool_],
        anchor: bool = False,
        ahead: bool = False,
        dense_polish: bool = False,
        max_iter: int | None = None,
        warm: bool = False,
    ) -> None:
        self.qp = qp
        self.warm = warm
        self.n = n
        self.m = m
        s = qp.settings
        self._dense_polish = dense_polish and bool(s.polish)
        self._max_iter = s.max_iter if max_iter is None else min(int(max_iter), s.max_iter)
        self.anchor = anchor
        extra = 1 if anchor else 0
        self._q = np.zeros(n + extra)
        self._lower = np.zeros(m + extra)
        self._upper = np.zeros(m + extra)
        if anchor:
            self._q[n] = -1.0
            self._lower[m] = -_INF
            self._upper[m] = 0.0
        p_csc, a_csc, self._p_flat, self._a_flat = osqp_pattern(
            p_mask, a_mask, (qp.P.shape[1], qp.A.shape[1]), anchor
        )
        self._px, self._ax = np.ones(p_csc.nnz), np.ones(a_csc.nnz)
        self._load()
        p_csc.data = self._px.copy()
        a_csc.data = self._ax.copy()
        # OSQP's Python interface validates the settings; the solver is then set up again
        # through OSQP's C API, for one compiled call a tick (osqp_tick). Should this
        # osqp's C types not be the ones known, the interface solves.
        solver = self._setup(p_csc, a_csc)
        settings = solver.settings
        #: OSQP's step at setup, and after how many iterations it may have adapted it.
        self._rho = float(settings.rho)
        #: What a refinement of the warm workspace sets back (as set up: the options win).
        self._tuning = {
            "alpha": float(settings.alpha),
            "check_termination": int(settings.check_termination),
        }
        self._adapts_after = int(settings.adaptive_rho_interval) if settings.adaptive_rho else 0
        library, self.c_api_unavailable = c_api()
        self.c_solver: CSolver | None = None
        self.solver: Any = solver
        if library is not None:
            try:
                self.c_solver = CSolver(
                    p_csc, self._q, a_csc, self._lower, self._upper, solver.settings,
                    rho=s.osqp_options.get("rho"),
                )  # fmt: skip
                self.solver = None
            except SolverError as error:  # the bindings took the same data and settings
                self.c_api_unavailable = str(error)
        self._fresh = not ahead
        self._polish, self._kkt_tolerance = bool(s.polish), float(s.kkt_tolerance)
        self._work = PolishWork(n, m)
        # The active set kept (osqp_tick): tried first by a warm workspace that polishes.
        self._keep = bool(s.keep_active_set) and warm and self._dense_polish
        self._kept, self._warm_x, self._warm_y = (
            np.array([-1, 0], dtype=np.intp),
            np.zeros(n + extra),
            np.zeros(m + extra),
        )
        c, w = self.c_solver, self._work
        self._state: OsqpState | None = None if c is None else osqp_state(  # load_and_solve's
            c.address, qp.P, qp.A, qp.q, qp.lower, qp.upper, self._p_flat, self._a_flat,
            self._px, self._ax, self._q, self._lower, self._upper, n, m, c.x, c.y,
            c.info_ints, c.info_floats, self._dense_polish, w.matrices, w.vectors, w.indices,
            self._kkt_tolerance, self._kept, self._warm_x, self._warm_y,
        )  # fmt: skip
        images, start = (qp.P, qp.q, qp.A, qp.lower, qp.upper), (self._warm_x, self._warm_y)
        #: The active set kept, for the assembly's call to try (``None``: none kept).
        self.kept_set: KeptSet | None = (
            kept_set(images, n, m, w, self._kkt_tolerance, self._kept, start)
            if c is not None and self._keep
            else None
        )
        if anchor:
            self._warm_y[m] = 1.0  # the anchor's optimum: z = 0, multiplier 1
        #: Solves the active set kept answered without OSQP (:mod:`.osqp_tick`), and
        #: ADMM refinements run (:meth:`refine`).
        self.kept_active_sets = self.refinements = 0
        #: Whether the last :meth:`solve` ended uncertified or at its own iteration cap
        #: (``max_iter``, below the settings'): :meth:`refine` goes on.
        self.unfinished = False
        self.dual: FloatArray | None = None

    def _setup(self, p_csc: sp.csc_matrix, a_csc: sp.csc_matrix) -> Any:
        """OSQP set up on this workspace's matrices and current vectors."""
        import osqp

        s = self.qp.settings
        tuned = (
            {
                "alpha": s.alpha,
                "check_termination": s.check_termination,
                "adaptive_rho_interval": s.adaptive_rho_interval,
            }
            if self.warm
            else dict(_COLD)
        )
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
            polishing=bool(s.polish) and not self._dense_polish,
            warm_starting=True,
            max_iter=self._max_iter,
            **{"scaling": s.scaling, **tuned, **s.osqp_options},
        )
        return solver

    def _load(self) -> None:
        """Copy the qp's current values into this workspace's arrays."""
        qp = self.qp
        gather(
            qp.P.reshape(-1), qp.A.reshape(-1), qp.q, qp.lower, qp.upper,
            self._p_flat, self._a_flat, self._px, self._ax, self._q, self._lower, self._upper,
            self.n, self.m,
        )  # fmt: skip

    def solve(self, refine: bool = True) -> tuple[FloatArray | None, str, int]:
        """Load this tick's values, solve warm, refine when polishing did not certify.

        Args:
            refine: Whether an answer polishing did not certify goes on to
                ``refine_eps`` here; if not, :attr:`unfinished` is ``True`` and
                :meth:`refine` does it.

        Returns:
            ``(x, status, iterations)``; ``x`` is ``None`` unless OSQP solved it.
        """
        load, self._fresh = not self._fresh, False
        refused = self.c_solver is None and load and self._bindings_refuse_update()
        ran = None if refused else self._run(load)
        if ran is None:
            # A refused update (a bound below its lower one, a matrix that is not
            # quasi-definite) keeps the last tick's data: solving it would answer
            # the wrong problem.
            self.dual = None
            return None, "osqp refused this tick's data", 0
        x, y, status_val, status, iterations, exact = ran
        if iterations:  # none (the active set kept) adapts no step
            self._restore_step(iterations)
        uncertified = not exact and status_val in self._SOLVED and self._polish
        self.unfinished = uncertified or (
            status_val == self._MAX_ITER_REACHED and self._max_iter < self.qp.settings.max_iter
        )
        if self.unfinished and refine:
            x, y, status_val, status, more, exact = self._refined()
            iterations += more
        return self._answer(x, y, status_val, status, iterations)

    def took_kept(self, y: FloatArray) -> None:
        """Take an answer of :attr:`kept_set` found outside :meth:`solve`, ``y`` its multipliers."""
        self.kept_active_sets += 1
        self.dual, self.unfinished = y, False

    def _bindings_refuse_update(self) -> bool:
        """This tick's values into OSQP's Python bindings; whether it refused them.

        Seen through the bindings' own solver (the interface's ``update`` drops the codes).
        """
        self._load()
        q, lower, upper, px, ax = self._q, self._lower, self._upper, self._px, self._ax
        raw = getattr(self.solver, "_solver", None)
        if raw is None or not hasattr(raw, "update_data_mat"):
            self.solver.update(q=q, l=lower, u=upper, Px=px, Ax=ax)
            return False
        return bool(raw.update_data_vec(q, lower, upper) or raw.update_data_mat(px, None, ax, None))

    def refine(self) -> tuple[FloatArray | None, str, int]:
        """Finish the last :meth:`solve`'s ADMM iterations at ``refine_eps``, polish again.

        For an :attr:`unfinished` solve only; the iteration cap is the settings' then.
        """
        x, y, status_val, status, iterations, _ = self._refined()
        return self._answer(x, y, status_val, status, iterations)

    def warm_start(self, x: FloatArray, y: FloatArray) -> None:
        """Start the next solve's ADMM from ``(x, y)`` (an exact answer found elsewhere).

        With the C API, OSQP takes it at its next run (ctypes at once: 38 µs in the loop),
        and the answer's active set (rows of nonzero multipliers) is tried first.
        """
        if self.c_solver is None:
            if self.anchor:
                x, y = np.append(x, 0.0), np.append(y, 1.0)  # the anchor's optimum
            self.solver.warm_start(x=x, y=y)
            return
        self._warm_x[: self.n], self._warm_y[: self.m] = x[: self.n], y[: self.m]
        self._kept[WARM_PENDING] = 1
        if self._keep:
            self._kept[KEPT_SIZE] = active_set_of(y, self.m, self._work.vectors, self._work.indices)

    def _refined(self) -> tuple[FloatArray, FloatArray, int, str, int, bool]:
        """Tighten the tolerances, go on from where ADMM stopped, and restore them."""
        s = self.qp.settings
        cold, warm = (_COLD, self._tuning) if self.warm else ({}, {})
        self._update_settings(
            eps_abs=s.refine_eps, eps_rel=s.refine_eps, max_iter=s.max_iter, **cold
        )
        result = self._run(load=False)
        self._update_settings(eps_abs=s.eps_abs, eps_rel=s.eps_rel, max_iter=self._max_iter, **warm)
        self.refinements += 1
        assert result is not None  # nothing is loaded: nothing can be refused
        self._restore_step(result[4])
        return result

    def _restore_step(self, iterations: int) -> None:
        """Set OSQP's step back to the setup's after a solve long enough to adapt it.

        The next tick starts from this one's solution, and ADMM from a warm start
        converges fastest at the step of the setup (SolverSettings.adaptive_rho_interval).
        """
        if self._adapts_after and iterations >= self._adapts_after:
            if self.c_solver is not None:
                self.c_solver.update_rho(self._rho)
            else:
                self.solver.update_settings(rho=self._rho)

    def _update_settings(self, **values: float) -> None:
        if self.c_solver is not None:
            self.c_solver.update_settings(values)
        else:
            self.solver.update_settings(**values)

    def _answer(
        self, x: FloatArray, y: FloatArray, status_val: int, status: str, iterations: int
    ) -> tuple[FloatArray | None, str, int]:
        if status_val not in self._SOLVED:
            self.dual = None
            return None, status, iterations
        self.dual = np.asarray(y, dtype=float)[: self.m]  # fresh arrays: views not shared
        return np.asarray(x, dtype=float)[: self.n], status, iterations

    def _run(self, load: bool) -> tuple[FloatArray, FloatArray, int, str, int, bool] | None:
        """One OSQP solve: ``(x, y, status value, status, iterations, exact)``.

        ``exact``: polishing found a KKT point. With the C API, ``load`` reads this tick's
        values in first (``None``: OSQP refused them), the answer into a fresh array.
        """
        c = self.c_solver
        if c is not None:
            answer = np.empty(self.n + self.m)
            code, status_val, iterations, exact = load_and_solve(
                self._state, load, self._keep and load, answer
            )
            x, y = answer[: self.n], answer[self.n :]
            if code == REFUSED:
                return None
            if code == KEPT:  # OSQP did not run: its information is the last solve's
                self.kept_active_sets += 1
                return x, y, status_val, "solved", iterations, exact
            return x, y, status_val, c.status(status_val), iterations, exact
        solution = self.solver.solve(raise_error=False)
        info = solution.info
        tol = self._kkt_tolerance
        x, y, status_val = solution.x, solution.y, int(info.status_val)
        if not self._dense_polish:
            exact = info.status_polish == 1 and info.prim_res <= tol and info.dual_res <= tol
        elif status_val in self._SOLVED:
            x, y, exact = self._polished(x, y)
        else:
            exact = False
        return x, y, status_val, str(info.status), int(info.iter), bool(exact)

    def _polished(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray, bool]:
        """ADMM's ``(x, y)`` polished on the dense problem, and whether it is a KKT point.

        ADMM's own answer when the polished one is not (within ``kkt_tolerance``).
        """
        qp, w = self.qp, self._work
        active = polish(
            qp.P, qp.q, qp.A, qp.lower, qp.upper, x, y, self.n, self.m, w.matrices, w.vectors,
            w.indices,
        )  # fmt: skip
        if not is_kkt_point(active, w.vectors, self._kkt_tolerance):
            return x, y, False
        return w.vectors[X, : self.n].copy(), w.vectors[Y, : self.m].copy(), True


__all__ = ["OsqpWorkspace", "QpData"]
