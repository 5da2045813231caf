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
from ..core.exceptions import InputFileError
from ..qp import ControllerConfig
from ..safety.oracle import OracleVerdict
from ..sim.config import SimConfig

__all__ = ["clear_previous_run", "copy_config_file", "provenance", "verdict_record", "write_json"]

#: Where a run keeps a copy of the ``--config`` file it was given, in its output folder.
CONFIG_COPY = "config.toml"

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


def provenance(
    config: ControllerConfig | None,
    sim: SimConfig | None = None,
    config_file: str | Path | None = None,
) -> dict[str, Any]:
    """What produced a run: the package version and commit, the libraries, the configuration.

    Args:
        config: The controller's parameters of the run (``None``: the defaults).
        sim: The simulation's settings, perception included (``None``: the defaults).
        config_file: The ``--config`` TOML file the run was given, if any.

    Returns:
        ``qp_psdapf`` (version), ``commit`` (the source checkout's ``HEAD``, with
        ``+dirty`` when it has uncommitted changes; ``None`` outside a git checkout),
        ``python``, ``packages`` (name: version, ``None`` when not installed),
        ``config`` (every :class:`ControllerConfig` field), ``sim`` (every
        :class:`SimConfig` field) and ``config_file`` (its absolute path, or ``None``).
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
        "sim": dataclasses.asdict(sim or SimConfig()),
        "config_file": None if config_file is None else str(Path(config_file).resolve()),
    }


def copy_config_file(out: Path, config_file: str | Path | None) -> Path | None:
    """Keep a copy of the run's ``--config`` file in its output folder, as ``config.toml``.

    Without one, the copy an earlier run of ours left there (``out/run.json`` exists)
    is removed, so the folder never shows a configuration it was not run with. Call
    it before :func:`clear_previous_run`.

    Args:
        out: The output folder (created).
        config_file: The TOML file the run was given, or ``None``.

    Returns:
        The copy, or ``None`` without a file.

    Raises:
        InputFileError: The file cannot be read.
    """
    target = out / CONFIG_COPY
    if config_file is None:
        if (out / "run.json").is_file() and target.is_file():
            target.unlink()
        return None
    source = Path(config_file)
    if target.exists() and target.resolve() == source.resolve():
        return target  # the run was given the copy of an earlier one: it stays
    try:
        text = source.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputFileError(source, f"cannot read it ({error})") from None
    out.mkdir(parents=True, exist_ok=True)
    return write_text(target, text)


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
