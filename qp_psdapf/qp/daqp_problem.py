r"""The controller's QP as DAQP takes it: only the rows and slacks that can matter.

The QP's dense images hold every row it may have: the joint box, the end-effector
rows, ``n_sep`` separation rows and, in the elastic problem, a slack
:math:`s_i \in [0, \bar s_i]` for each separation row. Most of them cannot change
the answer in a given tick:

* a row whose bounds are both ``NO_BOUND`` (a separation row not chosen this tick, an
  end-effector bound lifted) never binds;
* a slack whose cap is :math:`\bar s_i = \max(-h_i, 0) = 0` (a row that standing still
  keeps) is zero at every feasible point, so its row is a hard row on
  :math:`\Delta q` alone and its cost :math:`\tfrac12 \rho_2 s_i^2 + \rho_1 s_i` is zero.

Leaving them out gives the same strictly convex problem, hence the same unique
minimiser, in a fraction of the size: DAQP's work grows with the number of variables
and rows, and an elastic tick usually has one or two slacks that can be non-zero
where the full problem has ``n_sep``. The box and the kept slacks' bounds are DAQP's
simple bounds (the first entries of its bound vectors):

.. math::

    \min_{x}\ \tfrac12 x^\top H x + f^\top x \quad \text{s.t.}\quad
    \underline{b} \le x \le \overline{b},\quad
    \underline{d} \le C x \le \overline{d},
    \qquad x = (\Delta q, s_{kept}).
"""

from __future__ import annotations

from typing import NamedTuple

import daqp
import numba
import numpy as np
import numpy.typing as npt

from .active_set_polish import PolishWork, X, Y, active_set_of, certify_active_set
from .kept_set import KEPT_SIZE, KeptSet, kept_set
from .limits import NO_BOUND

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

_FINITE = NO_BOUND / 2


@numba.njit(cache=True)
def compact_problem(
    P: FloatArray,
    q: FloatArray,
    A: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    nv: int,
    n_ee: int,
    n_sep: int,
    elastic: bool,
    variables: IntArray,
    rows: IntArray,
    H_out: FloatArray,
    f_out: FloatArray,
    C_out: FloatArray,
    upper_out: FloatArray,
    lower_out: FloatArray,
) -> tuple[int, int]:
    r"""Write the compact problem of the module docstring; return ``(n, m)``.

    Args:
        P: The QP's objective matrix (symmetric), (nx, nx), ``nx = nv + n_sep``.
        q: Its linear term, (nx,).
        A: Its rows, (nv + n_ee + 2 n_sep, nx): box, end-effector, separation, slack.
        lower: Row lower bounds.
        upper: Row upper bounds (a slack row's: its cap).
        nv: Degrees of freedom.
        n_ee: End-effector rows.
        n_sep: Separation rows.
        elastic: Whether the slacks are variables (else the hard problem, ``dq`` only).
        variables: Out: which of the QP's variables each compact variable is (n used).
        rows: Out: which of the QP's rows each row of :math:`C` is (m used).
        H_out: Out: :math:`H`, flat, row-major (``n * n`` used).
        f_out: Out: :math:`f` (``n`` used).
        C_out: Out: :math:`C`, flat, row-major (``m * n`` used).
        upper_out: Out: :math:`(\overline{b}, \overline{d})` (``n + m`` used).
        lower_out: Out: :math:`(\underline{b}, \underline{d})` (``n + m`` used).

    Returns:
        ``(n, m)``: the compact problem's variables and rows (simple bounds apart).
    """
    first_sep = nv + n_ee
    first_slack = first_sep + n_sep
    n = nv
    for j in range(nv):
        variables[j] = j
    if elastic:
        for i in range(n_sep):
            if upper[first_sep + i] < _FINITE and upper[first_slack + i] > 0.0:
                variables[n] = nv + i
                n += 1
    for a in range(n):
        va = variables[a]
        f_out[a] = q[va]
        for b in range(n):
            H_out[a * n + b] = P[va, variables[b]]
    for j in range(nv):
        upper_out[j] = upper[j]
        lower_out[j] = lower[j]
    for a in range(nv, n):
        i = variables[a] - nv
        upper_out[a] = upper[first_slack + i]
        lower_out[a] = lower[first_slack + i]
    m = 0
    for row in range(nv, first_slack):
        if upper[row] < _FINITE or lower[row] > -_FINITE:
            for b in range(n):
                C_out[m * n + b] = A[row, variables[b]]
            upper_out[n + m] = upper[row]
            lower_out[n + m] = lower[row]
            rows[m] = row
            m += 1
    return n, m


