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

from .solver import PsdapfQP

FloatArray = npt.NDArray[np.float64]

_TOLERANCE = 1e-6


def active_constraints(
    qp: PsdapfQP, dq: FloatArray, slack: FloatArray, dt: float, dof_names: Sequence[str]
) -> tuple[str, ...]:
    """Names of the constraints active at the solution ``dq`` (with row slacks ``slack``).

    From OSQP's multipliers when available (non-zero = active), else from the primal:
    rows within 1e-6 of their bound.
    """
    nv, n_ee = qp.nv, qp.n_ee
    dual = qp.last_dual
    if dual is not None:
        active = np.flatnonzero(np.abs(dual) > 1e-9).tolist()
    else:
        box = (dq >= qp.upper[:nv] - _TOLERANCE) | (dq <= qp.lower[:nv] + _TOLERANCE)
        active = np.flatnonzero(box).tolist()
        if n_ee and not qp.elastic and qp.ee_limit is not None:
            ee = qp.A[nv : nv + n_ee, :nv] @ dq >= qp.ee_limit.bound(dt) - _TOLERANCE
            active += (nv + np.flatnonzero(ee)).tolist()
        offset = nv + n_ee
        for block in qp.separation_limits:
            count = block.n_active
            if count:
                rows = slice(offset, offset + count)
                gaps = qp.A[rows, :nv] @ dq - slack[offset - nv - n_ee : offset - nv - n_ee + count]
                tight = gaps >= qp.upper[rows] - _TOLERANCE
                active += (offset + np.flatnonzero(tight)).tolist()
            offset += block.n_rows
    if not active:
        return ()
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
            i = row - nv - n_ee
            for block in qp.separation_limits:
                if i < block.n_rows:
                    if i < block.n_active:
                        names.append(block.row_names[i])
                    break
                i -= block.n_rows
    return tuple(names)


__all__ = ["active_constraints"]
