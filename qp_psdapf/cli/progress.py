"""A progress bar for long runs: tqdm when installed, a silent stand-in otherwise."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class _Silent:
    def update(self, n: int = 1) -> None:
        del n

    def set_postfix_str(self, text: str) -> None:
        del text


@contextmanager
def progress_bar(total: int, description: str, disable: bool = False) -> Iterator[Any]:
    """A ``tqdm`` bar on stderr (or a no-op object when tqdm is missing or ``disable``)."""
    if disable:
        yield _Silent()
        return
    try:
        from tqdm import tqdm
    except ImportError:
        yield _Silent()
        return
    with tqdm(
        total=total, desc=description, file=sys.stderr, leave=False, dynamic_ncols=True
    ) as bar:
        yield bar
