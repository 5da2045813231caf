r"""Smoothing a stream of expression scores: median filter, hysteresis band, dwell times.

The scores are median-filtered over the last few valid frames (one outlier frame
cannot move a median of three), then pass a hysteresis band (enter an expression
at :math:`z \ge 1/2 + h`, leave it below :math:`1/2 - h`) and a dwell time (a new
expression must be proposed for ``onset_time`` before it is adopted, a return to
neutral for ``release_time``). Plain floats throughout: this runs once per frame
inside the control loop.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..state import Expression
from .results import ExpressionResult
from .rules import DECISION_POINT

_TIME_EPS = 1e-9  # [s] so that dwell times equal to a whole number of frames count as reached


@dataclass
class _SmootherState:
    current: Expression = Expression.NEUTRAL
    candidate: Expression | None = None
    candidate_since: float = 0.0
    last_t: float | None = None
    buffer: deque[list[float]] = field(default_factory=deque)


class ExpressionSmoother:
    """The streaming state of :class:`~qp_psdapf.human.expression.ExpressionClassifier`.

    Args:
        expressions: The expression of each score, in score order.
        spans: :math:`e_k - n_k` of each score's rule [0–5].
        hysteresis: Half-width :math:`h` of the band around the decision point [-].
        onset_time: How long a new expression must be proposed before it is
            adopted [s].
        release_time: How long neutral must be proposed before an expression is
            released [s].
        median_frames: Valid frames the scores are median-filtered over.
        max_gap: A gap between valid frames longer than this restarts the filter [s].
    """

    def __init__(
        self,
        expressions: tuple[Expression, ...],
        spans: Sequence[float],
        *,
        hysteresis: float,
        onset_time: float,
        release_time: float,
        median_frames: int,
        max_gap: float,
    ) -> None:
        self.expressions = expressions
        self.hysteresis = hysteresis
        self.onset_time = onset_time
        self.release_time = release_time
        self.median_frames = median_frames
        self.max_gap = max_gap
        self._span_list = list(spans)
        self._state = _SmootherState(buffer=deque(maxlen=self.median_frames))

    def reset(self) -> None:
        """Forget the smoothing state (back to neutral)."""
        self._state = _SmootherState(buffer=deque(maxlen=self.median_frames))

    @property
    def current(self) -> Expression:
        """The smoothed expression after the last step."""
        return self._state.current

    def step(self, t: float, zs: list[float] | None) -> ExpressionResult:
        """Feed one frame's scores; return the smoothed expression.

        Args:
            t: The frame's time [s].
            zs: Its normalised scores :math:`z_k`, or ``None`` for a lost face. A
                non-finite score, or a time not after the previous valid frame's
                (stale), counts as lost too: the state is left as it is.

        Returns:
            The expression at ``t``.
        """
        st = self._state
        if (
            zs is None
            or not all(math.isfinite(v) for v in zs)
            or (st.last_t is not None and t <= st.last_t)
        ):
            return ExpressionResult(
                st.current, 1, 0.0, False, np.full(len(self.expressions), np.nan)
            )
        if st.last_t is not None and t - st.last_t > self.max_gap:
            st.buffer.clear()
            st.candidate = None
        st.last_t = t
        st.buffer.append(zs)
        z_med = _median_columns(st.buffer) if len(st.buffer) > 1 else zs
        proposal = self._propose(z_med)
        if proposal == st.current:
            st.candidate = None
        else:
            if st.candidate != proposal:
                st.candidate, st.candidate_since = proposal, t
            needed = self.release_time if proposal == Expression.NEUTRAL else self.onset_time
            if t - st.candidate_since >= needed - _TIME_EPS:
                st.current, st.candidate = proposal, None
        if st.current == Expression.NEUTRAL:
            margin = DECISION_POINT - max(z_med)
        else:
            margin = z_med[self.expressions.index(st.current)] - DECISION_POINT
        confidence = min(1.0, max(0.0, 0.5 + margin))
        return ExpressionResult(
            st.current, int(st.current != Expression.NEUTRAL), confidence, True, np.array(z_med)
        )

    def _propose(self, z: Sequence[float]) -> Expression:
        """The expression the (filtered) scores ask for, with the hysteresis band.

        The current expression holds while its score stays at or above
        :math:`1/2 - h`; another one takes over when it scores at least
        :math:`1/2 + h` and has the larger intensity excess.
        """
        current = self._state.current
        enter = DECISION_POINT + self.hysteresis
        stay = DECISION_POINT - self.hysteresis
        best, best_excess = -1, -math.inf
        for k, (zk, span) in enumerate(zip(z, self._span_list, strict=True)):
            if zk >= enter and (zk - DECISION_POINT) * span > best_excess:
                best, best_excess = k, (zk - DECISION_POINT) * span
        if current != Expression.NEUTRAL:
            c = self.expressions.index(current)
            if z[c] >= stay:
                if (
                    best >= 0
                    and best != c
                    and best_excess > (z[c] - DECISION_POINT) * self._span_list[c]
                ):
                    return self.expressions[best]
                return current
        if best >= 0:
            return self.expressions[best]
        return Expression.NEUTRAL


def _median_columns(rows: Sequence[Sequence[float]]) -> list[float]:
    """Per-column median of a few rows (the mean of the middle two for an even count)."""
    n = len(rows)
    m = n // 2
    out = []
    for column in zip(*rows, strict=True):
        ordered = sorted(column)
        out.append(ordered[m] if n % 2 else 0.5 * (ordered[m - 1] + ordered[m]))
    return out
