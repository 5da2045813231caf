"""The paper's AU-table expression classifier: scoring, classification, streaming.

See :mod:`qp_psdapf.human.expression` for the rule, the thresholds and the smoothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numba
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError, DataError
from ..openface import AU_INTENSITY_MAX, AU_NAMES, OpenFaceFrame, OpenFaceTrack
from ..state import Expression
from .calibration import CALIBRATION_CANDIDATES, ExpressionCalibration, calibrated_rules
from .results import ExpressionResult, ExpressionTrack
from .rules import DECISION_POINT, PAPER_RULES, ExpressionRule
from .smoothing import ExpressionSmoother

FloatArray = npt.NDArray[np.float64]

# The constructor's smoothing parameters (attributes of the same names).
_SMOOTHING = ("hysteresis", "onset_time", "release_time", "median_frames", "max_gap")


class ExpressionClassifier:
    """The paper's AU-table expression classifier, with calibration and smoothing.

    Usable frame by frame (:meth:`update`, stateful) or over whole tracks
    (:meth:`classify`, vectorised and unsmoothed; :meth:`classify_track`,
    smoothed exactly as :meth:`update` would).

    Args:
        rules: One :class:`ExpressionRule` per expression; default
            :data:`PAPER_RULES`.
        au_scale: Top of the source's AU scale: 5.0 for OpenFace, 1.0 for files
            rescaled to 0–1 (see :func:`detect_au_scale`).
        hysteresis: Half-width :math:`h` of the band around the decision point [-].
        onset_time: How long a new expression must be proposed before it is
            adopted [s].
        release_time: How long neutral must be proposed before an expression is
            released [s].
        median_frames: Valid frames the scores are median-filtered over (odd, >= 1).
        max_gap: A gap between valid frames longer than this restarts the filter [s].
        calibration: The templates the rules came from, when calibrated.
    """

    def __init__(
        self,
        rules: Sequence[ExpressionRule] = PAPER_RULES,
        *,
        au_scale: float = AU_INTENSITY_MAX,
        hysteresis: float = 0.1,
        onset_time: float = 0.1,
        release_time: float = 0.3,
        median_frames: int = 3,
        max_gap: float = 0.5,
        calibration: ExpressionCalibration | None = None,
    ) -> None:
        rules = tuple(rules)
        if not rules:
            raise ConfigError("ExpressionClassifier: at least one rule is needed")
        expressions = [r.expression for r in rules]
        if len(set(expressions)) != len(expressions):
            raise ConfigError("ExpressionClassifier: one rule per expression")
        if not (np.isfinite(au_scale) and au_scale > 0.0):
            raise ConfigError(f"ExpressionClassifier: au_scale must be > 0, got {au_scale!r}")
        if not 0.0 <= hysteresis < DECISION_POINT:
            raise ConfigError(
                f"ExpressionClassifier: hysteresis must be in [0, 0.5), got {hysteresis}"
            )
        for name, value in (("onset_time", onset_time), ("release_time", release_time)):
            if not (np.isfinite(value) and value >= 0.0):
                raise ConfigError(f"ExpressionClassifier: {name} must be >= 0 s, got {value!r}")
        if median_frames < 1 or median_frames % 2 == 0:
            raise ConfigError(
                f"ExpressionClassifier: median_frames must be odd and >= 1, got {median_frames}"
            )
        if not max_gap > 0.0:
            raise ConfigError(f"ExpressionClassifier: max_gap must be > 0 s, got {max_gap!r}")
        self.rules = rules
        self.au_scale = float(au_scale)
        self.hysteresis = float(hysteresis)
        self.onset_time = float(onset_time)
        self.release_time = float(release_time)
        self.median_frames = int(median_frames)
        self.max_gap = float(max_gap)
        self.calibration = calibration
        # s_k = (row k of W) @ AU / |S_k|, W marking each rule's action units.
        self._members = np.zeros((len(rules), len(AU_NAMES)))
        for k, rule in enumerate(rules):
            for name in rule.action_units:
                self._members[k, AU_NAMES.index(name)] = 1.0
        self._counts = self._members.sum(axis=1)
        self._to_five = AU_INTENSITY_MAX / self.au_scale
        # Each rule's AUs by column (-1 past its last), for the per-frame scores.
        width = max(len(r.action_units) for r in rules)
        self._rule_columns = np.full((len(rules), width), -1, dtype=np.intp)
        for k, rule in enumerate(rules):
            for i, name in enumerate(rule.action_units):
                self._rule_columns[k, i] = AU_NAMES.index(name)
        self._neutral = np.array([r.neutral for r in rules])
        self._span = np.array([r.expressed - r.neutral for r in rules])
        self._span_list = [float(v) for v in self._span]
        self._expressions = tuple(r.expression for r in rules)
        self._au = np.zeros(len(AU_NAMES))
        self._scores = np.zeros(len(rules))
        self._frame_scores(self._au)  # the kernel compiled or loaded now, not in the loop
        self._smoother = ExpressionSmoother(
            self._expressions,
            self._span_list,
            hysteresis=self.hysteresis,
            onset_time=self.onset_time,
            release_time=self.release_time,
            median_frames=self.median_frames,
            max_gap=self.max_gap,
        )

    # ---------------------------------------------------------------- construction

    @classmethod
    def calibrate(
        cls,
        samples: Mapping[Expression, npt.ArrayLike],
        *,
        au_scale: float = AU_INTENSITY_MAX,
        trim: int = 1,
        n_action_units: int = 3,
        candidates: Sequence[str] = CALIBRATION_CANDIDATES,
        min_response: float = 0.1,
        hysteresis: float = 0.1,
        onset_time: float = 0.1,
        release_time: float = 0.3,
        median_frames: int = 3,
        max_gap: float = 0.5,
    ) -> ExpressionClassifier:
        r"""Build a per-person classifier from recorded frames (the paper's protocol).

        The templates and the kept AUs are those of
        :func:`~qp_psdapf.human.expression.calibration.calibrated_rules`.

        Args:
            samples: Frames per expression, each shape (N, 17) in
                :data:`AU_NAMES` order, on the ``au_scale`` scale. Must contain
                ``NEUTRAL`` and at least one other expression.
            au_scale: Scale of the samples (and of the frames the classifier will see).
            trim: Values dropped at each end of each AU (the paper drops 1).
            n_action_units: AUs kept per expression (the paper keeps 3).
            candidates: AUs that may be kept.
            min_response: Smallest :math:`e_k - n_k` accepted [0–5]; below it the
                expression cannot be told from neutral and calibration fails.
            hysteresis: As for the constructor.
            onset_time: As for the constructor [s].
            release_time: As for the constructor [s].
            median_frames: As for the constructor.
            max_gap: As for the constructor [s].

        Returns:
            The calibrated classifier; its :attr:`calibration` keeps the templates.

        Raises:
            ConfigError: On missing neutral frames, too few frames, wrong shapes,
                unknown candidates, or an expression that does not differ from neutral.
        """
        rules, calibration = calibrated_rules(
            samples,
            au_scale=au_scale,
            trim=trim,
            n_action_units=n_action_units,
            candidates=candidates,
            min_response=min_response,
        )
        return cls(
            rules,
            au_scale=au_scale,
            hysteresis=hysteresis,
            onset_time=onset_time,
            release_time=release_time,
            median_frames=median_frames,
            max_gap=max_gap,
            calibration=calibration,
        )

    def with_au_scale(self, au_scale: float) -> ExpressionClassifier:
        """A fresh classifier with the same rules and smoothing for another AU scale."""
        smoothing = {name: getattr(self, name) for name in _SMOOTHING}
        return ExpressionClassifier(
            self.rules, au_scale=au_scale, calibration=self.calibration, **smoothing
        )

    # ---------------------------------------------------------------- per-frame scoring

    @property
    def expressions(self) -> tuple[Expression, ...]:
        """The expression of each rule, in :attr:`ExpressionResult.scores` order."""
        return self._expressions

    def scores(self, au_intensity: npt.ArrayLike) -> FloatArray:
        r"""Normalised scores :math:`z_k` of frames, vectorised.

        Args:
            au_intensity: AU intensities, shape (..., 17), :data:`AU_NAMES` order,
                on this classifier's ``au_scale``.

        Returns:
            :math:`z_k`, shape (..., number of rules) [-].
        """
        au = np.asarray(au_intensity, dtype=float)
        if au.shape[-1:] != (len(AU_NAMES),):
            raise DataError(
                f"scores: AU intensities must have {len(AU_NAMES)} columns, got {au.shape}"
            )
        s = (au @ self._members.T) / self._counts
        if self._to_five != 1.0:
            s = s * self._to_five
        return np.asarray((s - self._neutral) / self._span)

    def classify(self, au_intensity: npt.ArrayLike) -> ExpressionTrack:
        """Classify frames independently (no smoothing), vectorised.

        Right for still images; for video prefer :meth:`classify_track`. Rows with
        a NaN are returned as invalid.

        Args:
            au_intensity: Shape (n, 17) (or (17,) for one frame).

        Returns:
            The per-frame expressions.
        """
        z = np.atleast_2d(self.scores(au_intensity))
        valid = np.all(np.isfinite(z), axis=1)
        z_safe = np.where(np.isfinite(z), z, -np.inf)
        rows = np.arange(len(z))
        fired = z_safe >= DECISION_POINT
        excess = np.where(fired, (z_safe - DECISION_POINT) * self._span, -np.inf)
        best = np.argmax(excess, axis=1)
        detected = valid & np.any(fired, axis=1)
        z_max = np.max(z_safe, axis=1)
        codes = np.array([int(e) for e in self.expressions], dtype=np.int64)
        expression = np.where(detected, codes[best], int(Expression.NEUTRAL))
        margin = np.where(detected, z_safe[rows, best] - DECISION_POINT, DECISION_POINT - z_max)
        confidence = np.where(valid, np.clip(0.5 + margin, 0.0, 1.0), 0.0)
        e_x = np.where(valid, (expression != Expression.NEUTRAL).astype(np.int64), 1)
        return ExpressionTrack(
            expression.astype(np.int64), e_x.astype(np.int64), confidence, valid, z
        )

    # ---------------------------------------------------------------- streaming

    def reset(self) -> None:
        """Forget the smoothing state (back to neutral)."""
        self._smoother.reset()

    @property
    def current(self) -> Expression:
        """The smoothed expression after the last update."""
        return self._smoother.current

    def update(self, frame: OpenFaceFrame) -> ExpressionResult:
        """Feed one frame; return the smoothed expression.

        A lost (invalid) frame leaves the filter as it is and returns the held
        expression with :math:`E_x = 1` and confidence 0. A frame whose time is
        not after the previous valid frame's is treated the same way (stale).
        A frame without AU values is treated as lost.

        Args:
            frame: The next frame.

        Returns:
            The expression at ``frame.t``.
        """
        if not frame.valid or frame.au_intensity is None:
            return self._smoother.step(frame.t, None)
        return self._smoother.step(frame.t, self._frame_scores(frame.au_intensity))

    def classify_track(self, track: OpenFaceTrack) -> ExpressionTrack:
        """Smoothed expressions for a whole track, as repeated :meth:`update` would give.

        Starts from a reset state and leaves the classifier in the state after
        the last frame. An image sequence (all timestamps equal) has no time
        axis to smooth along and is classified frame by frame with :meth:`classify`.

        Raises:
            DataError: If the track has no AU columns.
        """
        if track.au_intensity is None:
            raise DataError(f"classify_track: {track.path} has no AU columns")
        if track.is_image_sequence:
            raw = self.classify(track.au_intensity)
            valid = raw.valid & track.valid
            return ExpressionTrack(
                raw.expression,
                np.where(valid, raw.e_x, 1).astype(np.int64),
                np.where(valid, raw.confidence, 0.0),
                valid,
                raw.scores,
            )
        self.reset()
        n = len(track)
        expression = np.zeros(n, dtype=np.int64)
        e_x = np.zeros(n, dtype=np.int64)
        confidence = np.zeros(n)
        valid = np.zeros(n, dtype=bool)
        scores = np.full((n, len(self.rules)), np.nan)
        for k in range(n):
            z = self._frame_scores(track.au_intensity[k]) if track.valid[k] else None
            r = self._smoother.step(float(track.timestamp[k]), z)
            expression[k], e_x[k], confidence[k], valid[k] = (
                int(r.expression),
                r.e_x,
                r.confidence,
                r.valid,
            )
            scores[k] = r.scores
        return ExpressionTrack(expression, e_x, confidence, valid, scores)

    def _frame_scores(self, au_intensity: npt.ArrayLike) -> FloatArray:
        """:meth:`scores` of one frame (:func:`frame_scores`), into a buffer reused each frame.

        The frame's values are copied into a buffer of their own first: one compiled
        variant serves every frame (a read-only, integer or strided array would each
        make numba compile another).

        Raises:
            DataError: Not one value per AU.
        """
        au = au_intensity if type(au_intensity) is np.ndarray else np.asarray(au_intensity)
        if au.shape != (len(AU_NAMES),):
            raise DataError(
                f"update: AU intensities must have {len(AU_NAMES)} values, got shape {au.shape}"
            )
        self._au[:] = au
        frame_scores(self._au, self._rule_columns, self._neutral, self._span, self._to_five,
                     self._scores)  # fmt: skip
        return self._scores


@numba.njit(cache=True)
def frame_scores(
    au: FloatArray,
    columns: npt.NDArray[np.intp],
    neutral: FloatArray,
    span: FloatArray,
    to_five: float,
    out: FloatArray,
) -> None:
    r"""The scores :math:`z_k = (s_k - n_k) / (e_k - n_k)` of one frame.

    :math:`s_k = \frac{1}{|S_k|} \sum_{i \in S_k} \mathrm{AU}_i \cdot \frac{5}{\sigma}`,
    summed in the rule's order (as :meth:`ExpressionClassifier.scores` does, to the bit).

    Args:
        au: The frame's 17 AU intensities, :data:`AU_NAMES` order.
        columns: Each rule's AU columns, -1 past its last, (rules, width).
        neutral: :math:`n_k`, (rules,).
        span: :math:`e_k - n_k`, (rules,).
        to_five: :math:`5 / \sigma`.
        out: Written, :math:`z_k`, (rules,).
    """
    for k in range(columns.shape[0]):
        total = 0.0
        count = 0
        for i in range(columns.shape[1]):
            column = columns[k, i]
            if column < 0:
                break
            total += au[column]
            count += 1
        out[k] = (total / count * to_five - neutral[k]) / span[k]
