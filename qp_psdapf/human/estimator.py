"""OpenFace frames in, :class:`~qp_psdapf.human.state.FaceState` out: expression and attention."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.vectors import real_number
from .attention import AttentionEstimator, AttentionResult
from .expression import ExpressionClassifier, detect_au_scale
from .openface import OpenFaceFrame, OpenFaceTrack
from .openface.frame import load_check_kernels
from .state import Expression, FaceState

DEFAULT_MAX_FRAME_AGE = 0.25
"""Default age beyond which a live frame counts as stale [s] (about 7 frames at 30 fps)."""


class HumanStateEstimator:
    """Turn OpenFace frames into the :class:`FaceState` the controller reads.

    Combines an :class:`ExpressionClassifier` (expression, :math:`E_x`) and an
    :class:`AttentionEstimator` (turning angles, :math:`H`, turn direction). A
    frame is reported *invalid* (face lost: ``e_x = 1``, ``attention = 1``, the
    expression held, confidence 0) when OpenFace lost the face, when it is out of
    order (its time is not after the previous frame's), or, given the current
    time, when it is older than ``max_frame_age``. Out-of-order frames do not
    touch the filters; lost faces reset the attention filter.

    A source without AU columns reports a neutral expression (``e_x = 0``,
    confidence 0): there is nothing to read it from. One without gaze and head
    pose reports ``attention = 0``.

    Args:
        expression: The expression classifier (default: the paper's table, 0–5 AUs).
        attention: The attention estimator (default calibration: centre 0, identity range).
        max_frame_age: Age beyond which a frame counts as stale when ``now`` is
            given to :meth:`update` [s]; ``None`` disables the check.
    """

    def __init__(
        self,
        expression: ExpressionClassifier | None = None,
        attention: AttentionEstimator | None = None,
        *,
        max_frame_age: float | None = DEFAULT_MAX_FRAME_AGE,
    ) -> None:
        if max_frame_age is not None and not max_frame_age > 0.0:
            raise ConfigError(
                f"HumanStateEstimator: max_frame_age must be > 0 s, got {max_frame_age!r}"
            )
        self.expression = expression or ExpressionClassifier()
        self.attention = attention or AttentionEstimator()
        self.max_frame_age = max_frame_age
        self._last_t: float | None = None
        load_check_kernels()

    def reset(self) -> None:
        """Forget all filter state."""
        self.expression.reset()
        self.attention.reset()
        self._last_t = None

    def lost(self, t: float, reason: str) -> FaceState:
        """The cautious state reported for a frame without a usable face."""
        return FaceState(
            t=t,
            valid=False,
            expression=self.expression.current,
            e_x=1,
            expression_confidence=0.0,
            attention=1,
            lost_reason=reason,
        )

    def update(self, frame: OpenFaceFrame, now: float | None = None) -> FaceState:
        """Feed one frame; return the person's state at ``frame.t``.

        Args:
            frame: The next OpenFace frame.
            now: The current time on the frames' clock [s], to detect stale
                frames; ``None`` skips that check.

        Returns:
            The face state; never raises on bad frames (they are reported invalid).
            A malformed frame (:meth:`OpenFaceFrame.check`, or a time after ``now``)
            is a lost face and does not move the frames' clock on.
        """
        t = frame.t
        problem = frame.check()
        if problem is None and frame.valid and now is not None and t > now + 1e-9:
            problem = f"frame time {t:.3f} s is after now, {now:.3f} s"
        if problem is not None:
            # Not believed, and the clock does not move on: a lost face, at the frame's
            # time when it has a finite one.
            number = real_number(t)
            finite = number is not None and math.isfinite(number)
            at = number if finite else now
            return self.lost(math.nan if at is None else at, f"malformed frame: {problem}")
        if self._last_t is not None and not t > self._last_t:
            return self.lost(
                t, f"stale or out-of-order frame: t = {t:.3f} s is not after {self._last_t:.3f} s"
            )
        self._last_t = t
        if not frame.valid:
            self.attention.update(frame)
            self.expression.update(frame)
            return self.lost(t, frame.invalid_reason or "face lost")
        return self._state(frame, now)

    def _state(self, frame: OpenFaceFrame, now: float | None) -> FaceState:
        if frame.au_intensity is None:
            expression, e_x, confidence = Expression.NEUTRAL, 0, 0.0
        else:
            er = self.expression.update(frame)
            expression, e_x, confidence = er.expression, er.e_x, er.confidence
        ar = self.attention.update(frame)
        if (
            now is not None
            and self.max_frame_age is not None
            and now - frame.t > self.max_frame_age
        ):
            return self.lost(
                frame.t,
                f"stale frame: {now - frame.t:.3f} s old (max_frame_age {self.max_frame_age:g} s)",
            )
        return _valid_state(
            frame.t, expression, e_x, confidence, ar, ar.turn_direction, ar.turn_rate
        )

    def estimate(
        self, track: OpenFaceTrack, *, au_scale: float | Literal["auto"] | None = None
    ) -> list[FaceState]:
        """Face states for a whole track, as :meth:`update` frame by frame would give.

        Starts from a reset state. An image sequence (all timestamps equal) has
        no time axis: each still is judged on its own (unsmoothed expression,
        no turn rate).

        Args:
            track: The recording.
            au_scale: Override the expression classifier's AU scale: a number, or
                ``"auto"`` to guess it from the track (:func:`detect_au_scale`);
                ``None`` keeps the classifier's. An override replaces
                :attr:`expression` with a re-scaled copy.

        Returns:
            One :class:`FaceState` per frame.
        """
        if au_scale is not None:
            scale = (
                detect_au_scale(track.au_intensity)
                if au_scale == "auto" and track.au_intensity is not None
                else (5.0 if au_scale == "auto" else float(au_scale))
            )
            self.expression = self.expression.with_au_scale(scale)
        self.reset()
        if not track.is_image_sequence:
            return [self.update(frame) for frame in track]
        stills = (
            self.expression.classify(track.au_intensity) if track.au_intensity is not None else None
        )
        states = []
        for k, frame in enumerate(track):
            self.attention.reset()
            if not frame.valid:
                states.append(self.lost(frame.t, frame.invalid_reason or "face lost"))
                continue
            ar = self.attention.update(frame)
            if stills is None:
                expression, e_x, confidence = Expression.NEUTRAL, 0, 0.0
            else:
                expression = Expression(int(stills.expression[k]))
                e_x, confidence = int(stills.e_x[k]), float(stills.confidence[k])
            states.append(_valid_state(frame.t, expression, e_x, confidence, ar, np.zeros(2), 0.0))
        self._last_t = None
        return states


def _valid_state(
    t: float,
    expression: Expression,
    e_x: int,
    confidence: float,
    attention: AttentionResult,
    turn_direction: npt.NDArray[np.float64],
    turn_rate: float,
) -> FaceState:
    """The state of a usable face.

    Args:
        t: Frame time [s].
        expression: The (smoothed) expression.
        e_x: The paper's :math:`E_x`.
        confidence: The expression's confidence [0–1].
        attention: The attention estimate (H, :math:`A_h` [rad], turning angles [rad]).
        turn_direction: Unit turn direction, shape (2,) [-] (zero: none).
        turn_rate: Turn rate [rad/s].
    """
    return FaceState(
        t=t,
        valid=True,
        expression=expression,
        e_x=e_x,
        expression_confidence=confidence,
        attention=attention.attention,
        a_h=attention.a_h,
        turn_angles=attention.turn_angles,
        turn_direction=turn_direction,
        turn_rate=turn_rate,
    )
