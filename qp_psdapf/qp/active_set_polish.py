r"""Solution polishing: the exact optimum on the active set that ADMM guessed, compiled.

OSQP's ADMM stops at a loose tolerance; the rows it leaves active are taken as
equalities and the reduced KKT system is solved exactly (the same method as OSQP's
own ``polish``, on the dense problem, without setting up a sparse factorisation):

.. math::

    \begin{bmatrix} P + \delta I & A_{\mathcal A}^\top \\ A_{\mathcal A} & -\delta I
    \end{bmatrix}
    \begin{bmatrix} x \\ y_{\mathcal A} \end{bmatrix} =
    \begin{bmatrix} -q \\ b_{\mathcal A} \end{bmatrix},

refined against the unregularised system (:math:`\delta = 0`). A row :math:`i` is
active at its lower bound when :math:`z_i - l_i < -y_i`, at its upper bound when
:math:`u_i - z_i < y_i` (:math:`z = A x` and :math:`y` ADMM's), as OSQP guesses it.

The answer is a KKT point when it keeps every row (primal residual), zeroes the
gradient of the Lagrangian (dual residual), and every multiplier has the sign of
its bound (``y <= 0`` at a lower bound, ``>= 0`` at an upper one): OSQP checks the
first two only; a wrong sign means the guess was wrong.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: OSQP's polishing regularisation :math:`\delta` and refinement steps (its defaults).
DELTA = 1e-6
REFINE_STEPS = 3


#: Rows of :attr:`PolishWork.vectors`.
RHS, SOLUTION, RESIDUAL, SIDES, X, Y, RESIDUALS = range(7)
#: Rows of :attr:`PolishWork.indices`.
PIVOTS, ROWS = range(2)


class PolishWork:
    """Preallocated arrays of :func:`polish` for ``n`` unknowns and ``m`` rows.

    Few arrays, not one per use: each array argument costs numba's entry time.
    """

    def __init__(self, n: int, m: int) -> None:
        size = n + m
        #: The KKT matrix and its LU factors, (2, n + m, n + m).
        self.matrices = np.zeros((2, size, size))
        #: Rows ``RHS`` ... ``RESIDUALS``: the polished answer is ``X[:n]``, ``Y[:m]``;
        #: ``RESIDUALS[:3]`` the primal and dual residuals and the worst multiplier sign.
        self.vectors = np.zeros((7, max(size, 3)))
        #: The LU's row swaps and the active rows.
        self.indices = np.zeros((2, size), dtype=np.intp)


@numba.njit(cache=True)
def polish(
    P: FloatArray,
    q: FloatArray,
    A: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    x: FloatArray,
    y: FloatArray,
    n: int,
    m: int,
    matrices: FloatArray,
    vectors: FloatArray,
    indices: npt.NDArray[np.intp],
) -> int:
    r"""Polish ADMM's ``(x, y)`` of :math:`\min \frac12 x^\top P x + q^\top x, l \le Ax \le u`.

    Args:
        P: The cost matrix; its top-left ``n`` x ``n`` block is read (its upper
            triangle, mirrored).
        q: The linear cost; its first ``n`` entries are read.
        A: The rows; the first ``m`` rows and ``n`` columns are read.
        lower: :math:`l`, the first ``m`` read (``-1e30``: no bound).
        upper: :math:`u`, the first ``m`` read (``1e30``: no bound).
        x: ADMM's primal answer, (>= n,).
        y: ADMM's multipliers, (>= m,): positive at an upper bound, negative at a lower.
        n: Unknowns.
        m: Rows.
        matrices: :attr:`PolishWork.matrices`.
        vectors: :attr:`PolishWork.vectors`. Written: the polished :math:`x`
            (``vectors[X, :n]``), its multipliers, zero off the active set
            (``vectors[Y, :m]``), and ``vectors[RESIDUALS, :3]``: the primal and dual
            residuals (infinity norms) and the largest multiplier of the wrong sign
            (0 when none).
        indices: :attr:`PolishWork.indices`.

    Returns:
        The number of active rows, or -1 when the KKT matrix is singular.
    """
    rows, sides = indices[ROWS], vectors[SIDES]
    active = _guess_active_set(A, lower, upper, x, y, n, m, rows, sides)
    if not solve_on_active_set(P, q, A, lower, upper, n, m, active, matrices, vectors, indices):
        return -1
    return active


@numba.njit(cache=True)
def is_kkt_point(active: int, vectors: FloatArray, tolerance: float) -> bool:
    """Whether :func:`polish` (which returned ``active``) found a KKT point.

    Its primal and dual residuals and worst multiplier sign (``vectors[RESIDUALS, :3]``)
    are all within ``tolerance`` (a NaN is not).
    """
    residuals = vectors[RESIDUALS]
    return (
        active >= 0
        and residuals[0] <= tolerance
        and residuals[1] <= tolerance
        and residuals[2] <= tolerance
    )


@numba.njit(cache=True)
def active_set_of(y: FloatArray, m: int, vectors: FloatArray, indices: npt.NDArray[np.intp]) -> int:
    """The active set of multipliers ``y[:m]``: how many rows, written as :func:`polish` does.

    The rows of nonzero multipliers go into ``indices[ROWS]``, their bounds' sides
    (+1 upper, -1 lower) into ``vectors[SIDES]``.
    """
    active = 0
    for i in range(m):
        if y[i] != 0.0:
            indices[ROWS, active] = i
            vectors[SIDES, active] = 1.0 if y[i] > 0.0 else -1.0
            active += 1
    return active


@numba.njit(cache=True)
def certify_active_set(
    P: FloatArray,
    q: FloatArray,
    A: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    n: int,
    m: int,
    active: int,
    matrices: FloatArray,
    vectors: FloatArray,
    indices: npt.NDArray[np.intp],
    tolerance: float,
) -> bool:
    """Whether the ``active`` rows left in ``indices[ROWS]`` give this problem's optimum.

    The active set of an earlier answer (:func:`polish` leaves it in ``indices[ROWS]``
    and ``vectors[SIDES]``) is taken as this problem's guess: its equality problem is
    solved (:func:`solve_on_active_set`) and the answer kept when it is a KKT point
    (:func:`is_kkt_point`), which for a convex QP is its optimum. ``active < 0``: none.
    """
    if active < 0:
        return False
    if not solve_on_active_set(P, q, A, lower, upper, n, m, active, matrices, vectors, indices):
        return False
    return is_kkt_point(active, vectors, tolerance)


@numba.njit(cache=True)
def solve_on_active_set(
    P: FloatArray,
    q: FloatArray,
    A: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    n: int,
    m: int,
    active: int,
    matrices: FloatArray,
    vectors: FloatArray,
    indices: npt.NDArray[np.intp],
) -> bool:
    """The equality problem of the ``active`` rows in ``indices[ROWS]``, its answer and residuals.

    The rows' bounds are in ``vectors[SIDES]`` (-1 lower, +1 upper), as :func:`polish`
    leaves them; the answer and residuals are written as :func:`polish` writes them.
    ``False`` when its KKT matrix is singular.
    """
    rows, sides = indices[ROWS], vectors[SIDES]
    size = n + active
    kkt, lu, rhs = matrices[0], matrices[1], vectors[RHS]
    _reduced_kkt(P, q, A, lower, upper, n, rows, sides, active, kkt, rhs)
    for a in range(size):
        for b in range(size):
            lu[a, b] = kkt[a, b]
        lu[a, a] += DELTA if a < n else -DELTA
    if not _factor(lu, indices[PIVOTS], size):
        return False
    solution, residual = vectors[SOLUTION], vectors[RESIDUAL]
    _refined_solve(kkt, lu, indices[PIVOTS], rhs, solution, residual, size)
    x_out, y_out, residuals = vectors[X], vectors[Y], vectors[RESIDUALS]
    for j in range(n):
        x_out[j] = solution[j]
    for i in range(m):
        y_out[i] = 0.0
    wrong_sign = 0.0
    for k in range(active):
        value = solution[n + k]
        y_out[rows[k]] = value
        if lower[rows[k]] != upper[rows[k]]:
            wrong_sign = max(wrong_sign, -value * sides[k])
    residuals[0], residuals[1] = _kkt_residuals(P, q, A, lower, upper, x_out, y_out, n, m)
    residuals[2] = wrong_sign
    return True


@numba.njit(cache=True)
def _guess_active_set(
    A: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    x: FloatArray,
    y: FloatArray,
    n: int,
    m: int,
    rows: npt.NDArray[np.intp],
    sides: FloatArray,
) -> int:
    """OSQP's guess: the rows (into ``rows``) and bounds (``sides``: -1 lower, +1 upper)."""
    active = 0
    for i in range(m):
        z = 0.0
        for j in range(n):
            z += A[i, j] * x[j]
        if z - lower[i] < -y[i]:
            rows[active] = i
            sides[active] = -1.0
            active += 1
        elif upper[i] - z < y[i]:
            rows[active] = i
            sides[active] = 1.0
            active += 1
    return active


