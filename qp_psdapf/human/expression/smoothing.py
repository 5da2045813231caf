r"""Smoothing a stream of expression scores: median filter, hysteresis band, dwell times.

The scores are median-filtered over the last few valid frames (one outlier frame
cannot move a median of three), then pass a hysteresis band (enter an expression
at :math:`z \ge 1/2 + h`, leave it below :math:`1/2 - h`) and a dwell time (a new
expression must be proposed for ``onset_time`` before it is adopted, a return to
neutral for ``release_time``). This runs once per face frame inside the control
loop: one compiled step (:func:`smoothed_expression`) on the filter's state, kept in
arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np
import numpy.typing as npt

from ...core.exceptions import DataError
from ..state import Expression
from .results import ExpressionResult
from .rules import DECISION_POINT

FloatArray = npt.NDArray[np.float64]

_TIME_EPS = 1e-9  # [s] so that dwell times equal to a whole number of frames count as reached

# The filter's state, one float each: the current expression's code, the candidate's
# (-1: none) and since when [s], whether a valid frame was seen and its time [s], and
# the ring buffer's fill and next row.
CURRENT, CANDIDATE, CANDIDATE_SINCE, HAS_LAST, LAST_T, FILLED, NEXT_ROW = range(7)
_STATE_SIZE = 7
# The settings: h, the onset and release times [s], the largest gap [s].
HYSTERESIS, ONSET_TIME, RELEASE_TIME, MAX_GAP = range(4)

_NEUTRAL = int(Expression.NEUTRAL)
_BY_CODE = {int(e): e for e in Expression}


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
        if len(spans) != len(expressions):
            raise DataError(
                f"ExpressionSmoother: {len(expressions)} expressions but {len(spans)} spans"
            )
        self.expressions = expressions
        self.hysteresis = hysteresis
        self.onset_time = onset_time
        self.release_time = release_time
        self.median_frames = median_frames
        self.max_gap = max_gap
        n = len(expressions)
        self._codes = np.array([int(e) for e in expressions], dtype=np.intp)
        self._spans = np.array(spans, dtype=float)
        self._settings = np.array([hysteresis, onset_time, release_time, max_gap], dtype=float)
        self._state = np.zeros(_STATE_SIZE)
        self._buffer = np.zeros((median_frames, n))
        self._scores = np.zeros(n)
        self._z_med = np.zeros(n)
        self.step(0.0, self._scores)  # the kernel compiled or loaded now, not in the loop
        self.reset()

    def reset(self) -> None:
        """Forget the smoothing state (back to neutral)."""
        self._state[:] = 0.0
        self._state[CURRENT] = _NEUTRAL
        self._state[CANDIDATE] = -1.0

    @property
    def current(self) -> Expression:
        """The smoothed expression after the last step."""
        return _BY_CODE[int(self._state[CURRENT])]

    def step(self, t: float, zs: Sequence[float] | FloatArray | None) -> ExpressionResult:
        """Feed one frame's scores; return the smoothed expression.

        Args:
            t: The frame's time [s].
            zs: Its normalised scores :math:`z_k`, one per expression, or ``None`` for a
                lost face. A non-finite score, or a time not after the previous valid
                frame's (stale), counts as lost too: the state is left as it is.

        Returns:
            The expression at ``t``.

        Raises:
            DataError: ``zs`` does not hold one score per expression.
        """
        n = self._codes.shape[0]
        confidence = -1.0
        if zs is not None:
            z = zs if type(zs) is np.ndarray else np.asarray(zs, dtype=float)
            if z.shape != (n,):
                raise DataError(f"ExpressionSmoother: {n} scores expected, got shape {z.shape}")
            self._scores[:] = z  # one compiled variant for every input (see _frame_scores)
            confidence = smoothed_expression(
                self._state, self._buffer, float(t), self._scores, self._codes, self._spans,
                self._settings, self._z_med,
            )  # fmt: skip
        current = _BY_CODE[int(self._state[CURRENT])]
        if confidence < 0.0:
            return ExpressionResult(current, 1, 0.0, False, np.full(n, math.nan))
        return ExpressionResult(
            current, int(current != Expression.NEUTRAL), confidence, True, self._z_med.copy()
        )


@numba.njit(cache=True)
def smoothed_expression(
    state: FloatArray,
    buffer: FloatArray,
    t: float,
    zs: FloatArray,
    codes: npt.NDArray[np.intp],
    spans: FloatArray,
    settings: FloatArray,
    z_med: FloatArray,
) -> float:
    r"""One frame through the median filter, the hysteresis band and the dwell times.

    The expression the filtered scores :math:`\tilde z` propose: the current one
    :math:`c` while :math:`\tilde z_c \ge 1/2 - h`, unless another scores at least
    :math:`1/2 + h` with a larger intensity excess :math:`(\tilde z_k - 1/2)(e_k - n_k)`;
    else the one of largest excess among those at or above :math:`1/2 + h`; else
    neutral. A proposal other than :math:`c` is adopted once made for ``onset_time``
    (``release_time`` for neutral).

    Args:
        state: The filter's state (module constants), updated.
        buffer: The last valid frames' scores, (median_frames, n), a ring; updated.
        t: The frame's time [s].
        zs: Its scores :math:`z_k`, (n,).
        codes: The expression code of each score, (n,).
        spans: :math:`e_k - n_k` of each score, (n,).
        settings: ``(h, onset_time, release_time, max_gap)``.
        z_med: Written, the filtered scores (valid frames only).

    Returns:
        The confidence :math:`\mathrm{clip}(1/2 + m, 0, 1)` of the expression now in
        ``state``; -1 for a frame counted as lost (a score not finite, or stale), which
        leaves the state as it was.
    """
    n = zs.shape[0]
    for k in range(n):
        if not math.isfinite(zs[k]):
            return -1.0
    has_last = state[HAS_LAST] != 0.0
    if has_last and t <= state[LAST_T]:
        return -1.0
    if has_last and t - state[LAST_T] > settings[MAX_GAP]:
        state[FILLED] = 0.0
        state[CANDIDATE] = -1.0
    state[HAS_LAST] = 1.0
    state[LAST_T] = t
    _push_and_filter(state, buffer, zs, z_med)
    current = int(state[CURRENT])
    proposal = _proposal(z_med, codes, spans, current, settings[HYSTERESIS])

    # The dwell times.
    if proposal == current:
        state[CANDIDATE] = -1.0
    else:
        if int(state[CANDIDATE]) != proposal:
            state[CANDIDATE] = proposal
            state[CANDIDATE_SINCE] = t
        needed = settings[RELEASE_TIME] if proposal == _NEUTRAL else settings[ONSET_TIME]
        if t - state[CANDIDATE_SINCE] >= needed - _TIME_EPS:
            state[CURRENT] = proposal
            state[CANDIDATE] = -1.0
            current = proposal

    if current == _NEUTRAL:
        highest = -math.inf
        for k in range(n):
            highest = max(highest, z_med[k])
        margin = DECISION_POINT - highest
    else:
        margin = z_med[_index_of(codes, current)] - DECISION_POINT
    return min(1.0, max(0.0, 0.5 + margin))


@numba.njit(cache=True, inline="always")
def _push_and_filter(
    state: FloatArray, buffer: FloatArray, zs: FloatArray, z_med: FloatArray
) -> None:
    """``zs`` into the ring; ``z_med`` the per-score median of the filled rows.

    Oldest first, by a stable insertion sort, as ``sorted`` would; the mean of the
    middle two for an even count.
    """
    rows = buffer.shape[0]
    row = int(state[NEXT_ROW])
    buffer[row, :] = zs
    state[NEXT_ROW] = (row + 1) % rows
    filled = min(int(state[FILLED]) + 1, rows)
    state[FILLED] = filled
    oldest = (row + 1 - filled) % rows
    column = np.empty(filled)
    middle = filled // 2
    for k in range(zs.shape[0]):
        for i in range(filled):
            value = buffer[(oldest + i) % rows, k]
            j = i
            while j > 0 and column[j - 1] > value:
                column[j] = column[j - 1]
                j -= 1
            column[j] = value
        z_med[k] = column[middle] if filled % 2 else 0.5 * (column[middle - 1] + column[middle])


@numba.njit(cache=True, inline="always")
def _proposal(
    z_med: FloatArray,
    codes: npt.NDArray[np.intp],
    spans: FloatArray,
    current: int,
    hysteresis: float,
) -> int:
    """The expression code the filtered scores propose, with the hysteresis band."""
    enter = DECISION_POINT + hysteresis
    stay = DECISION_POINT - hysteresis
    best, best_excess = -1, -math.inf
    for k in range(z_med.shape[0]):
        if z_med[k] >= enter and (z_med[k] - DECISION_POINT) * spans[k] > best_excess:
            best, best_excess = k, (z_med[k] - DECISION_POINT) * spans[k]
    proposal = _NEUTRAL if best < 0 else codes[best]
    if current != _NEUTRAL:
        c = _index_of(codes, current)
        if z_med[c] >= stay:
            overtaken = (
                best >= 0 and best != c and best_excess > (z_med[c] - DECISION_POINT) * spans[c]
            )
            proposal = codes[best] if overtaken else current
    return proposal


@numba.njit(cache=True, inline="always")
def _index_of(codes: npt.NDArray[np.intp], code: int) -> int:
    """The first score of expression ``code``."""
    for k in range(codes.shape[0]):
        if codes[k] == code:
            return k
    return -1


__all__ = ["ExpressionSmoother", "smoothed_expression"]
