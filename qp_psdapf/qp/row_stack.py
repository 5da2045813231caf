r"""The row blocks stacked into the QP, compiled: rows, slack weights, elastic caps.

Block :math:`b` owns rows :math:`[o_b, o_b + n_b)` of the separation part of the
constraint matrix. Its active rows are copied with their bounds and each gets the
linear slack weight of its kind, :math:`\rho_{1,k}`; the smallest bound among the
body rows (every kind but the environment) and among the measured ones (every kind
but the prediction) tell the solver whether standing still keeps every row and
whether a measured body needs the limits lifted. In the elastic problem each row's
slack is capped so that it gives way only as far as standing still,

.. math::

    0 \le s_k \le \max(-h_k, 0) \quad\text{(predicted rows: no cap)},

so :math:`G_k \Delta q \le \max(h_k, 0)`: the arm never closes on a body.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import mink
import numba
import numpy as np
import numpy.typing as npt

from .limits.base import ENVIRONMENT, NO_BOUND, ROW_KINDS, RowBlock

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

_PREDICTED = ROW_KINDS.index("predicted")


class RowStack(NamedTuple):
    r"""What :func:`stack_block` writes besides the rows, as it takes it.

    Attributes:
        penalties: The separation slacks' linear weights :math:`\rho_{1,k}` (a view of
            the QP's linear cost), (n,).
        row_kinds: The kind of every separation row (codes in ``ROW_KINDS``, -1
            inactive), (n,).
        kind_weight: The linear slack weight of each row kind, (len(ROW_KINDS),).
        lowest: ``(smallest body bound, smallest measured bound)`` of the last tick.
    """

    penalties: FloatArray
    row_kinds: IntArray
    kind_weight: FloatArray
    lowest: FloatArray

    @classmethod
    def of(cls, penalties: FloatArray, linear: float, predicted: float, path: float) -> RowStack:
        """For ``penalties`` (a view): weight ``linear``, ``predicted`` and ``path`` by kind."""
        weights = {"predicted": predicted, "path": path}
        kind_weight = np.array([weights.get(kind, linear) for kind in ROW_KINDS])
        n = penalties.shape[0]
        return cls(penalties, np.full(n, -1, dtype=np.intp), kind_weight, np.full(2, math.inf))

    def elastic_and_lifted(self) -> tuple[bool, bool]:
        """Whether the problem is elastic and the limits lifted, from the rows' bounds.

        Standing still (dq = 0) is inside the box and the end-effector bound always; it
        keeps every separation row exactly when all h >= 0. If not, the elastic problem
        (a slack on every separation row) is solved. When a row of the measured hand or
        forearm needs it (the person comes in faster than the damper allows, or is
        inside the bound), physical safety comes first and the psychological limits are
        lifted too (full URDF joint speeds, no end-effector speed or step bound). A
        prediction that appears on top of the arm is only an expectation: its rows
        yield, cheaply, but do not make the arm leap away. The slack caps: see the
        module's docstring.
        """
        lowest, lowest_measured = self.lowest.tolist()
        return lowest < 0.0, lowest_measured < 0.0

    def write_blocks(
        self,
        blocks: Sequence[RowBlock],
        configuration: mink.Configuration,
        dt: float,
        A: FloatArray,
        upper: FloatArray,
        first_row: int,
    ) -> None:
        """Each block's rows of this tick, stacked from ``first_row`` on, with their caps.

        The blocks in order (:func:`stack_block`), then the elastic slack caps
        (:func:`elastic_caps`).
        """
        offset = 0
        for block in blocks:
            count = block.compute_rows(configuration, dt)
            stack_block(
                block.G, block.h, block.kinds, count, A, upper, self.penalties,
                self.row_kinds, first_row, offset, self.kind_weight, self.lowest,
            )  # fmt: skip
            offset += block.n_rows
        elastic_caps(upper, first_row, self.row_kinds)


@numba.njit(cache=True)
def stack_block(
    G: FloatArray,
    h: FloatArray,
    kinds: IntArray,
    count: int,
    A: FloatArray,
    upper: FloatArray,
    penalties: FloatArray,
    row_kinds: IntArray,
    first_row: int,
    offset: int,
    kind_weight: FloatArray,
    lowest: FloatArray,
) -> None:
    """Copy one block's rows into ``A`` and ``upper`` at ``first_row + offset``.

    Args:
        G: The block's rows, (n_b, nv).
        h: Their bounds, (n_b,).
        kinds: Their kinds (codes in ``ROW_KINDS``), (n_b,).
        count: How many are active.
        A: The QP's constraint matrix (written).
        upper: The QP's upper bounds (written).
        penalties: The separation slacks' linear weights (written at ``offset``).
        row_kinds: The kind of every separation row, -1 inactive (written at ``offset``).
        first_row: Row of ``A`` where the separation rows start.
        offset: The block's first row among the separation rows; 0 resets ``lowest``.
        kind_weight: The linear slack weight of each row kind, (len(ROW_KINDS),).
        lowest: ``(smallest body bound, smallest measured bound)`` (updated).
    """
    if offset == 0:
        lowest[0] = np.inf
        lowest[1] = np.inf
    nv = G.shape[1]
    for i in range(G.shape[0]):
        row = first_row + offset + i
        for dof in range(nv):
            A[row, dof] = G[i, dof]
        upper[row] = h[i]
        if i < count:
            kind = kinds[i]
            row_kinds[offset + i] = kind
            penalties[offset + i] = kind_weight[kind]
            if kind != ENVIRONMENT:  # never negative (see EnvironmentClearanceLimit)
                lowest[0] = min(lowest[0], h[i])
                if kind != _PREDICTED:
                    lowest[1] = min(lowest[1], h[i])
        else:
            row_kinds[offset + i] = -1
            penalties[offset + i] = kind_weight[0]


@numba.njit(cache=True)
def elastic_caps(upper: FloatArray, first_row: int, row_kinds: IntArray) -> None:
    r"""The slack caps :math:`\max(-h_k, 0)` (predicted rows: none) after the rows."""
    n = row_kinds.shape[0]
    for i in range(n):
        cap = max(-upper[first_row + i], 0.0)
        upper[first_row + n + i] = NO_BOUND if row_kinds[i] == _PREDICTED else cap


__all__ = ["RowStack", "elastic_caps", "stack_block"]
