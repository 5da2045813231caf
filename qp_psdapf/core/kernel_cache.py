"""numba's on-disk kernel cache, cleared when any compiled module's source changes.

numba (``cache=True``) keys a kernel's cache on its own file only: a kernel that
calls a function from another file keeps that function's old code, inlined, after
the other file changes (a ``git checkout`` or an edit in a working copy), and goes
on computing with it. Safety rows computed with stale geometry are unknown, so
dangerous: at import, when the sources of the package's compiled modules (the files
that use numba, and those whose functions are numba-compiled elsewhere) differ from
those the cache was written for, every cached kernel of the package is deleted and
compiled afresh on first use: in each source folder's ``__pycache__``, and in the
folders numba uses instead when told to (``NUMBA_CACHE_DIR``) or when the package
cannot be written to (the user-wide cache, ``$XDG_CACHE_HOME/numba`` or
``~/.cache/numba``), named as numba names them.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

#: The fingerprint of the sources the package's kernel cache was written for.
STAMP = "numba-kernels.stamp"
#: What marks a compiled module's source: numba imported, or functions of a module
#: without numba compiled elsewhere (its docstring says "numba-compiled").
_MARKS = (b"import numba", b"numba-compiled")


def kernel_sources_digest(package: Path) -> str:
    """A digest of every compiled module's path and content under ``package``."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        data = path.read_bytes()
        if any(mark in data for mark in _MARKS):
            digest.update(str(path.relative_to(package)).encode())
            digest.update(hashlib.sha256(data).digest())
    return digest.hexdigest()


def clear_stale_kernels(package: Path) -> bool:
    """Delete ``package``'s cached kernels if its compiled modules changed since.

    Never raises. A package directory that cannot be read or written is left alone,
    and so are its caches elsewhere: an installed, read-only package does not change
    file by file (an upgrade rewrites every file, and numba then drops every kernel),
    and without a stamp its caches would be deleted at every import.

    Returns:
        Whether cached kernels were deleted.
    """
    try:
        digest = kernel_sources_digest(package)
        stamp = package / "__pycache__" / STAMP
        previous = stamp.read_text() if stamp.is_file() else None
        if previous == digest:
            return False
        stamp.parent.mkdir(exist_ok=True)
        if not os.access(stamp.parent, os.W_OK):
            return False
        # No stamp: caches of unknown provenance, as stale as changed sources.
        cleared = False
        for folder in (package, *external_cache_folders(package)):
            for cached in (*folder.rglob("*.nbi"), *folder.rglob("*.nbc")):
                cached.unlink(missing_ok=True)
                cleared = True
        stamp.write_text(digest)
        return cleared
    except OSError:
        return False


def external_cache_folders(package: Path) -> list[Path]:
    """The folders outside ``package`` where numba may cache its modules' kernels.

    numba keeps the kernels of the modules of one source folder ``d`` in
    ``<root>/<name of d>_<sha1 of d's absolute path>`` under ``NUMBA_CACHE_DIR`` when
    it is set, and under the user-wide cache when the package cannot be written to
    (the same names as numba's ``get_suitable_cache_subpath``; tested against it).
    Each such folder holds only the kernels of that source folder.
    """
    roots = []
    if os.environ.get("NUMBA_CACHE_DIR"):
        roots.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    user = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    roots.append(Path(user) / "numba")
    folders = []
    sources = sorted({path.parent for path in package.rglob("*.py")})
    for root in roots:
        for source in sources:
            absolute = os.path.abspath(source)
            name = f"{os.path.split(absolute)[-1]}_{hashlib.sha1(absolute.encode()).hexdigest()}"
            if (root / name).is_dir():
                folders.append(root / name)
    return folders


__all__ = ["STAMP", "clear_stale_kernels", "external_cache_folders", "kernel_sources_digest"]
