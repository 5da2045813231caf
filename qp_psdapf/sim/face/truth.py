"""A replayed face's "true" expression and attention per sim time.

For a real recording the estimate of
:meth:`~qp_psdapf.human.HumanStateEstimator.estimate` is the only truth there is.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ...core.exceptions import ConfigError
from ...human.estimator import HumanStateEstimator
from ...human.openface import OpenFaceTrack
from ...human.state import Expression
from .source import FloatArray, loop_period


class TruthSample(NamedTuple):
    """A replayed face's "true" state at one time.

    Attributes:
        valid: Whether a valid frame has been seen by then (else the defaults).
        expression: Expression estimated at the last valid frame.
        attentive: Whether the estimate's H was 0 at the last valid frame.
        turn_angle: Signed horizontal turning angle after the 22-degree rule [rad],
            + = the person's left.
        turn_vertical: Signed vertical turning angle [rad], + = up.
        gaze_angle: Raw ``(gaze_angle_x, gaze_angle_y)`` [rad] (zeros when absent).
        head_rotation: Raw ``(pose_Rx, pose_Ry, pose_Rz)`` [rad] (zeros when absent).
    """

    valid: bool
    expression: Expression
    attentive: bool
    turn_angle: float
    turn_vertical: float
    gaze_angle: tuple[float, float]
    head_rotation: tuple[float, float, float]


_NO_TRUTH = TruthSample(False, Expression.NEUTRAL, True, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0, 0.0))


@dataclass(frozen=True, eq=False)
class FaceTruth:
    """Per-frame "true" expression and attention of a recording, on the sim clock.

    Built by :func:`face_truth`. :meth:`at` holds the state of the last frame
    captured at or before ``t`` (lost frames carry the last valid frame's state;
    before the first valid frame: neutral, attentive, zero angles).

    Attributes:
        t: Sim capture times of one pass of the recording [s], shape (n,).
        samples: The state from each frame on, length n.
        period: Loop period [s], or ``None`` when not looping.
    """

    t: FloatArray
    samples: tuple[TruthSample, ...]
    period: float | None = None
    _times: list[float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.t.shape != (len(self.samples),) or len(self.samples) == 0:
            raise ConfigError("FaceTruth: need one sample per time, at least one")
        if self.period is not None and not self.period > 0.0:
            raise ConfigError(f"FaceTruth: period must be > 0 s, got {self.period!r}")
        object.__setattr__(self, "_times", self.t.tolist())

    def at(self, t: float) -> TruthSample:
        """The state at sim time ``t`` [s]."""
        times = self._times
        if self.period is not None and t >= times[0]:
            t = times[0] + (t - times[0]) % self.period
        k = bisect.bisect_right(times, t)
        return self.samples[k - 1] if k else _NO_TRUTH


def face_truth(
    track: OpenFaceTrack,
    *,
    offset: float = 0.0,
    loop: bool = False,
    estimator: HumanStateEstimator | None = None,
) -> FaceTruth:
    """The "true" expression and attention of a recording, per sim time.

    For a real recording the estimate is the only truth there is: each frame's
    state is :meth:`HumanStateEstimator.estimate` of the whole track (expression
    after smoothing, attentive = H of 0, the turning angles after the 22-degree
    rule), with the raw gaze and head rotation kept for the head's pose.

    Args:
        track: The recording (not an image sequence).
        offset: Sim time of its first frame [s] (as :class:`ReplayedFace`).
        loop: Repeat with :class:`ReplayedFace`'s period.
        estimator: The estimator (default ``HumanStateEstimator()``; AU scale
            detected from the track).

    Returns:
        The truth, :meth:`FaceTruth.at` queried on the sim clock.
    """
    if len(track) == 0 or track.is_image_sequence:
        raise ConfigError(f"face_truth: {track.path} has no time axis (empty or image sequence)")
    est = estimator or HumanStateEstimator()
    states = est.estimate(track, au_scale="auto" if estimator is None else None)
    gaze = track.gaze_angle
    rot = track.head_rotation
    samples: list[TruthSample] = []
    last = _NO_TRUTH
    for k, state in enumerate(states):
        if state.valid:
            g = (0.0, 0.0) if gaze is None else (float(gaze[k, 0]), float(gaze[k, 1]))
            r = (
                (0.0, 0.0, 0.0)
                if rot is None
                else (float(rot[k, 0]), float(rot[k, 1]), float(rot[k, 2]))
            )
            last = TruthSample(
                True,
                Expression(state.expression),
                not state.attention,
                float(state.turn_angles[0]),
                float(state.turn_angles[1]),
                g,
                r,
            )
        samples.append(last)
    rel = np.asarray(track.timestamp, dtype=float) - float(track.timestamp[0])
    return FaceTruth(
        t=rel + float(offset),
        samples=tuple(samples),
        period=loop_period(rel) if loop else None,
    )


__all__ = ["FaceTruth", "TruthSample", "face_truth"]
