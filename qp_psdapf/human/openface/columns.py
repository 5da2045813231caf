"""One column of an OpenFace CSV: its cells as numbers, and the checks of the key columns.

Cells go through the package's one cell parser,
:func:`qp_psdapf.core.text.parse_cell` (a column of plain decimal numbers, the
common case, takes Python's ``float`` directly). Each problem is an
:class:`~qp_psdapf.core.exceptions.InputFileError` naming file, line and column.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ...core.exceptions import InputFileError
from ...core.text import parse_cell
from .schema import (
    AU_NAMES,
    GAZE_ANGLE_COLUMNS,
    GAZE_VECTOR_COLUMNS,
    HEAD_ROTATION_COLUMNS,
    HEAD_TRANSLATION_COLUMNS,
    ColumnLayout,
    column_label,
)

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


def parse_column(
    path: Path, cells: list[str], lines: IntArray, j: int, name: str
) -> tuple[FloatArray, BoolArray]:
    """Parse one column's cells.

    Args:
        path: The file, for the messages.
        cells: The column's cells, one per data row.
        lines: 1-based line of each row, shape (n,).
        j: 0-based column index.
        name: Column name.

    Returns:
        The values (NaN where empty), shape (n,), and the empty-cell mask, shape (n,).

    Raises:
        InputFileError: A cell is not a number.
    """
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


def require_integers(
    path: Path, *, values: FloatArray, missing: BoolArray, lines: IntArray, j: int, name: str
) -> None:
    """Check that a column (``frame``, ``face_id``) holds non-negative integers.

    Args:
        path: The file, for the messages.
        values: The parsed column, shape (n,).
        missing: Its empty cells, shape (n,).
        lines: 1-based line of each row, shape (n,).
        j: 0-based column index.
        name: Column name.

    Raises:
        InputFileError: At the first empty, non-finite, fractional or negative value.
    """
    bad = missing | ~np.isfinite(values) | (values != np.round(values)) | (values < 0)
    _reject_first(
        path,
        bad,
        (values, missing, lines),
        f"{name} must be a non-negative integer",
        "g",
        f"{j + 1} ({name})",
    )


def check_timestamps(
    path: Path, t: FloatArray, missing: BoolArray, lines: IntArray, j: int
) -> None:
    """Check the ``timestamp`` column: finite, non-negative, increasing.

    Every timestamp equal is accepted too: OpenFace's image mode writes 0 for
    every row.

    Args:
        path: The file, for the messages.
        t: The timestamps [s], shape (n,).
        missing: Their empty cells, shape (n,).
        lines: 1-based line of each row, shape (n,).
        j: 0-based column index.

    Raises:
        InputFileError: At the first missing, non-finite or negative timestamp, or
            the first that goes backwards or repeats.
    """
    label = f"{j + 1} (timestamp)"
    bad = missing | ~np.isfinite(t)
    _reject_first(path, bad, (t, missing, lines), "timestamp must be a finite number", "", label)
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


def measurement_columns(
    column: Callable[[str], tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]],
    lines: npt.NDArray[np.int64],
    path: Path,
    index: Mapping[str, int],
    names: Sequence[str],
    layout: ColumnLayout,
) -> tuple[
    dict[str, npt.NDArray[np.float64]],
    dict[str, npt.NDArray[np.bool_]],
    dict[str, tuple[str, ...]],
]:
    """``success``, ``confidence`` and the column groups ``layout`` names, parsed.

    Args:
        column: A column's values and empty cells, by name (:func:`parse_column`'s).
        lines: The rows' line numbers in the file.
        path: The file (for errors).
        index: Column name -> its index.
        names: The header's column names.
        layout: Which groups the file has.

    Returns:
        Per group (``success``, ``confidence``, ``au_intensity``, ``gaze_angle`` or
        ``gaze_vectors``, ``head_rotation``, ``head_translation``): its values (rows,
        columns), its empty cells, its column names.

    Raises:
        InputFileError: A ``success`` cell that is neither 0 nor 1 (line and column).
    """
    success, success_missing = column("success")
    bad = ~success_missing & np.isfinite(success) & (success != 0.0) & (success != 1.0)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise InputFileError(
            path,
            f"success must be 0 or 1, got {success[k]:g}",
            line=int(lines[k]),
            column=column_label(index["success"] + 1, names),
        )
    confidence, confidence_missing = column("confidence")
    values = {"success": success[:, None], "confidence": confidence[:, None]}
    missing = {"success": success_missing[:, None], "confidence": confidence_missing[:, None]}
    columns: dict[str, tuple[str, ...]] = {"success": ("success",), "confidence": ("confidence",)}
    groups: list[tuple[str, tuple[str, ...]]] = []
    if layout.has_au:
        groups.append(("au_intensity", AU_NAMES))
    if layout.gaze == "angles":
        groups.append(("gaze_angle", GAZE_ANGLE_COLUMNS))
    elif layout.gaze == "vectors":
        groups.append(("gaze_vectors", GAZE_VECTOR_COLUMNS))
    if layout.has_rotation:
        groups.append(("head_rotation", HEAD_ROTATION_COLUMNS))
    if layout.has_translation:
        groups.append(("head_translation", HEAD_TRANSLATION_COLUMNS))
    for key, cols in groups:
        parsed = [column(c) for c in cols]
        values[key] = np.stack([p[0] for p in parsed], axis=1)
        missing[key] = np.stack([p[1] for p in parsed], axis=1)
        columns[key] = cols
    return values, missing, columns


def _reject_first(
    path: Path,
    bad: BoolArray,
    column: tuple[FloatArray, BoolArray, IntArray],
    rule: str,
    spec: str,
    label: str,
) -> None:
    """Raise for the first ``bad`` cell of a column: ``"<rule>, got <value or empty>"``.

    Args:
        path: The file, for the messages.
        bad: Which cells break the rule, shape (n,).
        column: The column's values, empty cells and 1-based lines, each shape (n,).
        rule: What the column must hold.
        spec: Format spec of the value shown (``"g"``, or ``""`` for ``str``).
        label: The column, as the error names it.

    Raises:
        InputFileError: If any cell is bad.
    """
    if np.any(bad):
        values, missing, lines = column
        k = int(np.argmax(bad))
        shown = "empty" if missing[k] else format(values[k], spec)
        raise InputFileError(path, f"{rule}, got {shown}", line=int(lines[k]), column=label)
