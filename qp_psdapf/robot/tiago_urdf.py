"""Where TIAGo's URDF is (among the files ``example-robot-data`` installs), and reading it.

The URDF's licence (CC BY-NC-ND 3.0) forbids redistributing derivatives, so the
repository holds no copy: it is found at run time with
``importlib.metadata.files``, not by a hard-coded path, and read once a process.
"""

from __future__ import annotations

import functools
import os
from importlib import metadata
from pathlib import Path

from ..core.exceptions import RobotDataNotFound
from .options import TiagoOptions
from .urdf import Urdf, read_urdf

#: Environment variable that points at a TIAGo URDF to use instead of the installed one.
URDF_ENV = "QP_PSDAPF_TIAGO_URDF"

_DISTRIBUTION = "example-robot-data"
_URDF_SUFFIX = "robots/tiago_description/robots/{variant}.urdf"


def find_tiago_urdf(variant: str = "tiago_no_hand", distribution: str = _DISTRIBUTION) -> Path:
    """Locate a TIAGo URDF among the installed files of ``example-robot-data``.

    The ``QP_PSDAPF_TIAGO_URDF`` environment variable, when set, wins.

    Args:
        variant: URDF name without extension (``tiago_no_hand``, ``tiago``, …).
        distribution: The Python distribution that ships the URDF.

    Returns:
        The URDF path.

    Raises:
        RobotDataNotFound: The distribution is not installed, or does not ship the
            variant (the message lists the variants it has).
    """
    override = os.environ.get(URDF_ENV)
    if override:
        path = Path(override)
        if not path.is_file():
            raise RobotDataNotFound(f"{URDF_ENV}={override!r}: no such file")
        return path
    try:
        files = metadata.files(distribution)
    except metadata.PackageNotFoundError as error:
        raise RobotDataNotFound(
            f"the {distribution!r} package is not installed; TIAGo's URDF comes from it. "
            f"Install it with: pip install {distribution}"
        ) from error
    if files is None:
        raise RobotDataNotFound(
            f"{distribution!r} is installed but lists no files (RECORD missing)"
        )
    suffix = _URDF_SUFFIX.format(variant=variant)
    variants = []
    for entry in files:
        posix = entry.as_posix()
        if posix.endswith(suffix):
            path = Path(str(entry.locate()))
            if path.is_file():
                return path
            raise RobotDataNotFound(
                f"{distribution!r} lists {posix} but the file is missing: {path}"
            )
        if "/tiago_description/robots/" in posix and posix.endswith(".urdf"):
            variants.append(posix.rsplit("/", 1)[-1][: -len(".urdf")])
    raise RobotDataNotFound(
        f"{distribution!r} does not ship the TIAGo URDF {variant!r}"
        + (f"; it has: {', '.join(sorted(variants))}" if variants else "")
    )


def tiago_urdf_path(options: TiagoOptions) -> Path:
    """The URDF that ``options`` asks for: its ``urdf_path``, else the installed variant.

    Args:
        options: Build options (``urdf_path``, ``variant``).

    Returns:
        The URDF path.

    Raises:
        RobotDataNotFound: No ``urdf_path`` given and the variant is not installed.
    """
    return options.urdf_path or find_tiago_urdf(options.variant)


def tiago_urdf(options: TiagoOptions) -> Urdf:
    """:func:`read_urdf` of :func:`tiago_urdf_path`, read once a process for each path.

    Raises:
        RobotDataNotFound: As :func:`tiago_urdf_path`.
        RobotModelError: The file cannot be read as a URDF.
    """
    return _read_urdf_cached(str(tiago_urdf_path(options)))


@functools.lru_cache(maxsize=8)
def _read_urdf_cached(path: str) -> Urdf:
    return read_urdf(path)


__all__ = ["URDF_ENV", "find_tiago_urdf", "tiago_urdf", "tiago_urdf_path"]
