"""The JSON records a run writes beside ``metrics.csv``: ``run.json`` and ``summary.json``."""

from __future__ import annotations

import dataclasses
import json
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

from .. import __version__
from ..core.atomic import write_text
from ..qp import ControllerConfig
from ..safety.oracle import OracleVerdict

__all__ = ["clear_previous_run", "provenance", "verdict_record", "write_json"]

#: The packages behind the numbers, whose versions ``run.json`` records.
PACKAGES = ("mujoco", "mink", "numpy", "osqp", "qpsolvers", "daqp", "numba", "pin", "scipy")


def write_json(path: Path, value: Any) -> None:
    """Write ``value`` as indented JSON (anything else as its ``str``), atomically.

    Args:
        path: The JSON file; missing parent folders are created.
        value: JSON-friendly values; any other object is written as its ``str``.
    """
    write_text(path, json.dumps(value, indent=2, default=str) + "\n")


def verdict_record(verdict: OracleVerdict) -> dict[str, Any]:
    """The oracle's verdict as JSON-friendly values (for ``run.json``).

    Args:
        verdict: The evasion oracle's verdict on one episode.

    Returns:
        ``avoidable``, ``escape``, ``fire_time`` [s], ``events`` and ``reason``.
    """
    return {
        "avoidable": verdict.avoidable,
        "escape": verdict.escape,
        "fire_time": verdict.fire_time,
        "events": verdict.events,
        "reason": verdict.reason,
    }


def provenance(config: ControllerConfig | None) -> dict[str, Any]:
    """What produced a run: the package version and commit, the libraries, the configuration.

    Args:
        config: The controller's parameters of the run (``None``: the defaults).

    Returns:
        ``qp_psdapf`` (version), ``commit`` (the source checkout's ``HEAD``, with
        ``+dirty`` when it has uncommitted changes; ``None`` outside a git checkout),
        ``python``, ``packages`` (name: version, ``None`` when not installed) and
        ``config`` (every :class:`ControllerConfig` field).
    """
    packages: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            packages[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            packages[name] = None
    return {
        "qp_psdapf": __version__,
        "commit": _commit(),
        "python": platform.python_version(),
        "packages": packages,
        "config": dataclasses.asdict(config or ControllerConfig()),
    }


def _commit() -> str | None:
    """``HEAD`` of the checkout holding this package (``+dirty`` if changed), or ``None``."""
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
        if head.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            check=False,
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def clear_previous_run(out: Path, files: tuple[str, ...], patterns: tuple[str, ...]) -> int:
    """Remove what an earlier run of ours left in ``out``, so the new one stands alone.

    Only when ``out/run.json`` says the folder holds a run (a folder of anything
    else is left alone): the named ``files`` and the files matching ``patterns``
    (globs relative to ``out``).

    Returns:
        How many files were removed.
    """
    if not (out / "run.json").is_file():
        return 0
    removed = 0
    for path in [out / name for name in files] + [p for g in patterns for p in out.glob(g)]:
        if path.is_file():
            path.unlink()
            removed += 1
    return removed
