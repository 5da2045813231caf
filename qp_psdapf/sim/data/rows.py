"""Numeric text tables of the hand recordings: lines, headers, field counts and cells.

Shared by the text readers of :mod:`qp_psdapf.sim.data`. Every problem raises an
:class:`~qp_psdapf.core.exceptions.InputFileError` naming the file, the 1-based
line and the column as ``index (name)``: unreadable or non-UTF-8 text, an empty
file, a wrong header, a row with the wrong number of fields, a cell that is not a
number. Cells are parsed by the package's one cell parser,
:func:`~qp_psdapf.core.text.parse_cell`; an empty or non-finite cell reads as NaN
(a lost joint).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

import numpy as np

from ...core.exceptions import InputFileError
from ...core.text import parse_cell, read_text
from .track import FloatArray

Row = tuple[int, str]
"""A non-empty line and its 1-based number."""


def data_lines(path: Path) -> list[Row]:
    """The non-empty lines of a hand-data file, with their 1-based numbers.

    Raises:
        InputFileError: The file is unreadable (:func:`~qp_psdapf.core.text.read_text`)
            or has no non-empty line.
    """
    text = read_text(path, "a hand-data file")
    rows = [(i, s) for i, s in enumerate(text.splitlines(), start=1) if s.strip()]
    if not rows:
        raise InputFileError(path, "empty file")
    return rows


def header_rows(path: Path, expected: Sequence[str]) -> list[Row]:
    """The rows after a comma-separated header that must be exactly ``expected``.

    Raises:
        InputFileError: The file is unreadable or empty, or the header differs.
    """
    rows = data_lines(path)
    line, first = rows[0]
    cells = tuple(c.strip() for c in first.split(","))
    if cells != tuple(expected):
        raise InputFileError(
            path,
            f"header must be {','.join(expected)!r}, got {first.strip()[:60]!r}",
            line=line,
        )
    return rows[1:]


def column_label(j: int, names: Sequence[str] | None) -> str:
    """``"3 (z)"``: 1-based column index and, when known, its name."""
    if names is not None and 1 <= j <= len(names):
        return f"{j} ({names[j - 1]})"
    return str(j)


def check_field_count(
    path: Path, line: int, cells: Sequence[str], names: Sequence[str], *, where: bool
) -> None:
    """Check that a row has one field per name.

    Args:
        path: For the error message.
        line: The row's 1-based line.
        cells: The row's fields.
        names: Column names (or placeholders), fixing the field count.
        where: Add ``(missing|extra from column j)`` to the message.

    Raises:
        InputFileError: With the first missing column (named) or the first extra one.
    """
    n = len(names)
    if len(cells) == n:
        return
    j = min(len(cells), n) + 1
    reason = f"expected {n} fields, got {len(cells)}"
    if where:
        what = "missing" if len(cells) < n else "extra"
        reason += f" ({what} from column {j})"
    raise InputFileError(
        path, reason, line=line, column=column_label(j, names) if len(cells) < n else str(j)
    )


def _parse_float(cell: str) -> float:
    """A cell as a float; ``nan`` for empty and non-finite cells (a lost joint)."""
    value = parse_cell(cell)
    return value if math.isfinite(value) else math.nan


def _not_a_number(
    path: Path, cell: str, line: int, j: int, names: Sequence[str] | None
) -> NoReturn:
    shown = cell.strip()
    if len(shown) > 24:
        shown = shown[:21] + "..."
    raise InputFileError(path, f"not a number: {shown!r}", line=line, column=column_label(j, names))


def parse_rows(
    path: Path,
    rows: Sequence[Row],
    names: Sequence[str],
    columns: Sequence[int],
    *,
    sep: str | None = ",",
) -> FloatArray:
    """Parse rows of a numeric table; checks every row's field count, parses ``columns``.

    Args:
        path: For error messages.
        rows: ``(line, text)`` pairs.
        names: Column names (or placeholders), fixing the field count.
        columns: 0-based columns to parse.
        sep: Field separator (``None``: whitespace).

    Returns:
        Shape (len(rows), len(columns)), NaN for empty or non-finite cells.

    Raises:
        InputFileError: A row with the wrong field count, or a cell that is not a number.
    """
    out = np.empty((len(rows), len(columns)))
    for r, (line, text) in enumerate(rows):
        cells = text.split(sep)
        check_field_count(path, line, cells, names, where=True)
        for c, j in enumerate(columns):
            try:
                out[r, c] = _parse_float(cells[j])
            except ValueError:
                _not_a_number(path, cells[j], line, j + 1, names)
    return out


__all__ = [
    "Row",
    "check_field_count",
    "column_label",
    "data_lines",
    "header_rows",
    "parse_rows",
]
