"""The rows of an OpenFace CSV as they arrive: frames parsed and checked as the reader does.

:class:`RowParser` turns complete lines of a file that is still being written into
:class:`~qp_psdapf.human.openface.OpenFaceFrame` values, a chunk of lines at a time,
with the file reader's own pieces: the header through :func:`~.schema.parse_header`
and :meth:`~.schema.ColumnLayout.resolve`, each used column through
:func:`~.columns.parse_column` (the package's one cell parser,
:func:`~qp_psdapf.core.text.parse_cell`), the timestamp, ``frame`` and ``face_id``
checks of :mod:`~.columns`, the per-frame validity of :func:`~.validity.frame_problems`,
and each frame built by :class:`~.track.OpenFaceTrack`'s indexing. The frames of a
finished, well-formed file therefore equal those of
:func:`~qp_psdapf.human.openface.read_openface`.

What differs is what a broken row does. The reader refuses the whole file at a row
it cannot read (the wrong field count, a cell that is not a number, a timestamp
missing, negative or out of order, ``success`` other than 0 or 1, a non-integer
``frame`` or ``face_id``, bytes that are not UTF-8); a live stream cannot stop, and
*unknown means dangerous*, so here that row becomes an **invalid frame** whose
reason is the reader's message (``success`` false, confidence 0). Its ``.t`` is the
row's own timestamp when that one is usable, else the last good one. A header the
reader would refuse is still fatal (:class:`~qp_psdapf.core.exceptions.InputFileError`):
nothing of such a file can be read. Empty lines carry no frame and are skipped.

Faces: with ``face_id=None`` the parser follows the face of the first row that names
one (OpenFace's ``FeatureExtraction`` tracks one face) and skips rows of other faces;
a given ``face_id`` keeps that face's rows only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from ...core.exceptions import InputFileError
from ...core.text import parse_cell
from .columns import check_timestamps, measurement_columns, parse_column, require_integers
from .frame import OpenFaceFrame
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

#: A data line: its 1-based line number and its bytes (no line end).
Line = tuple[int, bytes]


class RowParser:
    """Frames from the lines of one OpenFace CSV, a chunk at a time, in file order.

    Args:
        path: The file, for the messages and the frames' tracks.
        header: The first line's bytes, without its line end (a UTF-8 byte-order
            mark is dropped).
        face_id: The face to keep; ``None`` follows the first face seen.
        min_confidence: Confidence below which a frame counts as face lost [-].

    Raises:
        InputFileError: The header is not UTF-8, holds a NUL byte, or is one the
            reader refuses; ``face_id`` given for a file without a ``face_id`` column.
    """

    def __init__(
        self,
        path: Path,
        header: bytes,
        *,
        face_id: int | None = None,
        min_confidence: float = DEFAULT_MIN_CONFIDENCE,
    ) -> None:
        self.path = path
        self.names = parse_header(path, _decode(path, header.removeprefix(b"\xef\xbb\xbf"), 1))
        self.index = {name: j for j, name in enumerate(self.names)}
        self.layout = ColumnLayout.resolve(path, self.index, self.names)
        if "face_id" not in self.index and face_id not in (None, 0):
            raise InputFileError(
                path, f"the file has no face_id column, cannot select face_id {face_id}"
            )
        self.face_id = face_id if "face_id" in self.index else None
        self.min_confidence = min_confidence
        self.rows = 0  # rows of the chosen face so far (the frame number without a column)
        self._last_t: float | None = None
        self._last_line = 1
        self._all_equal = True  # every timestamp so far equal (OpenFace's image mode)

    def frames(self, lines: Sequence[Line], *, truncated_last: bool = False) -> list[OpenFaceFrame]:
        """The frames of the next complete lines, in order (an unreadable row: an invalid frame).

        Args:
            lines: The lines after the ones already parsed, each ``(line number, bytes)``.
            truncated_last: The last line is the writer's final, unterminated one: a
                short field count there reads "truncated last row".

        Returns:
            One frame per row of the chosen face (empty lines and other faces skipped).
        """
        rows = []
        for lineno, data in lines:
            if data.strip():
                rows.append((lineno, data))
        if not rows:
            return []
        try:
            return self._parse(rows, truncated_last)
        except InputFileError:
            pass  # one row at a time, so that only the bad ones are marked
        out: list[OpenFaceFrame] = []
        for k, row in enumerate(rows):
            try:
                out += self._parse([row], truncated_last and k == len(rows) - 1)
            except InputFileError as error:
                frame = self._unreadable(row, error)
                if frame is not None:
                    out.append(frame)
        return out

    def _split(self, rows: Sequence[Line], truncated_last: bool) -> list[list[str]]:
        """Each row's fields, checked against the header's count."""
        n = len(self.names)
        out = []
        for k, (lineno, data) in enumerate(rows):
            fields = _decode(self.path, data, lineno).split(",")
            if len(fields) != n:
                short = len(fields) < n
                if short and truncated_last and k == len(rows) - 1:
                    reason = (
                        f"truncated last row: {len(fields)} of {n} fields (the writer "
                        "stopped mid-write?)"
                    )
                else:
                    reason = f"row has {len(fields)} fields, the header has {n}"
                first_bad = len(fields) + 1 if short else n + 1
                column = column_label(first_bad, self.names if short else None)
                raise InputFileError(self.path, reason, line=lineno, column=column)
            out.append(fields)
        return out

    def _parse(self, rows: Sequence[Line], truncated_last: bool) -> list[OpenFaceFrame]:
        """The frames of ``rows``, all readable, else an error naming the first bad cell."""
        fields = self._split(rows, truncated_last)
        lines = np.array([lineno for lineno, _ in rows], dtype=np.int64)
        chosen = self.face_id
        if "face_id" in self.index:
            ids = self._integers(fields, lines, "face_id")
            if chosen is None:
                chosen = int(ids[0])
            keep = ids == chosen
            fields = [f for f, k in zip(fields, keep, strict=True) if k]
            lines = lines[keep]
            if not fields:
                return []
        t, t_missing = self._column(fields, lines, "timestamp")
        self._check_times(t, t_missing, lines)
        if "frame" in self.index:
            number = self._integers(fields, lines, "frame").astype(np.int64)
        else:
            number = np.arange(self.rows + 1, self.rows + len(fields) + 1, dtype=np.int64)
        values, missing, columns = measurement_columns(
            lambda name: self._column(fields, lines, name),
            lines, self.path, self.index, self.names, self.layout,
        )  # fmt: skip
        reasons = frame_problems(values, columns, self.min_confidence, missing=missing)
        gaze = values.get("gaze_angle")
        if self.layout.gaze == "vectors":
            vec = values["gaze_vectors"]
            gaze = gaze_angle_from_vectors(vec[:, 0:3], vec[:, 3:6])
        track = OpenFaceTrack(
            path=self.path,
            timestamp=_frozen(t),
            valid=_frozen(np.array([r is None for r in reasons], dtype=bool)),
            invalid_reason=tuple(reasons),
            success=_frozen(values["success"][:, 0] == 1.0),
            confidence=_frozen(values["confidence"][:, 0]),
            au_intensity=_optional(values.get("au_intensity")),
            gaze_angle=_optional(gaze),
            gaze_angle_derived=self.layout.gaze == "vectors",
            head_rotation=_optional(values.get("head_rotation")),
            head_translation=_optional(values.get("head_translation")),
            frame_number=_frozen(number),
            line=_frozen(lines),
            face_id=chosen,
        )
        # Everything read: commit.
        self.face_id = chosen
        self.rows += len(fields)
        first = t[0] if self._last_t is None else self._last_t
        self._all_equal = self._all_equal and bool(np.all(t == first))
        self._last_t = float(t[-1])
        self._last_line = int(lines[-1])
        return list(track)

    def _column(
        self, fields: list[list[str]], lines: IntArray, name: str
    ) -> tuple[FloatArray, BoolArray]:
        j = self.index[name]
        return parse_column(self.path, [f[j] for f in fields], lines, j, name)

    def _integers(self, fields: list[list[str]], lines: IntArray, name: str) -> FloatArray:
        values, missing = self._column(fields, lines, name)
        j = self.index[name]
        require_integers(self.path, values=values, missing=missing, lines=lines, j=j, name=name)
        return values

    def _check_times(self, t: FloatArray, missing: BoolArray, lines: IntArray) -> None:
        """The reader's timestamp checks, across the chunks read so far."""
        j = self.index["timestamp"]
        if self._last_t is None:
            check_timestamps(self.path, t, missing, lines, j)
            return
        t_all = np.concatenate([[self._last_t], t])
        check_timestamps(
            self.path,
            t_all,
            np.concatenate([[False], missing]),
            np.concatenate([[self._last_line], lines]),
            j,
        )
        if np.all(t_all == t_all[0]) and not self._all_equal:
            raise InputFileError(
                self.path,
                f"timestamp repeats: {t[0]:g} s after {self._last_t:g} s (line "
                f"{self._last_line}); timestamps must increase",
                line=int(lines[0]),
                column=f"{j + 1} (timestamp)",
            )

    def _unreadable(self, row: Line, error: InputFileError) -> OpenFaceFrame | None:
        """The invalid frame of a row the reader would refuse (``None``: another face's row)."""
        lineno, data = row
        fields = data.decode("utf-8", errors="replace").split(",")
        face = self._cell(fields, "face_id")
        if self.face_id is not None and math.isfinite(face) and face != self.face_id:
            return None
        t = self._cell(fields, "timestamp")
        last = self._last_t
        usable = math.isfinite(t) and t >= 0.0 and (last is None or t > last)
        if usable:
            self._all_equal = self._all_equal and last is None
            self._last_t, self._last_line = t, lineno
        self.rows += 1
        number = self._cell(fields, "frame")
        where = f" (column {error.column})" if error.column is not None else ""
        return OpenFaceFrame(
            t=t if usable else (last if last is not None else 0.0),
            valid=False,
            invalid_reason=f"unreadable row: {error.reason}{where}",
            success=False,
            confidence=0.0,
            frame_number=int(number) if number >= 0 and number.is_integer() else self.rows,
            face_id=self.face_id,
            line=lineno,
        )

    def _cell(self, fields: list[str], name: str) -> float:
        """One cell of a raw row as a number, NaN when absent or unreadable."""
        j = self.index.get(name)
        if j is None or j >= len(fields):
            return math.nan
        try:
            return parse_cell(fields[j])
        except ValueError:
            return math.nan


def _decode(path: Path, data: bytes, lineno: int) -> str:
    """A line's text (a CR line end dropped), or the reader's error for bytes that are not."""
    if data.endswith(b"\r"):
        data = data[:-1]
    if b"\x00" in data:
        raise InputFileError(path, "binary data (NUL byte): not an OpenFace CSV file", line=lineno)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        bad = data[error.start : error.start + 1].hex()
        raise InputFileError(path, f"not UTF-8 text (byte 0x{bad})", line=lineno) from None


def _frozen(a: _A) -> _A:
    a.flags.writeable = False
    return a


def _optional(a: FloatArray | None) -> FloatArray | None:
    return None if a is None else _frozen(a)


__all__ = ["Line", "RowParser"]
