"""The controller's QP as dense arrays, and as a :class:`qpsolvers.Problem` for any back end.

Box rows become bounds, relaxed rows (bound ``NO_BOUND``) are dropped, ``l <= A x``
rows are flipped into ``G x <= h``; the elastic problem keeps its slack variables
(after ``dq``, between 0 and their caps, as bounds).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import numpy.typing as npt
import qpsolvers

from .limits import NO_BOUND

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


def as_qpsolvers_problem(
    P: FloatArray,
    q: FloatArray,
    A: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    nv: int,
    n_ee: int,
    n_sep: int,
    elastic: bool,
) -> qpsolvers.Problem:
    """The hard problem (``dq`` only) or, when ``elastic``, the elastic one.

    Args:
        P: The QP's dense objective matrix (symmetric), (nx, nx).
        q: Its linear term, (nx,).
        A: The constraint rows, (m, nx): ``nv`` box rows, ``n_ee`` end-effector rows,
            ``n_sep`` separation rows, and (elastic) ``n_sep`` slack rows.
        lower: Row lower bounds, (m,).
        upper: Row upper bounds, (m,).
        nv: Degrees of freedom.
        n_ee: End-effector rows.
        n_sep: Separation rows.
        elastic: Whether to keep the slack variables.
    """
    if not elastic:
        rows = nv + n_ee + n_sep
        H = np.triu(P[:nv, :nv]) + np.triu(P[:nv, :nv], 1).T
        keep = [i for i in range(nv, rows) if upper[i] < NO_BOUND / 2]
        G = A[keep, :nv] if keep else None
        h = upper[keep] if keep else None
        return qpsolvers.Problem(
            H, q[:nv].copy(), G, h, None, None, lower[:nv].copy(), upper[:nv].copy()
        )
    # The slack rows (after the separation rows) are bounds on the slacks: 0 below,
    # the cap above (none for a predicted hand's row). Kept as bounds, not rows, so
    # that no back end meets the same bound twice.
    full = np.triu(P) + np.triu(P, 1).T
    first_slack = nv + n_ee + n_sep
    rows_G, rows_h = [], []
    for i in range(nv, first_slack):
        if upper[i] < NO_BOUND / 2:
            rows_G.append(A[i])
            rows_h.append(upper[i])
        if lower[i] > -NO_BOUND / 2:
            rows_G.append(-A[i])
            rows_h.append(-lower[i])
    caps = upper[first_slack : first_slack + n_sep]
    lb = np.concatenate([lower[:nv], lower[first_slack : first_slack + n_sep]])
    ub = np.concatenate([upper[:nv], np.where(caps < NO_BOUND / 2, caps, np.inf)])
    G_all = np.array(rows_G) if rows_G else None
    h_all = np.array(rows_h) if rows_h else None
    return qpsolvers.Problem(full, q.copy(), G_all, h_all, None, None, lb, ub)


def solve_with_qpsolvers(
    problem: qpsolvers.Problem, solver: str, options: dict[str, Any]
) -> tuple[FloatArray | None, str]:
    """``problem`` solved from scratch by the qpsolvers back end ``solver``.

    Returns:
        ``(x, "solved")``, or ``(None, why)`` when the back end found no answer or
        raised (a back end may, on a degenerate problem).
    """
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # qpsolvers' dense-to-sparse notices
            solution = qpsolvers.solve_problem(problem, solver=solver, **options)
    except Exception as error:  # each back end fails its own way
        return None, f"{type(error).__name__}: {error}"
    if not solution.found or solution.x is None:
        return None, "not found"
    return np.asarray(solution.x, dtype=float), "solved"


def dense_images(
    nv: int, n_ee: int, k: int, slack_quadratic: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, BoolArray, BoolArray]:
    r"""``(P, q, A, lower, upper, P's mask, A's mask)`` of the QP, before any tick.

    ``nv`` joints, ``n_ee`` end-effector rows, ``k`` separation rows and slacks (the
    slacks' rows :math:`-s \le \dots` and :math:`s \ge 0`, their quadratic weight).
    The solvers read the values through fixed index maps of the masks (the upper
    triangle of ``P``), so the sparsity never changes.
    """
    nx, m = nv + k, nv + n_ee + 2 * k
    P, q, A = np.zeros((nx, nx)), np.zeros(nx), np.zeros((m, nx))
    lower, upper = np.full(m, -NO_BOUND), np.full(m, NO_BOUND)
    A[:nv, :nv] = np.eye(nv)
    r0 = nv + n_ee
    if k:
        A[r0 : r0 + k, nv:] = -np.eye(k)
        A[r0 + k :, nv:] = np.eye(k)
        lower[r0 + k :] = 0.0
        P[nv:, nv:] = slack_quadratic * np.eye(k)
    p_mask = np.zeros((nx, nx), dtype=bool)
    p_mask[:nv, :nv] = np.triu(np.ones((nv, nv), dtype=bool))
    p_mask[nv:, nv:] = np.eye(k, dtype=bool)
    a_mask = A != 0.0
    a_mask[nv : nv + n_ee, :nv] = True
    a_mask[r0 : r0 + k, :nv] = True
    return P, q, A, lower, upper, p_mask, a_mask


__all__ = ["as_qpsolvers_problem", "dense_images", "solve_with_qpsolvers"]
