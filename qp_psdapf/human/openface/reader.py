"""Read one OpenFace FeatureExtraction CSV into an :class:`OpenFaceTrack`.

The accepted dialects, and which problems are file-fatal and which mark single
frames invalid, are described in :mod:`qp_psdapf.human.openface`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError, InputFileError
from ...core.text import read_text
from .columns import check_timestamps, measurement_columns, parse_column, require_integers
from .gaze import gaze_angle_from_vectors
from .schema import (
    ColumnLayout,
    column_label,
    parse_header,
)
from .track import OpenFaceTrack
from .validity import DEFAULT_MIN_CONFIDENCE, frame_problems

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
_A = TypeVar("_A", bound="np.ndarray[Any, Any]")


def read_openface(
    path: str | Path,
    *,
    face_id: int | None = None,
    min_confidence: float = DEFAULT_MIN_CONFIDENCE,
    drop_truncated_last_row: bool = False,
) -> OpenFaceTrack:
    """Read one OpenFace FeatureExtraction CSV (2.x, or the 1.x header).

    See :mod:`qp_psdapf.human.openface` for the accepted dialects and for which
    problems are file-fatal and which mark single frames invalid.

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
        ConfigError: If ``min_confidence`` is outside [0, 1].
        InputFileError: For every file-fatal problem, naming file, line and column.
    """
    path = Path(path)
    if not 0.0 <= min_confidence <= 1.0:
        raise ConfigError(
            f"read_openface: min_confidence must be in [0, 1], got {min_confidence!r}"
        )
    table, layout = _read_table(path, drop_truncated_last_row)
    chosen = _select_face(table, face_id)
    t, t_missing = table.column("timestamp")
    check_timestamps(path, t, t_missing, table.lines, table.index["timestamp"])
    if "frame" in table.index:
        frame_number = table.integers("frame").astype(np.int64)
    else:
        frame_number = np.arange(1, len(table.rows) + 1, dtype=np.int64)
    m = _measure(table, layout)
    reasons = frame_problems(m.values, m.columns, min_confidence, missing=m.missing)
    valid = np.array([r is None for r in reasons], dtype=bool)
    au = m.values.get("au_intensity")
    gaze = m.values.get("gaze_angle")
    if layout.gaze == "vectors":
        vec = m.values["gaze_vectors"]
        gaze = gaze_angle_from_vectors(vec[:, 0:3], vec[:, 3:6])
    rot = m.values.get("head_rotation")
    trans = m.values.get("head_translation")
    return OpenFaceTrack(
        path=path,
        timestamp=_frozen(t),
        valid=_frozen(valid),
        invalid_reason=tuple(reasons),
        success=_frozen(m.success == 1.0),
        confidence=_frozen(m.confidence),
        au_intensity=None if au is None else _frozen(au),
        gaze_angle=None if gaze is None else _frozen(gaze),
        gaze_angle_derived=layout.gaze == "vectors",
        head_rotation=None if rot is None else _frozen(rot),
        head_translation=None if trans is None else _frozen(trans),
        frame_number=_frozen(frame_number),
        line=_frozen(table.lines),
        face_id=chosen,
    )


@dataclass
class _Table:
    """A file's data rows, split into fields, with their 1-based source lines."""

    path: Path
    names: list[str]
    index: dict[str, int]
    rows: list[list[str]]
    lines: IntArray

    def column(self, name: str) -> tuple[FloatArray, BoolArray]:
        """Column ``name`` parsed: values (NaN where empty) and the empty-cell mask."""
        j = self.index[name]
        return parse_column(self.path, [r[j] for r in self.rows], self.lines, j, name)

    def integers(self, name: str) -> FloatArray:
        """Column ``name`` parsed and checked to hold non-negative integers."""
        values, missing = self.column(name)
        require_integers(
            self.path,
            values=values,
            missing=missing,
            lines=self.lines,
            j=self.index[name],
            name=name,
        )
        return values


@dataclass(frozen=True)
class _Measured:
    """The measurement columns: per group its values, empty cells and column names."""

    success: FloatArray
    confidence: FloatArray
    values: dict[str, FloatArray]
    missing: dict[str, BoolArray]
    columns: dict[str, tuple[str, ...]]


def _read_table(path: Path, drop_truncated_last_row: bool) -> tuple[_Table, ColumnLayout]:
    text = read_text(path, "an OpenFace CSV file")
    lines = text.split("\n")
    while lines and lines[-1].strip() == "":
        lines.pop()
    if not lines:
        raise InputFileError(path, "empty file: no OpenFace header")
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in lines]
    names = parse_header(path, lines[0])
    index = {name: j for j, name in enumerate(names)}
    layout = ColumnLayout.resolve(path, index, names)
    rows, row_lines = _data_rows(path, lines, names, drop_truncated_last_row)
    if not rows:
        raise InputFileError(path, "no data rows after the header", line=1)
    return _Table(path, names, index, rows, np.asarray(row_lines, dtype=np.int64)), layout


def _data_rows(
    path: Path, lines: list[str], names: list[str], drop_truncated_last_row: bool
) -> tuple[list[list[str]], list[int]]:
    """The fields of every line after the header, and each one's 1-based line."""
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
                    column=column_label(first_missing, names),
                )
            raise InputFileError(
                path,
                f"row has {len(fields)} fields, the header has {n_fields}",
                line=lineno,
                column=column_label(min(len(fields), n_fields) + 1, names)
                if len(fields) < n_fields
                else column_label(n_fields + 1, None),
            )
        rows.append(fields)
        row_lines.append(lineno)
    return rows, row_lines


def _select_face(table: _Table, face_id: int | None) -> int | None:
    """The face to read (``None``: the file has no ``face_id``); drops the others' rows."""
    path = table.path
    if "face_id" not in table.index:
        if face_id not in (None, 0):
            raise InputFileError(
                path, f"the file has no face_id column, cannot select face_id {face_id}"
            )
        return None
    ids = table.integers("face_id")
    faces = sorted({int(v) for v in ids})
    if face_id is None:
        if len(faces) > 1:
            raise InputFileError(
                path,
                f"file holds {len(faces)} faces (face_id {', '.join(map(str, faces))}); "
                "choose one with face_id=",
            )
        chosen = faces[0]
    else:
        if face_id not in faces:
            raise InputFileError(
                path,
                f"no face_id {face_id} in the file (it has {', '.join(map(str, faces))})",
            )
        chosen = face_id
    keep = ids == chosen
    if not np.all(keep):
        table.rows = [r for r, k in zip(table.rows, keep, strict=True) if k]
        table.lines = table.lines[keep]
    return chosen


def _measure(table: _Table, layout: ColumnLayout) -> _Measured:
    """Parse ``success``, ``confidence`` and the column groups ``layout`` names."""
    values, missing, columns = measurement_columns(
        table.column, table.lines, table.path, table.index, table.names, layout
    )
    return _Measured(values["success"][:, 0], values["confidence"][:, 0], values, missing, columns)


def _frozen(a: _A) -> _A:
    a.flags.writeable = False
    return a
