"""The person's side: OpenFace ingestion, expression, attention and hand-motion prediction.

Data flow: :func:`read_openface` (a file OpenFace is still writing:
:class:`OpenFaceFollower`; or live :class:`OpenFaceFrame` values) →
:class:`HumanStateEstimator` (:class:`ExpressionClassifier` +
:class:`AttentionEstimator`) → :class:`FaceState`; :class:`ArmMotionModel` turns a
:class:`FaceState` and a :class:`HandState` into the predicted hand
(:math:`P_{pre}`, :math:`V_{pre}`) through a :class:`HumanFrame`. See
``docs/human_state.md``.
"""

from __future__ import annotations

from .attention import (
    HEAD_TURN_THRESHOLD,
    AttentionCalibration,
    AttentionEstimator,
    AttentionResult,
)
from .constant_velocity import ConstantVelocityPredictor, backward_velocity
from .estimator import HumanStateEstimator
from .expression import (
    PAPER_RULES,
    ExpressionCalibration,
    ExpressionClassifier,
    ExpressionResult,
    ExpressionRule,
    ExpressionTrack,
    calibration_samples,
    detect_au_scale,
    trimmed_mean,
)
from .frame import DEFAULT_HUMAN_FRAME, HumanFrame
from .openface import (
    AU_NAMES,
    DEFAULT_MIN_CONFIDENCE,
    OpenFaceFollower,
    OpenFaceFrame,
    OpenFaceTrack,
    WriterStalledError,
    gaze_angle_from_vectors,
    read_openface,
)
from .prediction import ArmCalibration, ArmMotionModel, ordinary_least_squares
from .replay import replay
from .state import Expression, FaceState, HandState
from .summary import AttentionEvent, FaceSummary, attention_events, summarise

__all__ = [
    "AU_NAMES",
    "DEFAULT_HUMAN_FRAME",
    "DEFAULT_MIN_CONFIDENCE",
    "HEAD_TURN_THRESHOLD",
    "PAPER_RULES",
    "ArmCalibration",
    "ArmMotionModel",
    "AttentionCalibration",
    "AttentionEstimator",
    "AttentionEvent",
    "AttentionResult",
    "ConstantVelocityPredictor",
    "Expression",
    "ExpressionCalibration",
    "ExpressionClassifier",
    "ExpressionResult",
    "ExpressionRule",
    "ExpressionTrack",
    "FaceState",
    "FaceSummary",
    "HandState",
    "HumanFrame",
    "HumanStateEstimator",
    "OpenFaceFollower",
    "OpenFaceFrame",
    "OpenFaceTrack",
    "WriterStalledError",
    "attention_events",
    "backward_velocity",
    "calibration_samples",
    "detect_au_scale",
    "gaze_angle_from_vectors",
    "ordinary_least_squares",
    "read_openface",
    "replay",
    "summarise",
    "trimmed_mean",
]