class DaqpAnswer(NamedTuple):
    """What :meth:`DaqpProblem.solve` found.

    Attributes:
        x: The QP's variables at the minimiser (``None``: not solved).
        row_multipliers: The box, end-effector and separation rows' multipliers
            (:meth:`DaqpProblem.row_multipliers`), or ``None``.
        status: ``"solved"``, or DAQP's exit flags.
        iterations: DAQP's iterations (both tries).
        retried: Whether it took the second try, at the looser primal tolerance.
    """

    x: FloatArray | None
    row_multipliers: FloatArray | None
    status: str
    iterations: int
    retried: bool


class DaqpProblem:
    """Buffers for :func:`compact_problem` over a QP's images, and the solution's map back.

    Args:
        nv: Degrees of freedom.
        n_ee: End-effector rows.
        n_sep: Separation rows.
        keep_active_set: Whether :meth:`kept_answer` tries the last hard answer's
            active set (``SolverSettings.keep_active_set``, under DAQP).
        kkt_tolerance: The residuals under which its answer is a KKT point.
    """

    def __init__(
        self,
        nv: int,
        n_ee: int,
        n_sep: int,
        keep_active_set: bool = False,
        kkt_tolerance: float = 1e-7,
    ) -> None:
        self.nv, self.n_ee, self.n_sep = nv, n_ee, n_sep
        self._kkt_tolerance = kkt_tolerance
        self._work = PolishWork(nv, nv + n_ee + n_sep) if keep_active_set else None
        # The size of the active set kept (in _work; -1: none); its answer's copy.
        self._kept = np.array([-1, 0], dtype=np.intp)
        self._warm = (np.zeros(nv), np.zeros(nv + n_ee + n_sep))
        #: Hard problems the kept active set answered (:meth:`kept_answer`).
        self.kept_active_sets = 0
        nx, rows = nv + n_sep, n_ee + n_sep
        self._variables = np.zeros(nx, dtype=np.intp)
        self._rows = np.zeros(rows, dtype=np.intp)
        self._H = np.zeros(nx * nx)
        self._f = np.zeros(nx)
        self._C = np.zeros(rows * nx)
        self._upper = np.zeros(nx + rows)
        self._lower = np.zeros(nx + rows)
        self._sense = np.zeros(nx + rows, dtype=np.int32)
        self.n = nv
        self.m = 0
        self.elastic = False

    def warm_up(
        self, P: FloatArray, q: FloatArray, A: FloatArray, lower: FloatArray, upper: FloatArray
    ) -> None:
        """Load the kernel and DAQP now, on the QP's own images: not at the first emergency.

        The elastic problem, the one DAQP solves under the default OSQP, comes only
        when a body is inside its bound or the track is lost; the images are left as
        they were, and the buffers are overwritten by the next :meth:`write`.
        """
        self.write(P, q, A, lower, upper, elastic=True)
        # The active set kept's kernels too (this class's and OSQP's workspace's).
        w = PolishWork(1, 1)
        certify_active_set(P, q, A, lower, upper, 1, 1, -1, w.matrices, w.vectors, w.indices, 1.0)
        active_set_of(np.zeros(1), 1, w.vectors, w.indices)
        daqp.solve(
            np.eye(1), np.zeros(1), np.zeros((0, 1)), np.ones(1), -np.ones(1),
            np.zeros(1, dtype=np.int32),
        )  # fmt: skip
        self.n, self.m, self.elastic = self.nv, 0, False

    def write(
        self,
        P: FloatArray,
        q: FloatArray,
        A: FloatArray,
        lower: FloatArray,
        upper: FloatArray,
        elastic: bool,
    ) -> None:
        """Write this tick's compact problem (read it as DAQP's :attr:`arguments`)."""
        n, m = compact_problem(
            P, q, A, lower, upper, self.nv, self.n_ee, self.n_sep, elastic, self._variables,
            self._rows, self._H, self._f, self._C, self._upper, self._lower,
        )  # fmt: skip
        self.n, self.m, self.elastic = n, m, elastic

    @property
    def arguments(
        self,
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, npt.NDArray[np.int32]]:
        """The last written problem as DAQP's ``(H, f, C, upper, lower, sense)`` (views)."""
        n, m = self.n, self.m
        return (
            self._H[: n * n].reshape(n, n),
            self._f[:n],
            self._C[: m * n].reshape(m, n),
            self._upper[: n + m],
            self._lower[: n + m],
            self._sense[: n + m],
        )

    def kept_answer(
        self, P: FloatArray, q: FloatArray, A: FloatArray, lower: FloatArray, upper: FloatArray
    ) -> DaqpAnswer | None:
        """The hard problem's optimum on the last hard answer's active set, or ``None``.

        As OSQP's workspace does (:mod:`~qp_psdapf.qp.osqp_tick`): the rows that bound
        the last answer, as equalities, give this tick's optimum when their answer is a
        KKT point (:func:`~qp_psdapf.qp.active_set_polish.certify_active_set`); else
        DAQP solves (:meth:`write`, :meth:`solve`).
        """
        w, kept = self._work, self._kept
        if w is None or kept[KEPT_SIZE] < 0:
            return None
        n, m = self.nv, self.nv + self.n_ee + self.n_sep
        if not certify_active_set(
            P, q, A, lower, upper, n, m, int(kept[KEPT_SIZE]), w.matrices, w.vectors,
            w.indices, self._kkt_tolerance,
        ):  # fmt: skip
            kept[KEPT_SIZE] = -1
            return None
        self.kept_active_sets += 1
        return DaqpAnswer(w.vectors[X, :n].copy(), w.vectors[Y, :m].copy(), "solved", 0, False)

    def answer(
        self,
        images: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
        elastic: bool,
        retry_primal_tol: float,
    ) -> DaqpAnswer:
        """This tick's answer on the QP's ``images``: the kept active set's, else DAQP's.

        The kept set is tried on the hard problem only (:meth:`kept_answer`); DAQP
        solves the compact problem (:meth:`write`, :meth:`solve`).
        """
        kept = None if elastic else self.kept_answer(*images)
        if kept is not None:
            return kept
        self.write(*images, elastic)
        return self.solve(retry_primal_tol)

    def kept_set(
        self, images: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]
    ) -> KeptSet | None:
        """The kept active set over the QP's ``images``, for the assembly's call to try.

        ``None`` without ``keep_active_set``. An answer found there is the one
        :meth:`kept_answer` would give; count it with :meth:`took_kept`.
        """
        if self._work is None:
            return None
        m = self.nv + self.n_ee + self.n_sep
        return kept_set(images, self.nv, m, self._work, self._kkt_tolerance, self._kept, self._warm)

    def took_kept(self) -> None:
        """Count an answer of :meth:`kept_set` found in the assembly's call."""
        self.kept_active_sets += 1

    def solve(self, retry_primal_tol: float) -> DaqpAnswer:
        """Solve the problem last written (:meth:`write`) with DAQP; again, looser, on failure.

        A failure (DAQP reports a feasible problem infeasible on a degenerate vertex)
        is tried again at primal tolerance ``retry_primal_tol`` [the rows' units]; an
        elastic problem that fails that too, a third time with each kept slack's cap
        raised by ``retry_primal_tol``. Standing still with every slack at its cap is
        the vertex where its rows and caps all bind at once, more of them than there
        are variables when a lost or engulfing body covers the arm (13 rows and caps
        over 21 variables, seen): raised caps part them, and each row's gap may then
        close by at most ``retry_primal_tol`` in the tick.
        """
        arguments = self.arguments
        x, _, flag, info = daqp.solve(*arguments)
        iterations = _iterations(info)
        retried = flag < 1
        if retried:
            first = flag
            x, _, flag, info = daqp.solve(*arguments, primal_tol=retry_primal_tol)
            iterations += _iterations(info)
            flags = [first, flag]
            if flag < 1 and self.elastic and self.n > self.nv:
                H, f, C, upper, lower, sense = arguments
                raised = upper.copy()
                raised[self.nv : self.n] += retry_primal_tol
                x, _, flag, info = daqp.solve(H, f, C, raised, lower, sense)
                iterations += _iterations(info)
                flags.append(flag)
            if flag < 1:
                status = "daqp exit flag " + ", then ".join(str(f) for f in flags)
                return DaqpAnswer(None, None, status, iterations, True)
        lam = info.get("lam") if isinstance(info, dict) else None
        multipliers = None if lam is None else self.row_multipliers(np.asarray(lam))
        if self._work is not None and not self.elastic:
            w, rows = self._work, self.nv + self.n_ee + self.n_sep
            self._kept[KEPT_SIZE] = -1 if multipliers is None else active_set_of(
                multipliers, rows, w.vectors, w.indices
            )  # fmt: skip
        full = self.expand(np.asarray(x, dtype=float))
        return DaqpAnswer(full, multipliers, "solved", iterations, retried)

    def expand(self, x: FloatArray) -> FloatArray:
        """The compact solution ``x`` as the QP's variables (``dq`` and, elastic, every slack).

        The variables left out are zero.
        """
        size = self.nv + self.n_sep if self.elastic else self.nv
        if self.n == size:
            return x
        full = np.zeros(size)
        full[self._variables[: self.n]] = x
        return full

    def row_multipliers(self, multipliers: FloatArray) -> FloatArray:
        """DAQP's multipliers (simple bounds, then rows) on the QP's rows.

        Returns:
            The box, end-effector and separation rows' multipliers, ``nv + n_ee +
            n_sep`` long: zero on the rows left out.
        """
        nv, n = self.nv, self.n
        full = np.zeros(nv + self.n_ee + self.n_sep)
        full[:nv] = multipliers[:nv]
        full[self._rows[: self.m]] = multipliers[n : n + self.m]
        return full


def _iterations(info: object) -> int:
    return int(info.get("iterations", 0)) if isinstance(info, dict) else 0


__all__ = ["DaqpAnswer", "DaqpProblem", "compact_problem"]
