"""Atomic file writes: a reader sees the old file or the whole new one, never a part.

The content goes to a temporary file in the target's folder (created with the
usual umask permissions, unlike ``tempfile.mkstemp``'s 0600), is flushed to disk,
then renamed over the target with ``os.replace``; on any error the temporary file
is removed and the target is left as it was.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from .exceptions import ConfigError


@contextmanager
def atomic_open(path: str | Path, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary file that replaces ``path`` when the ``with`` block ends.

    Args:
        path: The file to write; missing parent folders are created.
        mode: ``"w"`` (text) or ``"wb"`` (binary).
        kwargs: Passed to :func:`open` (``encoding``, ``newline``).

    Yields:
        The open temporary file.
    """
    if mode not in ("w", "wb"):
        raise ConfigError(f"atomic_open mode must be 'w' or 'wb', got {mode!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        with open(tmp, mode.replace("w", "x"), **kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns ``path``."""
    with atomic_open(path, "w", encoding="utf-8") as handle:
        handle.write(text)
    return Path(path)
