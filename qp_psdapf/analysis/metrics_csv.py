"""The ``metrics.csv`` contract: its columns and their types, written and read back.

:class:`MetricsRow` is the schema of one row (the public contract), in column
order; :data:`METRICS_COLUMNS` and :data:`METRICS_TYPES` are derived from it.
:func:`write_metrics_csv` stores rows atomically and :func:`read_metrics_csv`
loads them with every cell converted to its column's type.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, TypedDict, get_type_hints

import numpy as np

from ..core.atomic import atomic_open
from ..core.exceptions import DataError, InputFileError

__all__ = [
    "AVOIDABLE_VALUES",
    "EMPTY_WHEN_NAN",
    "METRICS_COLUMNS",
    "METRICS_TYPES",
    "MetricsRow",
    "read_metrics_csv",
    "write_metrics_csv",
]


class MetricsRow(TypedDict):
    """The schema of one ``metrics.csv`` row (the public contract), in column order.

    :data:`METRICS_COLUMNS` and :data:`METRICS_TYPES` are derived from it. The
    functions return plain ``dict[str, Any]`` with these keys, in this order,
    so that callers may add keys of their own (a log path, a wall time).

    Attributes:
        scenario: Scenario name.
        seed: Random seed of the episode.
        method: Method name (``apf``, ``sdapf``, ``psdapf``, ``qp_psdapf``, ``mink_ca``).
        success: The final goal was reached (:func:`goal_outcome`).
        time_to_goal_s: Time from the episode start to reaching it [s], NaN if never.
        min_separation_m: :func:`min_separation` [m].
        below_dmin_s: Time with separation below ``d_min`` (:func:`time_below`) [s].
        below_protective_s: Time with separation below the protective distance [s].
        path_length_m: :func:`path_length` of the gripper [m].
        sharp_turns: :func:`sharp_turns` of the gripper path.
        fall_backs: :func:`fall_backs` (progress reversals).
        rms_jerk: :func:`rms_jerk` of the gripper [m/s³].
        mean_speed_normal: :func:`mean_speed_normal` [m/s].
        mean_speed_abnormal: :func:`mean_speed_abnormal` [m/s].
        min_step: :func:`min_step` of the step size :math:`S` [m].
        tick_median_us: Median wall time of the control tick [µs].
        tick_p99_us: 99th percentile of the wall time of the control tick [µs].
        qp_fallbacks: :func:`qp_fallbacks`, ticks whose command was a fallback.
        avoidable: For an episode that went below ``d_min``: ``"true"`` when the
            evasion oracle (:class:`~qp_psdapf.safety.oracle.EvasionOracle`) found
            a motion of this arm that would have kept it, ``"false"`` when it found
            none, ``"unknown"`` when it was not run; empty when the floor held.
        contact_closing_speed: :func:`contact_closing_speed` [m/s]; empty (NaN)
            when the floor held.
        near_abnormal_s: Time the end effector spent within 0.5 m of the person
            while their face was abnormal or they were inattentive
            (:func:`near_abnormal`) [s].
        near_abnormal_mean_speed: Its mean speed there [m/s]; empty (NaN) when
            there was no such time.
    """

    scenario: str
    seed: int
    method: str
    success: bool
    time_to_goal_s: float
    min_separation_m: float
    below_dmin_s: float
    below_protective_s: float
    path_length_m: float
    sharp_turns: int
    fall_backs: int
    rms_jerk: float
    mean_speed_normal: float
    mean_speed_abnormal: float
    min_step: float
    tick_median_us: float
    tick_p99_us: float
    qp_fallbacks: int
    avoidable: str
    contact_closing_speed: float
    near_abnormal_s: float
    near_abnormal_mean_speed: float


#: Columns written empty (not ``nan``) when their value is NaN: they only have a
#: value for episodes that went below ``d_min``.
EMPTY_WHEN_NAN = frozenset({"contact_closing_speed", "near_abnormal_mean_speed"})

#: The values of the ``avoidable`` column.
AVOIDABLE_VALUES = ("true", "false", "unknown", "")

METRICS_COLUMNS: tuple[str, ...] = tuple(MetricsRow.__annotations__)
"""The ``metrics.csv`` columns, in order (DESIGN.md, "The public contract")."""

METRICS_TYPES: Mapping[str, type] = get_type_hints(MetricsRow)
"""The Python type of each column, as :func:`read_metrics_csv` returns it."""


_TRUE = {"true", "1", "yes"}
_FALSE = {"false", "0", "no"}


def _format_cell(value: Any, kind: type, column: str) -> str:
    if column == "avoidable":
        if str(value) not in AVOIDABLE_VALUES:
            raise DataError(f"column avoidable: {value!r} is not one of {AVOIDABLE_VALUES}")
        return str(value)
    if kind is str:
        return str(value)
    if column in EMPTY_WHEN_NAN and isinstance(value, (float, np.floating)) and math.isnan(value):
        return ""
    if kind is bool:
        if isinstance(value, (bool, np.bool_)) or value in (0, 1):
            return "True" if bool(value) else "False"
        raise DataError(f"column {column}: {value!r} is not a boolean")
    if kind is int:
        if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
            return str(int(value))  # exact, even beyond 2**53 (64-bit seeds)
        number = float(value)
        if not number.is_integer():
            raise DataError(f"column {column}: {value!r} is not an integer")
        return str(int(number))
    return repr(float(value))  # shortest text that reads back to the same float; 'nan'


def write_metrics_csv(rows: Iterable[Mapping[str, Any]], path: str | Path) -> Path:
    """Write metrics rows as ``metrics.csv``, atomically.

    The file has a header row with exactly :data:`METRICS_COLUMNS`, then one
    line per row. Floats are written with the shortest text that reads back
    to the same float (``repr``), NaN as ``nan``; booleans as ``True`` /
    ``False``. The text goes to a temporary file in the target folder, is
    flushed to disk, then renamed over ``path`` (``os.replace``), so a reader
    sees the old file or the whole new one, never a part; on any error the
    temporary file is removed.

    Args:
        rows: Mappings holding at least every column (other keys are ignored).
        path: The CSV file; missing parent folders are created.

    Returns:
        ``path``.

    Raises:
        DataError: A row lacks a column or has a value of the wrong type (a ValueError).
    """
    path = Path(path)
    lines: list[list[str]] = [list(METRICS_COLUMNS)]
    for index, row in enumerate(rows):
        missing = [c for c in METRICS_COLUMNS if c not in row]
        if missing:
            raise DataError(f"metrics row {index} lacks {', '.join(missing)}")
        lines.append([_format_cell(row[c], METRICS_TYPES[c], c) for c in METRICS_COLUMNS])
    with atomic_open(path, "w", newline="", encoding="utf-8") as handle:
        csv.writer(handle, lineterminator="\n").writerows(lines)
    return path


def _parse_cell(text: str, kind: type, column: str = "") -> Any:
    """Parse one cell; DataError (a ValueError) with the reason when it does not parse."""
    if column == "avoidable":
        value = text.strip().lower()
        if value not in AVOIDABLE_VALUES:
            raise DataError(f"{text!r} is not one of true, false, unknown or empty")
        return value
    if kind is str:
        return text
    if column in EMPTY_WHEN_NAN and not text.strip():
        return math.nan
    stripped = text.strip()
    if kind is bool:
        lowered = stripped.lower()
        if lowered in _TRUE:
            return True
        if lowered in _FALSE:
            return False
        raise DataError(f"{text!r} is not a boolean (True/False)")
    if kind is int:
        try:
            return int(stripped)
        except ValueError:
            pass
        try:
            number = float(stripped)
        except ValueError:
            raise DataError(f"{text!r} is not an integer") from None
        if not number.is_integer():
            raise DataError(f"{text!r} is not an integer")
        return int(number)
    try:
        return float(stripped)
    except ValueError:
        raise DataError(f"{text!r} is not a number") from None


def read_metrics_csv(path: str | Path) -> list[dict[str, Any]]:
    """Read a ``metrics.csv`` written by :func:`write_metrics_csv`.

    The header must name exactly the :data:`METRICS_COLUMNS` (any order), each
    once; every cell is converted to its :data:`METRICS_TYPES` type (``nan``
    reads as NaN). Blank lines are skipped.

    Args:
        path: The CSV file.

    Returns:
        The rows, keys in :data:`METRICS_COLUMNS` order, in file order.

    Raises:
        InputFileError: The file is missing or unreadable, the header is wrong,
            a line has the wrong number of cells, or a cell does not parse;
            the message names the file, the 1-based line and column and the
            column name.
    """
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.reader(handle)
            try:
                header = next(reader)
            except StopIteration:
                raise InputFileError(path, "empty file: no header row") from None
            names = _header_names(path, header)
            rows: list[dict[str, Any]] = []
            for cells in reader:
                line = reader.line_num
                if not cells or all(not c.strip() for c in cells):
                    continue
                rows.append(_parse_row(path, names, cells, line))
    except OSError as error:
        raise InputFileError(path, f"cannot read: {error.strerror or error}") from error
    except UnicodeDecodeError as error:
        raise InputFileError(path, f"not UTF-8 text: {error.reason}") from error
    except csv.Error as error:
        raise InputFileError(path, f"malformed CSV: {error}") from error
    return rows


def _header_names(path: Path, header: list[str]) -> list[str]:
    """The column names of the header row; InputFileError unless they are the contract's."""
    names = [h.strip() for h in header]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    missing = [c for c in METRICS_COLUMNS if c not in names]
    unknown = [n for n in names if n not in METRICS_TYPES]
    problems = []
    if missing:
        problems.append(f"missing column(s) {', '.join(missing)}")
    if unknown:
        problems.append(f"unknown column(s) {', '.join(unknown)}")
    if duplicates:
        problems.append(f"duplicate column(s) {', '.join(duplicates)}")
    if problems:
        raise InputFileError(path, "not a metrics.csv header: " + "; ".join(problems), 1)
    return names


def _parse_row(path: Path, names: list[str], cells: list[str], line: int) -> dict[str, Any]:
    """One line's cells as a row in contract order; InputFileError naming line and column."""
    if len(cells) != len(names):
        raise InputFileError(path, f"expected {len(names)} cells, found {len(cells)}", line)
    values: dict[str, Any] = {}
    for column, (name, text) in enumerate(zip(names, cells, strict=True), start=1):
        try:
            values[name] = _parse_cell(text, METRICS_TYPES[name], name)
        except ValueError as error:
            raise InputFileError(path, f"column {name}: {error}", line, column) from None
    return {c: values[c] for c in METRICS_COLUMNS}
