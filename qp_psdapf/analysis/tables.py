"""Fixed-width text tables of rows, for the command line."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["format_table", "format_value"]


def _fitting(rows: Sequence[Mapping[str, Any]], columns: list[str], width: int) -> list[str]:
    """The leading columns whose table is at most ``width`` wide (at least one)."""
    used = 0
    for k, c in enumerate(columns):
        cell = max([len(c)] + [len(format_value(row[c])) if c in row else 1 for row in rows])
        used += cell + (2 if k else 0)
        if used > width:
            return columns[: max(k, 1)]
    return columns


def format_value(value: Any) -> str:
    """One cell of :func:`format_table`: yes/no, an integer, four significant digits or text.

    Args:
        value: The cell's value (a bool, an integer, a float in any unit, or anything).

    Returns:
        The text: floats with four significant digits, scientific notation outside
        [1e-3, 1e5), ``nan`` and ``inf`` as Python writes them.
    """
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        number = float(value)
        if not math.isfinite(number):
            return str(number)
        if number != 0.0 and (abs(number) >= 1e5 or abs(number) < 1e-3):
            return f"{number:.3e}"
        return f"{number:.4g}" if abs(number) < 1000 else f"{number:.0f}"
    return str(value)


def format_table(
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[str] | None = None,
    width: int | None = None,
) -> str:
    """Render rows as a fixed-width text table (for the command line).

    Numbers are right-aligned with four significant digits (scientific
    notation outside [1e-3, 1e5)), text left-aligned, booleans as yes/no, and
    a missing key as ``-``. Each column is as wide as its widest cell.

    Args:
        rows: The rows.
        columns: The columns to show, in order; default the keys of the first row.
        width: The widest a line may be (a terminal's width, in characters): the
            last columns that do not fit are left out and a last line names how
            many; ``None``: every column.

    Returns:
        The header line, a rule of dashes, one line per row; no trailing newline.
    """
    if columns is None:
        columns = list(rows[0]) if rows else []
    columns = list(columns)
    if width is not None:
        shown = _fitting(rows, columns, width)
        if len(shown) < len(columns):
            left_out = len(columns) - len(shown)
            return (
                format_table(rows, shown)
                + f"\n({left_out} more column{'s' if left_out > 1 else ''}: widen the terminal,"
                " or read the CSV)"
            )
    cells = [[format_value(row[c]) if c in row else "-" for c in columns] for row in rows]
    numeric = [
        all(
            isinstance(row.get(c), (int, float, np.integer, np.floating))
            and not isinstance(row.get(c), (bool, np.bool_))
            for row in rows
            if c in row
        )
        for c in columns
    ]
    widths = [max([len(c)] + [len(line[i]) for line in cells]) for i, c in enumerate(columns)]

    def render(values: Sequence[str]) -> str:
        parts = [
            v.rjust(w) if right else v.ljust(w)
            for v, w, right in zip(values, widths, numeric, strict=True)
        ]
        return "  ".join(parts).rstrip()

    lines = [render(list(columns)), "  ".join("-" * w for w in widths)]
    lines.extend(render(line) for line in cells)
    return "\n".join(lines)
