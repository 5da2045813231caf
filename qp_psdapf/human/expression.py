r"""Facial expression from OpenFace action units (paper, Sec. III-B, Table I).

The paper recognises three expressions from the sum of three characteristic
action units (AUs) each, and calls every other face neutral:

===========  ======================
Happy        AU06 + AU07 + AU12
Sad          AU04 + AU15 + AU17
Surprise     AU01 + AU02 + AU25
===========  ======================

It gives no thresholds. Here each expression :math:`k` has a rule
(:class:`ExpressionRule`): its AU set :math:`S_k`, the mean intensity
:math:`n_k` those AUs show on the person's neutral face and the mean
:math:`e_k` they show when the expression is posed. A frame's score is the
mean intensity of the set, normalised between the two,

.. math::

    s_k = \frac{1}{|S_k|} \sum_{i \in S_k} \frac{5}{\sigma}\, \mathrm{AU}_i, \qquad
    z_k = \frac{s_k - n_k}{e_k - n_k},

(:math:`\sigma` the AU scale of the source, 5 for OpenFace, 1 for rescaled
files). Expression :math:`k` *fires* when :math:`z_k \ge 1/2` (its AUs are
closer to the posed template than to neutral); the frame shows the firing
expression with the largest excess intensity over its threshold,

.. math::

    E = \arg\max_{k:\, z_k \ge 1/2} \; (z_k - \tfrac12)(e_k - n_k),

and is neutral when none fires. (With the default rules all spans
:math:`e_k - n_k` are equal and this is :math:`\arg\max_k z_k`; after a
calibration in which one expression barely differs from neutral, comparing
normalised scores would let that expression win on any face.)

**Default thresholds** (:data:`PAPER_RULES`): the paper's AU sets with
:math:`n_k = 0` and :math:`e_k = 2`, so an expression is detected when its three
AUs average at least 1.0. OpenFace's 0–5 intensities follow the FACS A–E scale
(1 = A "trace", 2 = B "slight"); the default thus asks for "slight" evidence
as the template and decides at "trace". This comes from the FACS scale, not
from data: no labelled faces were used to choose it.

**Per-person calibration** (:meth:`ExpressionClassifier.calibrate`) follows the
paper: record frames of each expression and of the neutral face, drop each AU's
maximum and minimum, average the rest (:func:`trimmed_mean`), and keep for each
expression the three AUs that respond most relative to neutral; :math:`n_k` and
:math:`e_k` are then the neutral and expression templates' means over those AUs.

**Smoothing** (streaming :meth:`ExpressionClassifier.update`, whole-track
:meth:`ExpressionClassifier.classify_track`): the scores are median-filtered over
the last three valid frames (one outlier frame cannot move a median of three),
then pass a hysteresis band (enter an expression at
:math:`z \ge 1/2 + h`, leave it below :math:`1/2 - h`) and a dwell time (a new
expression must be proposed for ``onset_time`` before it is adopted, a return to
neutral for ``release_time``). Entering an abnormal expression is quicker than
leaving it: the abnormal state slows the robot, which is the cautious side.

Output: the expression, the paper's :math:`E_x` (0 for neutral, 1 otherwise, and 1
for a lost face), and a confidence :math:`\mathrm{clip}(1/2 + m, 0, 1)` where
:math:`m` is how far the deciding score lies beyond the decision point in
template units (:math:`z_E - 1/2` for an expression :math:`E`,
:math:`1/2 - \max_k z_k` for neutral): 0.5 on the boundary, 1 at the template.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from .openface import AU_INTENSITY_MAX, AU_NAMES, OpenFaceFrame, OpenFaceTrack
from .state import Expression

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

_TIME_EPS = 1e-9  # [s] so that dwell times equal to a whole number of frames count as reached

DECISION_POINT = 0.5
"""Normalised score :math:`z_k` at which a frame counts as showing expression :math:`k` [-]."""


@dataclass(frozen=True)
class ExpressionRule:
    """How one expression is recognised from its characteristic action units.

    Attributes:
        expression: The expression this rule detects (not ``NEUTRAL``).
        action_units: Its AU columns, e.g. ``("AU06_r", "AU07_r", "AU12_r")``.
        neutral: :math:`n_k`, their mean intensity on the neutral face [0–5].
        expressed: :math:`e_k`, their mean intensity when the expression is
            posed [0–5]; must exceed ``neutral``.
    """

    expression: Expression
    action_units: tuple[str, ...]
    neutral: float = 0.0
    expressed: float = 2.0

    def __post_init__(self) -> None:
        if self.expression == Expression.NEUTRAL:
            raise ConfigError("ExpressionRule: neutral is the absence of a rule, not a rule")
        if not self.action_units:
            raise ConfigError(f"ExpressionRule {self.expression.name}: no action units")
        unknown = [a for a in self.action_units if a not in AU_NAMES]
        if unknown:
            raise ConfigError(
                f"ExpressionRule {self.expression.name}: unknown action unit(s) "
                f"{', '.join(unknown)}; known: {', '.join(AU_NAMES)}"
            )
        if not (np.isfinite(self.neutral) and np.isfinite(self.expressed)):
            raise ConfigError(f"ExpressionRule {self.expression.name}: levels must be finite")
        if not self.expressed > self.neutral:
            raise ConfigError(
                f"ExpressionRule {self.expression.name}: expressed level {self.expressed:g} "
                f"must exceed the neutral level {self.neutral:g}"
            )

    @property
    def threshold(self) -> float:
        """Mean AU intensity [0–5] at the decision point, :math:`(n_k + e_k)/2`."""
        return 0.5 * (self.neutral + self.expressed)


PAPER_RULES: tuple[ExpressionRule, ...] = (
    ExpressionRule(Expression.SURPRISE, ("AU01_r", "AU02_r", "AU25_r")),
    ExpressionRule(Expression.SAD, ("AU04_r", "AU15_r", "AU17_r")),
    ExpressionRule(Expression.HAPPY, ("AU06_r", "AU07_r", "AU12_r")),
)
"""The paper's Table I with the default levels (neutral 0, posed 2.0, decision at 1.0)."""

