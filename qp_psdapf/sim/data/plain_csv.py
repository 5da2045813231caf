"""Reader of a plain hand CSV (``kind="csv"``).

A header ``t,hand_x,hand_y,hand_z`` and optionally ``elbow_x,elbow_y,elbow_z`` (in
any order, other columns allowed), then at least two data rows: seconds and
metres, z up, ``t`` finite and strictly increasing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from ...core.exceptions import InputFileError
from .rows import Row, column_label, data_lines, parse_rows
from .track import FloatArray, HandTrajectory, clean_track

PLAIN_CSV = "csv"
"""The format's ``kind`` name."""
HAND_COLUMNS = ("t", "hand_x", "hand_y", "hand_z")
"""The columns a plain CSV must have."""
ELBOW_COLUMNS = ("elbow_x", "elbow_y", "elbow_z")
"""The elbow's columns: all or none."""


def _check_times(path: Path, t: FloatArray, data: Sequence[Row], column: str) -> None:
    """Every time finite and greater than the one before (``column`` for the message)."""
    for k, (ln, _) in enumerate(data):
        if math.isnan(t[k]):
            raise InputFileError(path, "t must be a finite number", line=ln, column=column)
        if k and not t[k] > t[k - 1]:
            raise InputFileError(
                path,
                f"t must increase: {t[k]:g} s after {t[k - 1]:g} s",
                line=ln,
                column=column,
            )


def read_plain_csv(path: Path) -> HandTrajectory:
    """The hand (and elbow) of a plain CSV.

    Args:
        path: The CSV file.

    Returns:
        The track.

    Raises:
        InputFileError: An unreadable or empty file, a missing column, part of the
            elbow's columns, fewer than two data rows, a malformed row or cell, or a
            time that is not finite or does not increase.
    """
    rows = data_lines(path)
    line, first = rows[0]
    names = [c.strip() for c in first.split(",")]
    for need in HAND_COLUMNS:
        if need not in names:
            raise InputFileError(path, f"missing column {need!r} in the header", line=line)
    has_elbow = [c in names for c in ELBOW_COLUMNS]
    if any(has_elbow) and not all(has_elbow):
        raise InputFileError(path, "elbow columns must be all of elbow_x/y/z or none", line=line)
    wanted = list(HAND_COLUMNS) + (list(ELBOW_COLUMNS) if all(has_elbow) else [])
    cols = [names.index(c) for c in wanted]
    data = rows[1:]
    if len(data) < 2:
        raise InputFileError(path, "fewer than two data rows")
    values = parse_rows(path, data, names, cols)
    t = values[:, 0]
    _check_times(path, t, data, column_label(cols[0] + 1, names))
    elbow = values[:, 4:7] if all(has_elbow) else None
    return clean_track(path, t, values[:, 1:4], elbow, f"{PLAIN_CSV}:{path}")


__all__ = ["ELBOW_COLUMNS", "HAND_COLUMNS", "PLAIN_CSV", "read_plain_csv"]
