r"""Read OpenFace FeatureExtraction CSV files into typed, validated tracks.

OpenFace 2.x writes one row per video frame (or per still image) with a header
of column names. Real files differ in ways this reader accepts:

- separators ``","``, ``", "`` or ``",  "`` (names and cells are stripped);
  ``\n`` or ``\r\n`` line ends; an optional UTF-8 byte-order mark;
- with or without ``face_id`` (OpenFace 2.0.0–2.0.2 have none);
- the full 700+ column output or reduced column sets (AUs only, or the
  26-column "clean" files some tools write);
- the OpenFace 1.x / early 2.0 header without ``gaze_angle_x/y``: the angles
  are then **derived from the two eyes' gaze vectors** the way OpenFace 2 computes
  them (``GazeAnalysis::GetGazeAngle``),

  .. math::

      \bar g = \tfrac12 (g_0 + g_1), \quad
      \theta_x = \operatorname{atan2}(\bar g_x, -\bar g_z), \quad
      \theta_y = \operatorname{atan2}(\bar g_y, -\bar g_z),

  and :attr:`OpenFaceTrack.gaze_angle_derived` says so. On the OpenFace 2.x
  files of the shared data set, which carry both, this formula reproduces the
  written angles to 5e-4 rad (their 3-decimal rounding).

Column groups are all-or-nothing: the 17 action-unit intensities
(:data:`AU_NAMES`), the gaze angles (or the six gaze-vector columns), the head
rotation ``pose_Rx/Ry/Rz`` and the head translation ``pose_Tx/Ty/Tz``. A group that
is absent gives ``None`` in the track; a group that is half there is an error.
``timestamp``, ``confidence`` and ``success`` are always required, and at least one
of the groups must be present.

Bad input, and what happens to it
---------------------------------
*File-fatal* (:class:`~qp_psdapf.core.exceptions.InputFileError` naming file, 1-based
line and column as ``index (name)``): the file cannot be read or is not UTF-8
text; an empty file or a header with empty or duplicate names; a missing
required column or a half-present group; a row whose field count differs from
the header's (a *truncated last row* included, unless
``drop_truncated_last_row=True``); a cell in a used column that is not a number;
a missing, non-finite or negative timestamp; timestamps that do not increase
(going backwards, or repeating — except in an image sequence, where every
timestamp is equal); ``success`` other than 0 or 1; a non-integer ``frame`` or
``face_id``; several faces without ``face_id=`` to choose one, or a chosen face
that is absent.

*Per-frame invalid* (the frame is kept with ``valid=False`` and a reason, as a
live stream would deliver it): ``success = 0`` (face not tracked); confidence
below ``min_confidence``; NaN, infinity or an empty cell in a measurement
(action units, gaze, head pose, confidence, success); a measurement outside
its physical range (AU intensity outside [0, 5], angle beyond :math:`\pm\pi`,
confidence outside [0, 1]).

Why timestamps going backwards are fatal here: OpenFace writes a file's
timestamps from the video's frame times, increasing by construction, so a step
back means spliced runs or a multi-face file read as one face; reordering or
dropping frames would hide that. A *live* stream can deliver a stale or
out-of-order frame, and there the estimators mark that one frame invalid
(:class:`~qp_psdapf.human.estimator.HumanStateEstimator`).

Columns the reader does not use (landmarks, shape parameters, AU presence) are
not parsed; a damaged cell there goes unnoticed unless it changes the field
count.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from ..core.exceptions import InputFileError
from ..core.text import is_number, parse_cell, read_text

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
_A = TypeVar("_A", bound="np.ndarray[Any, Any]")

AU_NAMES: tuple[str, ...] = (
    "AU01_r",
    "AU02_r",
    "AU04_r",
    "AU05_r",
    "AU06_r",
    "AU07_r",
    "AU09_r",
    "AU10_r",
    "AU12_r",
    "AU14_r",
    "AU15_r",
    "AU17_r",
    "AU20_r",
    "AU23_r",
    "AU25_r",
    "AU26_r",
    "AU45_r",
)
"""The 17 action-unit intensity columns OpenFace 2.x (and 1.x) writes, in file order."""

GAZE_ANGLE_COLUMNS: tuple[str, str] = ("gaze_angle_x", "gaze_angle_y")
GAZE_VECTOR_COLUMNS: tuple[str, ...] = (
    "gaze_0_x",
    "gaze_0_y",
    "gaze_0_z",
    "gaze_1_x",
    "gaze_1_y",
    "gaze_1_z",
)
HEAD_ROTATION_COLUMNS: tuple[str, str, str] = ("pose_Rx", "pose_Ry", "pose_Rz")
HEAD_TRANSLATION_COLUMNS: tuple[str, str, str] = ("pose_Tx", "pose_Ty", "pose_Tz")
REQUIRED_COLUMNS: tuple[str, str, str] = ("timestamp", "confidence", "success")

AU_INTENSITY_MAX = 5.0
"""Top of OpenFace's AU intensity scale (FACS A–E mapped onto 1–5) [-]."""