@numba.njit(cache=True)
def _reduced_kkt(
    P: FloatArray,
    q: FloatArray,
    A: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    n: int,
    rows: npt.NDArray[np.intp],
    sides: FloatArray,
    active: int,
    kkt: FloatArray,
    rhs: FloatArray,
) -> None:
    """The unregularised KKT matrix and right-hand side of the guessed equality problem."""
    size = n + active
    for a in range(size):
        for b in range(size):
            kkt[a, b] = 0.0
    for a in range(n):
        for b in range(a, n):
            kkt[a, b] = P[a, b]
            kkt[b, a] = P[a, b]
        rhs[a] = -q[a]
    for k in range(active):
        i = rows[k]
        for j in range(n):
            kkt[n + k, j] = A[i, j]
            kkt[j, n + k] = A[i, j]
        rhs[n + k] = lower[i] if sides[k] < 0.0 else upper[i]


@numba.njit(cache=True)
def _factor(lu: FloatArray, pivots: npt.NDArray[np.intp], size: int) -> bool:
    """In-place LU with partial pivoting; ``False`` for a singular matrix."""
    for col in range(size):
        best, pivot = -1.0, col
        for r in range(col, size):
            if abs(lu[r, col]) > best:
                best, pivot = abs(lu[r, col]), r
        if best < 1e-300:
            return False
        pivots[col] = pivot
        if pivot != col:
            for b in range(size):
                lu[col, b], lu[pivot, b] = lu[pivot, b], lu[col, b]
        inv = 1.0 / lu[col, col]
        for r in range(col + 1, size):
            factor = lu[r, col] * inv
            lu[r, col] = factor
            if factor != 0.0:
                for b in range(col + 1, size):
                    lu[r, b] -= factor * lu[col, b]
    return True