CALIBRATION_CANDIDATES: tuple[str, ...] = tuple(a for a in AU_NAMES if a != "AU45_r")
"""AUs calibration may pick: all of OpenFace's but AU45 (blink), which is not a display."""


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


@dataclass(frozen=True)
class ExpressionCalibration:
    """The per-person templates a calibration was built from.

    Attributes:
        templates: Trimmed-mean AU intensities per expression (neutral included),
            each shape (17,) in :data:`AU_NAMES` order [0–5].
        frames: Frames each template was computed from.
        trim: Frames dropped at each end of each AU's sorted values.
    """

    templates: Mapping[Expression, FloatArray]
    frames: Mapping[Expression, int]
    trim: int = 1

    def response(self, expression: Expression) -> FloatArray:
        """Each AU's response to ``expression`` relative to neutral, shape (17,) [0–5]."""
        return np.asarray(self.templates[expression] - self.templates[Expression.NEUTRAL])


def trimmed_mean(samples: npt.ArrayLike, trim: int = 1) -> FloatArray:
    r"""Per-column mean after dropping each column's ``trim`` largest and smallest values.

    The paper's template: "remove the maximum value and minimum value for each
    AU, and average the remaining data" (``trim=1``).

    .. math::

        m_i = \frac{1}{N - 2r} \sum_{j=r+1}^{N-r} x_{(j), i}

    with :math:`x_{(j),i}` the :math:`j`-th smallest value of column :math:`i`.

    Args:
        samples: Frames by AUs, shape (N, m).
        trim: :math:`r`, values dropped at each end of each column (>= 0).

    Returns:
        Shape (m,).

    Raises:
        ConfigError: If fewer than ``2 * trim + 1`` frames are given or any is not finite.
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim != 2:
        raise ConfigError(f"trimmed_mean: samples must be 2-D (frames, AUs), got shape {x.shape}")
    if trim < 0:
        raise ConfigError(f"trimmed_mean: trim must be >= 0, got {trim}")
    if x.shape[0] < 2 * trim + 1:
        raise ConfigError(
            f"trimmed_mean: need at least {2 * trim + 1} frames to drop {trim} at each end, "
            f"got {x.shape[0]}"
        )
    if not np.all(np.isfinite(x)):
        raise ConfigError("trimmed_mean: samples contain NaN or infinite values")
    ordered = np.sort(x, axis=0)
    return np.asarray(ordered[trim : x.shape[0] - trim].mean(axis=0))


def detect_au_scale(au_intensity: npt.ArrayLike) -> float:
    """Guess the AU scale of a whole file: 5.0 (OpenFace) or 1.0 (rescaled to 0–1).

    Rescaled files (e.g. FACSvatar's "clean" files) never exceed 1; raw OpenFace
    intensities of any real recording do (blinks, AU45, alone reach 1–3). A
    very short and very still neutral clip can stay below 1 and is then taken as
    rescaled: its intensities get multiplied by 5, which errs towards detecting
    an expression (slowing the robot), the cautious side. Pass the scale
    explicitly when it is known.

    Args:
        au_intensity: AU intensities, any shape; NaNs are ignored.

    Returns:
        1.0 when every finite value lies in [0, 1], else 5.0.
    """
    a = np.asarray(au_intensity, dtype=float)
    finite = a[np.isfinite(a)]
    if finite.size and float(finite.max()) <= 1.0:
        return 1.0
    return AU_INTENSITY_MAX


@dataclass
class _SmootherState:
    current: Expression = Expression.NEUTRAL
    candidate: Expression | None = None
    candidate_since: float = 0.0
    last_t: float | None = None
    buffer: deque[list[float]] = field(default_factory=deque)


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
        self._rule_index = [[AU_NAMES.index(a) for a in r.action_units] for r in rules]
        self._neutral = np.array([r.neutral for r in rules])
        self._span = np.array([r.expressed - r.neutral for r in rules])
        self._span_list = [float(v) for v in self._span]
        self._expressions = tuple(r.expression for r in rules)
        self._neutral_list = [float(v) for v in self._neutral]
        self._state = _SmootherState(buffer=deque(maxlen=self.median_frames))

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

        For each expression :math:`E` (neutral included) the template
        :math:`m_E` is the :func:`trimmed_mean` of its frames. For each
        abnormal expression the kept AUs are the ``n_action_units`` candidates
        with the largest positive response :math:`m_E - m_{neutral}`, and

        .. math::

            n_k = \operatorname{mean}_{i \in S_k} m_{neutral,i}, \qquad
            e_k = \operatorname{mean}_{i \in S_k} m_{k,i}.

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
        if Expression.NEUTRAL not in samples:
            raise ConfigError("calibrate: neutral frames are required (the reference face)")
        if len(samples) < 2:
            raise ConfigError("calibrate: frames of at least one expression besides neutral")
        if n_action_units < 1:
            raise ConfigError(f"calibrate: n_action_units must be >= 1, got {n_action_units}")
        unknown = [c for c in candidates if c not in AU_NAMES]
        if unknown or not candidates:
            raise ConfigError(f"calibrate: bad candidate AUs {unknown or 'none'}")
        to_five = AU_INTENSITY_MAX / au_scale
        templates: dict[Expression, FloatArray] = {}
        frames: dict[Expression, int] = {}
        for expression, frames_e in samples.items():
            x = np.asarray(frames_e, dtype=float)
            if x.ndim != 2 or x.shape[1] != len(AU_NAMES):
                raise ConfigError(
                    f"calibrate: {Expression(expression).name} frames must have shape "
                    f"(N, {len(AU_NAMES)}), got {x.shape}"
                )
            try:
                templates[Expression(expression)] = trimmed_mean(x * to_five, trim)
            except ConfigError as error:
                raise ConfigError(f"calibrate: {Expression(expression).name}: {error}") from None
            frames[Expression(expression)] = int(x.shape[0])
        calibration = ExpressionCalibration(templates=templates, frames=frames, trim=trim)
        cand = np.array([AU_NAMES.index(c) for c in candidates])
        neutral = templates[Expression.NEUTRAL]
        rules = []
        for expression in (Expression.SURPRISE, Expression.SAD, Expression.HAPPY):
            if expression not in templates:
                continue
            response = calibration.response(expression)[cand]
            order = cand[np.argsort(-response, kind="stable")]
            chosen = [
                int(i) for i in order[:n_action_units] if templates[expression][i] > neutral[i]
            ]
            n_k = float(np.mean(neutral[chosen])) if chosen else 0.0
            e_k = float(np.mean(templates[expression][chosen])) if chosen else 0.0
            if not chosen or e_k - n_k < min_response:
                raise ConfigError(
                    f"calibrate: {expression.name} frames do not differ from neutral frames "
                    f"(largest mean response {e_k - n_k:.3f} < {min_response:g}); record a "
                    "clearer expression"
                )
            rules.append(
                ExpressionRule(
                    expression,
                    tuple(AU_NAMES[i] for i in chosen),
                    neutral=n_k,
                    expressed=e_k,
                )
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
        return ExpressionClassifier(
            self.rules,
            au_scale=au_scale,
            hysteresis=self.hysteresis,
            onset_time=self.onset_time,
            release_time=self.release_time,
            median_frames=self.median_frames,
            max_gap=self.max_gap,
            calibration=self.calibration,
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
            raise ValueError(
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
        self._state = _SmootherState(buffer=deque(maxlen=self.median_frames))

    @property
    def current(self) -> Expression:
        """The smoothed expression after the last update."""
        return self._state.current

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
            return self._step(frame.t, None)
        return self._step(frame.t, self._frame_scores(frame.au_intensity))

    def classify_track(self, track: OpenFaceTrack) -> ExpressionTrack:
        """Smoothed expressions for a whole track, as repeated :meth:`update` would give.

        Starts from a reset state and leaves the classifier in the state after
        the last frame. An image sequence (all timestamps equal) has no time
        axis to smooth along and is classified frame by frame with :meth:`classify`.

        Raises:
            ValueError: If the track has no AU columns.
        """
        if track.au_intensity is None:
            raise ValueError(f"classify_track: {track.path} has no AU columns")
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
            r = self._step(float(track.timestamp[k]), z)
            expression[k], e_x[k], confidence[k], valid[k] = (
                int(r.expression),
                r.e_x,
                r.confidence,
                r.valid,
            )
            scores[k] = r.scores
        return ExpressionTrack(expression, e_x, confidence, valid, scores)

    def _frame_scores(self, au_intensity: FloatArray) -> list[float]:
        """:meth:`scores` of one frame in plain floats (it runs inside the control loop)."""
        au = au_intensity.tolist()
        if len(au) != len(AU_NAMES):
            raise ValueError(
                f"update: AU intensities must have {len(AU_NAMES)} values, got {len(au)}"
            )
        out = []
        for idx, n_k, span in zip(
            self._rule_index, self._neutral_list, self._span_list, strict=True
        ):
            s_k = sum(au[i] for i in idx) / len(idx) * self._to_five
            out.append((s_k - n_k) / span)
        return out

    def _step(self, t: float, zs: list[float] | None) -> ExpressionResult:
        # Plain floats: this runs once per frame inside the control loop.
        st = self._state
        if (
            zs is None
            or not all(math.isfinite(v) for v in zs)
            or (st.last_t is not None and t <= st.last_t)
        ):
            return ExpressionResult(st.current, 1, 0.0, False, np.full(len(self.rules), np.nan))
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


def calibration_samples(
    track: OpenFaceTrack, windows: Mapping[Expression, Iterable[tuple[float, float]]]
) -> dict[Expression, FloatArray]:
    """Collect the valid frames of a track that fall in time windows, per expression.

    Args:
        track: A track with AU columns.
        windows: Per expression, ``(start, stop)`` intervals [s] (start inclusive,
            stop exclusive).

    Returns:
        Per expression, the AU intensities of its frames, shape (N, 17).

    Raises:
        ValueError: If the track has no AU columns.
    """
    if track.au_intensity is None:
        raise ValueError(f"calibration_samples: {track.path} has no AU columns")
    out: dict[Expression, FloatArray] = {}
    for expression, spans in windows.items():
        mask = np.zeros(len(track), dtype=bool)
        for start, stop in spans:
            mask |= (track.timestamp >= start) & (track.timestamp < stop)
        out[Expression(expression)] = np.asarray(track.au_intensity[mask & track.valid])
    return out
