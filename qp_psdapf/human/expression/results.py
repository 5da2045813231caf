"""What the expression classifier reports: one frame, or a whole track."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..state import Expression

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


class ExpressionResult(NamedTuple):
    """The expression at one frame.

    Attributes:
        expression: The (smoothed) expression.
        e_x: The paper's :math:`E_x`: 0 for a normal (neutral) face, 1 otherwise or
            when the face is lost.
        confidence: Confidence of ``expression`` in [0, 1]; 0 for a lost face.
        valid: Whether the frame had a usable face.
        scores: The normalised scores :math:`z_k`, one per rule [-] (NaN when lost).
    """

    expression: Expression
    e_x: int
    confidence: float
    valid: bool
    scores: FloatArray


class ExpressionTrack(NamedTuple):
    """Expressions over a whole track; every array has the frame count first.

    Attributes:
        expression: :class:`~qp_psdapf.human.state.Expression` codes, shape (n,).
        e_x: The paper's :math:`E_x`, shape (n,).
        confidence: Shape (n,) [0–1].
        valid: Shape (n,).
        scores: Normalised scores :math:`z_k`, shape (n, number of rules).
    """

    expression: IntArray
    e_x: IntArray
    confidence: FloatArray
    valid: BoolArray
    scores: FloatArray

    def counts(self) -> dict[Expression, int]:
        """Number of valid frames showing each expression."""
        codes = self.expression[self.valid]
        return {e: int(np.count_nonzero(codes == e)) for e in Expression}
