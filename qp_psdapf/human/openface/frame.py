"""One OpenFace frame: what a live stream delivers, or one row of a track."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from ...core.exceptions import DataError
from ...core.vectors import real_number
from .schema import AU_NAMES, GAZE_ANGLE_COLUMNS, HEAD_ROTATION_COLUMNS, HEAD_TRANSLATION_COLUMNS
from .validity import DEFAULT_MIN_CONFIDENCE, PHYSICAL_RANGES, frame_problems

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class OpenFaceFrame:
    """One OpenFace frame: what a live stream delivers, or one row of a track.

    Attributes:
        t: Time stamp [s].
        valid: Whether the face is usable; ``False`` when it is lost (see
            :attr:`invalid_reason`).
        invalid_reason: Why the frame is invalid, ``None`` when valid.
        success: OpenFace's tracking flag.
        confidence: OpenFace's tracking confidence in [0, 1] [-].
        au_intensity: The 17 AU intensities in :data:`AU_NAMES` order, shape (17,)
            [0–5, or 0–1 for rescaled files], or ``None`` when the source has none.
        gaze_angle: ``(gaze_angle_x, gaze_angle_y)`` [rad] in OpenFace's convention
            (x positive towards the camera's right, i.e. the person's left for an
            unmirrored camera; y positive downwards), or ``None``.
        head_rotation: ``(pose_Rx, pose_Ry, pose_Rz)``, i.e. pitch, yaw, roll [rad]
            in OpenFace's camera frame (x right, y down, z away from the camera),
            or ``None``.
        head_translation: ``(pose_Tx, pose_Ty, pose_Tz)`` [mm], or ``None``.
        frame_number: OpenFace's ``frame`` column (1-based), or the row index + 1.
        face_id: OpenFace's ``face_id``, or ``None`` when the file has none.
        line: 1-based line of the source file, ``None`` for a live frame.
    """

    t: float
    valid: bool = True
    invalid_reason: str | None = None
    success: bool = True
    confidence: float = 1.0
    au_intensity: FloatArray | None = None
    gaze_angle: FloatArray | None = None
    head_rotation: FloatArray | None = None
    head_translation: FloatArray | None = None
    frame_number: int = 0
    face_id: int | None = None
    line: int | None = None

    @classmethod
    def from_values(
        cls,
        t: float,
        *,
        success: float = 1.0,
        confidence: float = 1.0,
        au_intensity: npt.ArrayLike | None = None,
        gaze_angle: npt.ArrayLike | None = None,
        head_rotation: npt.ArrayLike | None = None,
        head_translation: npt.ArrayLike | None = None,
        min_confidence: float = DEFAULT_MIN_CONFIDENCE,
        frame_number: int = 0,
        face_id: int | None = None,
    ) -> OpenFaceFrame:
        """Build a frame from live values, checking them as the file reader does.

        NaN, out-of-range values, ``success = 0`` or low confidence give a frame
        marked invalid with the reason; a wrongly shaped array is a programming
        error (:class:`~qp_psdapf.core.exceptions.DataError`, a ``ValueError``).

        Args:
            t: Time stamp [s].
            success: OpenFace's tracking flag (0 or 1; NaN marks the frame invalid).
            confidence: Tracking confidence [-].
            au_intensity: 17 AU intensities, :data:`AU_NAMES` order, or ``None``.
            gaze_angle: ``(gaze_angle_x, gaze_angle_y)`` [rad], or ``None``.
            head_rotation: ``(pose_Rx, pose_Ry, pose_Rz)`` [rad], or ``None``.
            head_translation: ``(pose_Tx, pose_Ty, pose_Tz)`` [mm], or ``None``.
            min_confidence: Confidence below which the face counts as lost [-].
            frame_number: Frame index, for reporting.
            face_id: Face index, for reporting.

        Returns:
            The frame, with :attr:`valid` and :attr:`invalid_reason` filled in.

        Raises:
            DataError: If a group has the wrong number of values.
        """
        groups: dict[str, FloatArray | None] = {}
        for name, value, size in (
            ("au_intensity", au_intensity, len(AU_NAMES)),
            ("gaze_angle", gaze_angle, 2),
            ("head_rotation", head_rotation, 3),
            ("head_translation", head_translation, 3),
        ):
            if value is None:
                groups[name] = None
                continue
            arr = np.array(value, dtype=float).reshape(-1)
            if arr.shape != (size,):
                raise DataError(f"OpenFaceFrame: {name} must have {size} values, got {arr.size}")
            arr.flags.writeable = False
            groups[name] = arr
        measured: dict[str, FloatArray] = {
            "success": np.array([[float(success)]]),
            "confidence": np.array([[float(confidence)]]),
        }
        columns: dict[str, tuple[str, ...]] = {
            "success": ("success",),
            "confidence": ("confidence",),
        }
        group_columns = {
            "au_intensity": AU_NAMES,
            "gaze_angle": GAZE_ANGLE_COLUMNS,
            "head_rotation": HEAD_ROTATION_COLUMNS,
            "head_translation": HEAD_TRANSLATION_COLUMNS,
        }
        for name, given in groups.items():
            if given is not None:
                measured[name] = given[None, :]
                columns[name] = group_columns[name]
        reasons = frame_problems(measured, columns, min_confidence, missing=None)
        reason = reasons[0]
        return cls(
            t=float(t),
            valid=reason is None,
            invalid_reason=reason,
            success=bool(success == 1.0),
            confidence=float(confidence),
            au_intensity=groups["au_intensity"],
            gaze_angle=groups["gaze_angle"],
            head_rotation=groups["head_rotation"],
            head_translation=groups["head_translation"],
            frame_number=int(frame_number),
            face_id=face_id,
        )

    def check(self) -> str | None:
        """What is malformed about this frame (``None``: nothing).

        :meth:`from_values` and the file reader build checked frames; a frame built
        directly can hold anything. A *valid* one must have a finite time, ``success``
        true, a confidence in [0, 1], and each measured group a numpy array of its
        size with finite values within their physical range (as the reader checks);
        an invalid one is read as lost whatever it holds (its time must still be a
        number).
        """
        if real_number(self.t) is None:
            return f"t must be a number of seconds, got {self.t!r}"
        if not isinstance(self.valid, (bool, np.bool_)):
            return f"valid must be a bool, got {self.valid!r}"
        if not self.valid:
            return None
        if not math.isfinite(self.t):
            return f"a valid frame's time must be finite, got {self.t!r}"
        try:
            if not (self.success is True or self.success == 1) or not 0.0 <= self.confidence <= 1.0:
                return f"success {self.success!r} or confidence {self.confidence!r} out of range"
        except (TypeError, ValueError):
            return f"success {self.success!r} or confidence {self.confidence!r} is no number"
        for name, size, lo, hi, text in _GROUP_CHECKS:
            values = getattr(self, name)
            if values is None:
                continue
            numbers = type(values) is np.ndarray and values.dtype.kind in "fiu"
            if not (numbers and values.shape == (size,)):
                return f"{name} must be a numpy array of {size} numbers, got {values!r}"
            if values.dtype != np.float64 or not values.flags.c_contiguous:
                # Integers or a strided view: copied, so the one compiled variant serves.
                values = np.ascontiguousarray(values, dtype=float)
            problem = values_problem(values, lo, hi)
            if problem == _NOT_FINITE:
                return f"{name} must be finite, got {values!r}"
            if problem == _OUT_OF_RANGE:
                return f"{name} must be within {text}, got {values!r}"
        return None


_NOT_FINITE, _OUT_OF_RANGE = 1, 2


@numba.njit(cache=True)
def values_problem(values: FloatArray, lo: float, hi: float) -> int:
    """0 when every value is finite and in ``[lo, hi]``; else 1 (one is not finite) or 2."""
    outside = False
    for i in range(values.shape[0]):
        v = values[i]
        if not math.isfinite(v):
            return _NOT_FINITE
        outside = outside or v < lo or v > hi
    return _OUT_OF_RANGE if outside else 0


def load_check_kernels() -> None:
    """Compile or load :func:`values_problem` for the arrays frames hold (read-only or not).

    For a loop that must not stop to compile: the estimator calls it when it is built.
    """
    values = np.zeros(1)
    values_problem(values, 0.0, 1.0)
    values.flags.writeable = False
    values_problem(values, 0.0, 1.0)


_GROUPS = (
    ("au_intensity", len(AU_NAMES)),
    ("gaze_angle", 2),
    ("head_rotation", 3),
    ("head_translation", 3),
)

# Each group's name, size and physical range (none: any finite value).
_GROUP_CHECKS = tuple(
    (name, size, *PHYSICAL_RANGES.get(name, (-math.inf, math.inf, ""))) for name, size in _GROUPS
)
