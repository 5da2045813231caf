"""A whole OpenFace file for one face: per-frame, read-only arrays in time order."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ...core.exceptions import UnknownNameError
from .frame import OpenFaceFrame
from .schema import AU_NAMES

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class OpenFaceTrack:
    """A whole OpenFace file for one face: per-frame arrays in time order.

    Every array has the frame count ``n`` as its first dimension and is read-only.

    Attributes:
        path: The file it was read from.
        timestamp: Frame times [s], shape (n,), strictly increasing (or all equal
            for an image sequence).
        valid: Whether each frame's face is usable, shape (n,).
        invalid_reason: Why each frame is invalid (``None`` where valid), length n.
        success: OpenFace's tracking flag, shape (n,) (``False`` where missing).
        confidence: Tracking confidence, shape (n,) [-].
        au_intensity: AU intensities, shape (n, 17), :data:`AU_NAMES` order, or
            ``None`` when the file has no AU columns.
        gaze_angle: ``(gaze_angle_x, gaze_angle_y)``, shape (n, 2) [rad], or ``None``.
        gaze_angle_derived: True when :attr:`gaze_angle` was computed from the gaze
            vectors (OpenFace 1.x header) rather than read.
        head_rotation: ``(pose_Rx, pose_Ry, pose_Rz)``, shape (n, 3) [rad], or ``None``.
        head_translation: ``(pose_Tx, pose_Ty, pose_Tz)``, shape (n, 3) [mm], or ``None``.
        frame_number: OpenFace's ``frame`` column, shape (n,).
        line: 1-based source line of each frame, shape (n,).
        face_id: The face this track holds, ``None`` when the file has no ``face_id``.
        au_names: Names of the :attr:`au_intensity` columns.
    """

    path: Path
    timestamp: FloatArray
    valid: BoolArray
    invalid_reason: tuple[str | None, ...]
    success: BoolArray
    confidence: FloatArray
    au_intensity: FloatArray | None
    gaze_angle: FloatArray | None
    gaze_angle_derived: bool
    head_rotation: FloatArray | None
    head_translation: FloatArray | None
    frame_number: IntArray
    line: IntArray
    face_id: int | None = None
    au_names: tuple[str, ...] = AU_NAMES

    def __len__(self) -> int:
        return int(self.timestamp.shape[0])

    def __getitem__(self, index: int) -> OpenFaceFrame:
        """The ``index``-th frame as an :class:`OpenFaceFrame`."""
        i = range(len(self))[index]

        def row(a: FloatArray | None) -> FloatArray | None:
            return None if a is None else a[i]

        return OpenFaceFrame(
            t=float(self.timestamp[i]),
            valid=bool(self.valid[i]),
            invalid_reason=self.invalid_reason[i],
            success=bool(self.success[i]),
            confidence=float(self.confidence[i]),
            au_intensity=row(self.au_intensity),
            gaze_angle=row(self.gaze_angle),
            head_rotation=row(self.head_rotation),
            head_translation=row(self.head_translation),
            frame_number=int(self.frame_number[i]),
            face_id=self.face_id,
            line=int(self.line[i]),
        )

    def __iter__(self) -> Iterator[OpenFaceFrame]:
        return (self[i] for i in range(len(self)))

    @property
    def duration(self) -> float:
        """Time from the first to the last frame [s]."""
        return float(self.timestamp[-1] - self.timestamp[0]) if len(self) else 0.0

    @property
    def is_image_sequence(self) -> bool:
        """True for OpenFace's image mode: several frames, all with the same timestamp."""
        return len(self) > 1 and bool(np.all(self.timestamp == self.timestamp[0]))

    @property
    def lost_fraction(self) -> float:
        """Fraction of frames whose face is lost (invalid) [-]."""
        return float(np.mean(~self.valid)) if len(self) else 0.0

    def au(self, name: str) -> FloatArray:
        """One AU's intensities by column name (``"AU12_r"`` or ``"AU12"``), shape (n,).

        Raises:
            UnknownNameError: If the track has no AU columns or no such AU (a ``KeyError``).
        """
        if self.au_intensity is None:
            raise UnknownNameError(f"{self.path} has no AU columns")
        key = name if name.endswith("_r") else f"{name}_r"
        if key not in self.au_names:
            raise UnknownNameError(
                f"unknown action unit {name!r}; known: {', '.join(self.au_names)}"
            )
        return self.au_intensity[:, self.au_names.index(key)]
