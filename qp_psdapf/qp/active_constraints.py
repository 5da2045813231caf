"""Which constraints bind at a solution, by name: the diagnostics of a tick.

The names come from where the rows come from: a joint's box
(``"joint:<name>"``), the end-effector bound (its binding side), and each row
block's own row names (:attr:`~qp_psdapf.qp.limits.RowBlock.row_names`). A new block
brings its names with it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from .kept_set import ACTIVE_MULTIPLIER, active_rows
from .solver import PsdapfQP

FloatArray = npt.NDArray[np.float64]

_TOLERANCE = 1e-6


def active_constraints(
    qp: PsdapfQP,
    dq: FloatArray,
    slack: FloatArray,
    dt: float,
    dof_names: Sequence[str],
    rows: list[int] | None = None,
) -> tuple[str, ...]:
    """Names of the constraints active at the solution ``dq`` (with row slacks ``slack``).

    From the solver's multipliers when it gives them (OSQP, DAQP: non-zero = active;
    ``rows``, when given, are those rows, found with the answer), else from the
    primal: rows within 1e-6 of their bound.
    """
    dual = qp.last_dual
    if rows is not None:
        active = rows
    elif dual is not None:
        found = np.empty(dual.shape[0], dtype=np.intp)
        active = found[: active_rows(dual, ACTIVE_MULTIPLIER, found)].tolist()
    else:
        active = _tight_rows(qp, dq, slack, dt)
    return _names(qp, active, dof_names) if active else ()


def _tight_rows(qp: PsdapfQP, dq: FloatArray, slack: FloatArray, dt: float) -> list[int]:
    """Rows within 1e-6 of their bound at ``dq`` (box, end-effector, blocks)."""
    nv, n_ee = qp.nv, qp.n_ee
    rows = nv + n_ee + qp.n_sep
    tight = np.empty(rows, dtype=bool)
    np.logical_or(
        dq >= qp.upper[:nv] - _TOLERANCE, dq <= qp.lower[:nv] + _TOLERANCE, out=tight[:nv]
    )
    moved = qp.A[nv:rows, :nv] @ dq  # every end-effector and block row at once
    moved[n_ee:] -= slack
    np.greater_equal(moved, qp.upper[nv:rows] - _TOLERANCE, out=tight[nv:])
    if qp.elastic or qp.ee_limit is None:
        tight[nv : nv + n_ee] = False  # the bound is lifted in the elastic problem
    elif n_ee:
        tight[nv : nv + n_ee] = moved[:n_ee] >= qp.ee_limit.bound(dt) - _TOLERANCE
    return list(np.flatnonzero(tight).tolist())


def _names(qp: PsdapfQP, active: list[int], dof_names: Sequence[str]) -> tuple[str, ...]:
    """The names of the ``active`` rows: joints, the end-effector bound, block rows."""
    nv, n_ee = qp.nv, qp.n_ee
    names: list[str] = []
    ee_named = False
    for row in active:
        if row < nv:
            names.append(dof_names[row])
        elif row < nv + n_ee:
            if not ee_named and qp.ee_limit is not None:
                names.append(qp.ee_limit.binding)
                ee_named = True
        else:
            names.extend(_block_row_name(qp, row - nv - n_ee))
    return tuple(names)


def _block_row_name(qp: PsdapfQP, i: int) -> list[str]:
    """The name of separation row ``i`` (none for an inactive row), from its block."""
    for block in qp.separation_limits:
        if i < block.n_rows:
            return [block.row_name(i)] if i < block.n_active else []
        i -= block.n_rows
    return []


__all__ = ["active_constraints"]