DEFAULT_MIN_CONFIDENCE = 0.5
"""Default confidence below which a frame counts as face lost [-].

On every real file in the shared data set OpenFace's confidence is bimodal:
frames it failed on read 0–0.22, tracked frames 0.77–0.98; 0.5 sits in the gap.
"""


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
        error (``ValueError``).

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
                raise ValueError(f"OpenFaceFrame: {name} must have {size} values, got {arr.size}")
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
        reasons = _frame_problems(measured, columns, min_confidence, missing=None)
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
            KeyError: If the track has no AU columns or no such AU.
        """
        if self.au_intensity is None:
            raise KeyError(f"{self.path} has no AU columns")
        key = name if name.endswith("_r") else f"{name}_r"
        if key not in self.au_names:
            raise KeyError(f"unknown action unit {name!r}; known: {', '.join(self.au_names)}")
        return self.au_intensity[:, self.au_names.index(key)]


# --------------------------------------------------------------------------------------------
# Reading


def read_openface(
    path: str | Path,
    *,
    face_id: int | None = None,
    min_confidence: float = DEFAULT_MIN_CONFIDENCE,
    drop_truncated_last_row: bool = False,
) -> OpenFaceTrack:
    """Read one OpenFace FeatureExtraction CSV (2.x, or the 1.x header).

    See the module docstring for the accepted dialects and for which problems
    are file-fatal and which mark single frames invalid.

    Args:
        path: The CSV file.
        face_id: Which face to read from a multi-face file. ``None`` reads the only
            face and is an error when the file holds several.
        min_confidence: Confidence below which a frame counts as face lost [-].
        drop_truncated_last_row: Read a file whose last row was cut short (OpenFace
            interrupted mid-write) by dropping that row, instead of failing.

    Returns:
        The face's track, frames in file (= time) order.

    Raises:
        InputFileError: For every file-fatal problem, naming file, line and column.
    """
    path = Path(path)
    if not 0.0 <= min_confidence <= 1.0:
        raise ValueError(f"read_openface: min_confidence must be in [0, 1], got {min_confidence!r}")
    text = read_text(path, "an OpenFace CSV file")
    lines = text.split("\n")
    while lines and lines[-1].strip() == "":
        lines.pop()
    if not lines:
        raise InputFileError(path, "empty file: no OpenFace header")
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in lines]
    names = _parse_header(path, lines[0])
    index = {name: j for j, name in enumerate(names)}
    layout = _Layout.resolve(path, index, names)

    rows: list[list[str]] = []
    row_lines: list[int] = []
    n_fields = len(names)
    last = len(lines)
    for lineno in range(2, last + 1):
        line = lines[lineno - 1]
        if line.strip() == "":
            raise InputFileError(path, "empty line inside the data", line=lineno)
        fields = line.split(",")
        if len(fields) != n_fields:
            if lineno == last and len(fields) < n_fields:
                if drop_truncated_last_row:
                    break
                first_missing = len(fields) + 1
                raise InputFileError(
                    path,
                    f"truncated last row: {len(fields)} of {n_fields} fields (OpenFace stopped "
                    "mid-write?); pass drop_truncated_last_row=True to read the rows before it",
                    line=lineno,
                    column=_col_label(first_missing, names),
                )
            raise InputFileError(
                path,
                f"row has {len(fields)} fields, the header has {n_fields}",
                line=lineno,
                column=_col_label(min(len(fields), n_fields) + 1, names)
                if len(fields) < n_fields
                else _col_label(n_fields + 1, None),
            )
        rows.append(fields)
        row_lines.append(lineno)
    if not rows:
        raise InputFileError(path, "no data rows after the header", line=1)
    line_arr = np.asarray(row_lines, dtype=np.int64)

    def column(name: str) -> tuple[FloatArray, BoolArray]:
        j = index[name]
        return _parse_column(path, [r[j] for r in rows], line_arr, j, name)

    # --- which face ---------------------------------------------------------------------
    if "face_id" in index:
        ids, ids_missing = column("face_id")
        _require_integers(
            path,
            values=ids,
            missing=ids_missing,
            lines=line_arr,
            j=index["face_id"],
            name="face_id",
        )
        faces = sorted({int(v) for v in ids})
        if face_id is None:
            if len(faces) > 1:
                raise InputFileError(
                    path,
                    f"file holds {len(faces)} faces (face_id {', '.join(map(str, faces))}); "
                    "choose one with face_id=",
                )
            chosen: int | None = faces[0]
        else:
            if face_id not in faces:
                raise InputFileError(
                    path,
                    f"no face_id {face_id} in the file (it has {', '.join(map(str, faces))})",
                )
            chosen = face_id
        keep = ids == chosen
        if not np.all(keep):
            rows = [r for r, k in zip(rows, keep, strict=True) if k]
            line_arr = line_arr[keep]
    else:
        if face_id not in (None, 0):
            raise InputFileError(
                path, f"the file has no face_id column, cannot select face_id {face_id}"
            )
        chosen = None

    # --- time and frame numbers ---------------------------------------------------------
    t, t_missing = column("timestamp")
    _check_timestamps(path, t, t_missing, line_arr, index["timestamp"])
    if "frame" in index:
        frame_f, frame_missing = column("frame")
        _require_integers(
            path,
            values=frame_f,
            missing=frame_missing,
            lines=line_arr,
            j=index["frame"],
            name="frame",
        )
        frame_number = frame_f.astype(np.int64)
    else:
        frame_number = np.arange(1, len(rows) + 1, dtype=np.int64)

    # --- measurements -------------------------------------------------------------------
    success, success_missing = column("success")
    bad = ~success_missing & np.isfinite(success) & (success != 0.0) & (success != 1.0)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise InputFileError(
            path,
            f"success must be 0 or 1, got {success[k]:g}",
            line=int(line_arr[k]),
            column=_col_label(index["success"] + 1, names),
        )
    confidence, confidence_missing = column("confidence")
    measured: dict[str, FloatArray] = {
        "success": success[:, None],
        "confidence": confidence[:, None],
    }
    missing: dict[str, BoolArray] = {
        "success": success_missing[:, None],
        "confidence": confidence_missing[:, None],
    }
    columns: dict[str, tuple[str, ...]] = {"success": ("success",), "confidence": ("confidence",)}

    def group(key: str, cols: Sequence[str]) -> FloatArray:
        parsed = [column(c) for c in cols]
        values = np.stack([p[0] for p in parsed], axis=1)
        measured[key] = values
        missing[key] = np.stack([p[1] for p in parsed], axis=1)
        columns[key] = tuple(cols)
        return values

    au = group("au_intensity", AU_NAMES) if layout.has_au else None
    gaze: FloatArray | None = None
    if layout.gaze == "angles":
        gaze = group("gaze_angle", GAZE_ANGLE_COLUMNS)
    elif layout.gaze == "vectors":
        vec = group("gaze_vectors", GAZE_VECTOR_COLUMNS)
        gaze = gaze_angle_from_vectors(vec[:, 0:3], vec[:, 3:6])
    rot = group("head_rotation", HEAD_ROTATION_COLUMNS) if layout.has_rotation else None
    trans = group("head_translation", HEAD_TRANSLATION_COLUMNS) if layout.has_translation else None

    reasons = _frame_problems(measured, columns, min_confidence, missing=missing)
    valid = np.array([r is None for r in reasons], dtype=bool)
    return OpenFaceTrack(
        path=path,
        timestamp=_frozen(t),
        valid=_frozen(valid),
        invalid_reason=tuple(reasons),
        success=_frozen(success == 1.0),
        confidence=_frozen(confidence),
        au_intensity=None if au is None else _frozen(au),
        gaze_angle=None if gaze is None else _frozen(gaze),
        gaze_angle_derived=layout.gaze == "vectors",
        head_rotation=None if rot is None else _frozen(rot),
        head_translation=None if trans is None else _frozen(trans),
        frame_number=_frozen(frame_number),
        line=_frozen(line_arr),
        face_id=chosen,
    )


def gaze_angle_from_vectors(gaze_0: npt.ArrayLike, gaze_1: npt.ArrayLike) -> FloatArray:
    r"""OpenFace 2's gaze angles from the two eyes' unit gaze vectors.

    .. math::

        \bar g = \tfrac12 (g_0 + g_1), \quad
        (\theta_x, \theta_y) = \left(\operatorname{atan2}(\bar g_x, -\bar g_z),\
        \operatorname{atan2}(\bar g_y, -\bar g_z)\right)

    Args:
        gaze_0: Left-eye gaze vector(s) in the camera frame, shape (..., 3) [-].
        gaze_1: Right-eye gaze vector(s), shape (..., 3) [-].

    Returns:
        ``(gaze_angle_x, gaze_angle_y)``, shape (..., 2) [rad].
    """
    g = 0.5 * (np.asarray(gaze_0, dtype=float) + np.asarray(gaze_1, dtype=float))
    with np.errstate(invalid="ignore"):
        ax = np.arctan2(g[..., 0], -g[..., 2])
        ay = np.arctan2(g[..., 1], -g[..., 2])
    return np.stack([ax, ay], axis=-1)


# --------------------------------------------------------------------------------------------
# Helpers


def _frozen(a: _A) -> _A:
    a.flags.writeable = False
    return a


def _col_label(j1: int, names: Sequence[str] | None) -> str:
    """``"5 (AU12_r)"``: a 1-based column index and, when it exists, its name."""
    if names is not None and 1 <= j1 <= len(names):
        return f"{j1} ({names[j1 - 1]})"
    return str(j1)


def _parse_header(path: Path, header: str) -> list[str]:
    names = [n.strip() for n in header.split(",")]
    if is_number(names[0]):
        raise InputFileError(
            path, f"no header line: the first line starts with a number ({names[0]!r})", line=1
        )
    seen: dict[str, int] = {}
    for j, name in enumerate(names, start=1):
        if not name:
            raise InputFileError(path, "empty column name in the header", line=1, column=j)
        if name in seen:
            raise InputFileError(
                path,
                f"duplicate column name {name!r} (also column {seen[name]})",
                line=1,
                column=f"{j} ({name})",
            )
        seen[name] = j
    return names


@dataclass(frozen=True)
class _Layout:
    has_au: bool
    gaze: str  # "angles", "vectors" or "none"
    has_rotation: bool
    has_translation: bool

    @classmethod
    def resolve(cls, path: Path, index: dict[str, int], names: Sequence[str]) -> _Layout:
        for name in REQUIRED_COLUMNS:
            if name not in index:
                raise InputFileError(path, f"missing required column {name!r}", line=1)

        def present(cols: Sequence[str], what: str) -> bool:
            have = [c for c in cols if c in index]
            if have and len(have) != len(cols):
                lacking = [c for c in cols if c not in index]
                raise InputFileError(
                    path,
                    f"missing required column{'s' if len(lacking) > 1 else ''} "
                    f"{', '.join(repr(c) for c in lacking)}: the file has {what} "
                    f"columns ({', '.join(have[:3])}{', …' if len(have) > 3 else ''}) "
                    "but not all of them",
                    line=1,
                )
            return bool(have)

        has_au = present(AU_NAMES, "action-unit intensity")
        if present(GAZE_ANGLE_COLUMNS, "gaze-angle"):
            gaze = "angles"
        elif present(GAZE_VECTOR_COLUMNS, "gaze-vector"):
            gaze = "vectors"
        else:
            gaze = "none"
        has_rotation = present(HEAD_ROTATION_COLUMNS, "head-rotation")
        has_translation = present(HEAD_TRANSLATION_COLUMNS, "head-translation")
        if not (has_au or gaze != "none" or has_rotation):
            raise InputFileError(
                path,
                "no action-unit, gaze or head-pose columns: not an OpenFace "
                f"FeatureExtraction file? (columns: {', '.join(names[:6])}"
                f"{', …' if len(names) > 6 else ''})",
                line=1,
            )
        return cls(has_au, gaze, has_rotation, has_translation)


def _parse_column(
    path: Path, cells: list[str], lines: IntArray, j: int, name: str
) -> tuple[FloatArray, BoolArray]:
    """Parse one column; returns (values with NaN where empty, empty-cell mask)."""
    joined = "".join(cells)
    if joined.isascii() and "_" not in joined:
        try:
            values = np.array([float(c) for c in cells], dtype=float)
        except ValueError:
            pass
        else:
            return values, np.zeros(len(cells), dtype=bool)
    values = np.empty(len(cells), dtype=float)
    empty = np.zeros(len(cells), dtype=bool)
    for k, cell in enumerate(cells):
        try:
            values[k] = parse_cell(cell)
        except ValueError:
            shown = cell.strip()
            if len(shown) > 24:
                shown = shown[:21] + "..."
            raise InputFileError(
                path,
                f"not a number: {shown!r}",
                line=int(lines[k]),
                column=f"{j + 1} ({name})",
            ) from None
        empty[k] = not cell.strip()
    return values, empty


def _require_integers(
    path: Path, *, values: FloatArray, missing: BoolArray, lines: IntArray, j: int, name: str
) -> None:
    bad = missing | ~np.isfinite(values) | (values != np.round(values)) | (values < 0)
    if np.any(bad):
        k = int(np.argmax(bad))
        shown = "empty" if missing[k] else f"{values[k]:g}"
        raise InputFileError(
            path,
            f"{name} must be a non-negative integer, got {shown}",
            line=int(lines[k]),
            column=f"{j + 1} ({name})",
        )


def _check_timestamps(
    path: Path, t: FloatArray, missing: BoolArray, lines: IntArray, j: int
) -> None:
    label = f"{j + 1} (timestamp)"
    bad = missing | ~np.isfinite(t)
    if np.any(bad):
        k = int(np.argmax(bad))
        shown = "empty" if missing[k] else f"{t[k]}"
        raise InputFileError(
            path,
            f"timestamp must be a finite number, got {shown}",
            line=int(lines[k]),
            column=label,
        )
    if np.any(t < 0.0):
        k = int(np.argmax(t < 0.0))
        raise InputFileError(
            path, f"negative timestamp {t[k]:g} s", line=int(lines[k]), column=label
        )
    if t.size > 1 and np.all(t == t[0]):
        return  # image sequence (OpenFace's image mode writes timestamp 0 for every row)
    step = np.diff(t)
    if np.any(step <= 0.0):
        k = int(np.argmax(step <= 0.0)) + 1
        how = "goes backwards" if step[k - 1] < 0.0 else "repeats"
        raise InputFileError(
            path,
            f"timestamp {how}: {t[k]:g} s after {t[k - 1]:g} s (line {int(lines[k - 1])}); "
            "timestamps must increase",
            line=int(lines[k]),
            column=label,
        )


_RANGES: dict[str, tuple[float, float, str]] = {
    "confidence": (0.0, 1.0, "[0, 1]"),
    "au_intensity": (0.0, AU_INTENSITY_MAX, "[0, 5]"),
    "gaze_angle": (-math.pi, math.pi, "[-pi, pi]"),
    "gaze_vectors": (-1.0 - 1e-3, 1.0 + 1e-3, "[-1, 1]"),
    "head_rotation": (-math.pi - 1e-6, math.pi + 1e-6, "[-pi, pi]"),
}


def _frame_problems(
    measured: dict[str, FloatArray],
    columns: dict[str, tuple[str, ...]],
    min_confidence: float,
    missing: dict[str, BoolArray] | None,
) -> list[str | None]:
    """The first reason each frame is unusable (``None`` when it is fine), vectorised.

    Checks, in order: ``success = 0``; a NaN, infinite or empty measurement; low
    confidence; a measurement outside its physical range.
    """
    n = next(iter(measured.values())).shape[0]
    reasons: list[str | None] = [None] * n
    pending = np.ones(n, dtype=bool)

    def flag(mask: BoolArray, make: Callable[[int], str]) -> None:
        hit = np.flatnonzero(mask & pending)
        for k in hit:
            reasons[int(k)] = make(int(k))
        pending[hit] = False

    success = measured["success"][:, 0]
    flag(success == 0.0, lambda k: "face not tracked (success = 0)")
    for key, values in measured.items():
        nonfinite = ~np.isfinite(values)
        if np.any(nonfinite):
            empty = missing[key] if missing is not None else np.zeros(values.shape, dtype=bool)
            flag(np.any(nonfinite, axis=1), _describe_nonfinite(values, empty, columns[key]))
    conf = measured["confidence"][:, 0]
    flag(
        np.isfinite(conf) & (conf >= 0.0) & (conf < min_confidence),
        lambda k: f"low confidence {conf[k]:.2f} < {min_confidence:g}",
    )
    for key, (lo, hi, text) in _RANGES.items():
        if key in measured:
            values = measured[key]
            with np.errstate(invalid="ignore"):
                out = (values < lo) | (values > hi)
            if np.any(out):
                flag(np.any(out, axis=1), _describe_out_of_range(values, out, columns[key], text))
    return reasons


def _describe_nonfinite(
    values: FloatArray, empty: BoolArray, cols: tuple[str, ...]
) -> Callable[[int], str]:
    first = np.argmax(~np.isfinite(values), axis=1)

    def why(k: int) -> str:
        j = int(first[k])
        return f"{cols[j]} is empty" if empty[k, j] else f"{cols[j]} is {values[k, j]}"

    return why


def _describe_out_of_range(
    values: FloatArray, out: BoolArray, cols: tuple[str, ...], text: str
) -> Callable[[int], str]:
    first = np.argmax(out, axis=1)

    def why(k: int) -> str:
        j = int(first[k])
        return f"{cols[j]} = {values[k, j]:g} outside {text}"

    return why
