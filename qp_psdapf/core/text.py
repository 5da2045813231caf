"""Reading outside text files: the whole file, and one CSV cell as a number.

Shared by the readers of outside files (OpenFace CSVs, hand recordings): a missing
file, a folder, an unreadable file, binary data or text that is not UTF-8 each give
an :class:`~qp_psdapf.core.exceptions.InputFileError`, never a traceback from deep
inside; every reader parses its cells with :func:`parse_cell`.
"""

from __future__ import annotations

import math
from pathlib import Path

from .exceptions import DataError, InputFileError

#: Spellings of "not a number" (lower case) that C, MSVC and pandas write.
NAN_SPELLINGS = frozenset(
    {"nan", "-nan", "+nan", "nan(ind)", "-nan(ind)", "1.#qnan", "-1.#qnan", "1.#ind", "-1.#ind"}
)
#: Spellings of infinity (lower case).
INF_SPELLINGS = frozenset(
    {"inf", "-inf", "+inf", "1.#inf", "-1.#inf", "infinity", "-infinity", "+infinity"}
)


def parse_cell(cell: str) -> float:
    """One CSV cell as a float.

    An empty cell and every spelling in :data:`NAN_SPELLINGS` give ``nan``, those in
    :data:`INF_SPELLINGS` ``±inf``; anything else must be a plain ASCII decimal number
    (no ``_`` digit separators, no trailing letters).

    Raises:
        DataError: The cell is not a number (a ``ValueError``; the caller names the
            file and line).
    """
    s = cell.strip()
    if not s:
        return math.nan
    low = s.lower()
    if low in NAN_SPELLINGS:
        return math.nan
    if low in INF_SPELLINGS:
        return -math.inf if low.startswith("-") else math.inf
    if not s.isascii() or "_" in s or not (s[-1].isdigit() or s[-1] == "."):
        raise DataError(s)
    return float(s)


def is_number(text: str) -> bool:
    """Whether ``text`` is a non-empty cell :func:`parse_cell` reads."""
    if not text.strip():
        return False
    try:
        parse_cell(text)
    except ValueError:
        return False
    return True


def read_text(path: Path, what: str) -> str:
    """The UTF-8 text of ``path`` (a leading BOM dropped).

    Args:
        path: The file.
        what: What the file should be, for the messages (``"an OpenFace CSV file"``).

    Raises:
        InputFileError: The file cannot be read, holds a NUL byte, or is not UTF-8
            (with the line of the first bad byte).
    """
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputFileError(path, "no such file") from None
    except IsADirectoryError:
        raise InputFileError(path, f"is a directory, not {what}") from None
    except OSError as error:
        raise InputFileError(path, f"cannot read: {error.strerror or error}") from None
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise InputFileError(path, f"binary data (NUL byte): not {what}", line=line)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        bad = data[error.start : error.start + 1].hex()
        raise InputFileError(path, f"not UTF-8 text (byte 0x{bad})", line=line) from None


__all__ = ["INF_SPELLINGS", "NAN_SPELLINGS", "is_number", "parse_cell", "read_text"]
