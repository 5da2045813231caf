"""numba's on-disk kernel cache, cleared when any compiled module's source changes.

numba (``cache=True``) keys a kernel's cache on its own file only: a kernel that
calls a function from another file keeps that function's old code, inlined, after
the other file changes (a ``git checkout`` or an edit in a working copy), and goes
on computing with it. Safety rows computed with stale geometry are unknown, so
dangerous: at import, when the sources of the package's compiled modules (the files
that use numba) differ from those the cache was written for, every cached kernel of
the package is deleted and compiled afresh on first use.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

#: The fingerprint of the sources the package's kernel cache was written for.
STAMP = "numba-kernels.stamp"
#: What marks a compiled module's source.
_MARK = b"import numba"


def kernel_sources_digest(package: Path) -> str:
    """A digest of every compiled module's path and content under ``package``."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        data = path.read_bytes()
        if _MARK in data:
            digest.update(str(path.relative_to(package)).encode())
            digest.update(hashlib.sha256(data).digest())
    return digest.hexdigest()


def clear_stale_kernels(package: Path) -> bool:
    """Delete ``package``'s cached kernels if its compiled modules changed since.

    Never raises: a package directory that cannot be read or written is left alone
    (numba then caches elsewhere, or not at all).

    Returns:
        Whether cached kernels were deleted.
    """
    try:
        digest = kernel_sources_digest(package)
        stamp = package / "__pycache__" / STAMP
        previous = stamp.read_text() if stamp.is_file() else None
        if previous == digest:
            return False
        # No stamp: caches of unknown provenance, as stale as changed sources.
        cleared = False
        for cached in (*package.rglob("*.nbi"), *package.rglob("*.nbc")):
            cached.unlink(missing_ok=True)
            cleared = True
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
        return cleared
    except OSError:
        return False


__all__ = ["STAMP", "clear_stale_kernels", "kernel_sources_digest"]