@numba.njit(cache=True)
def _refined_solve(
    kkt: FloatArray,
    lu: FloatArray,
    pivots: npt.NDArray[np.intp],
    rhs: FloatArray,
    solution: FloatArray,
    residual: FloatArray,
    size: int,
) -> None:
    """Solve with the regularised factors, then refine against the unregularised ``kkt``."""
    for a in range(size):
        solution[a] = 0.0
        residual[a] = rhs[a]
    for _ in range(REFINE_STEPS + 1):
        _lu_solve(lu, pivots, residual, size)
        for a in range(size):
            solution[a] += residual[a]
        for a in range(size):
            value = rhs[a]
            for b in range(size):
                value -= kkt[a, b] * solution[b]
            residual[a] = value


@numba.njit(cache=True)
def _kkt_residuals(
    P: FloatArray,
    q: FloatArray,
    A: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    x: FloatArray,
    y: FloatArray,
    n: int,
    m: int,
) -> tuple[float, float]:
    r"""Primal :math:`\max(l - Ax, Ax - u, 0)` and dual :math:`|Px + q + A^\top y|` (inf-norms)."""
    primal = 0.0
    for i in range(m):
        z = 0.0
        for j in range(n):
            z += A[i, j] * x[j]
        primal = max(primal, lower[i] - z, z - upper[i])
    dual = 0.0
    for a in range(n):
        value = q[a]
        for b in range(n):
            value += (P[a, b] if a <= b else P[b, a]) * x[b]
        for i in range(m):
            value += A[i, a] * y[i]
        dual = max(dual, abs(value))
    return primal, (dual if math.isfinite(dual) else math.inf)


@numba.njit(cache=True)
def _lu_solve(lu: FloatArray, pivots: npt.NDArray[np.intp], b: FloatArray, size: int) -> None:
    """``b <- K^{-1} b`` from :func:`polish`'s in-place LU factors and row swaps."""
    for a in range(size):
        p = pivots[a]
        if p != a:
            b[a], b[p] = b[p], b[a]
    for a in range(size):
        value = b[a]
        for c in range(a):
            value -= lu[a, c] * b[c]
        b[a] = value
    for a in range(size - 1, -1, -1):
        value = b[a]
        for c in range(a + 1, size):
            value -= lu[a, c] * b[c]
        b[a] = value / lu[a, a]


__all__ = [
    "DELTA",
    "REFINE_STEPS",
    "PolishWork",
    "active_set_of",
    "certify_active_set",
    "is_kkt_point",
    "polish",
    "solve_on_active_set",
]
