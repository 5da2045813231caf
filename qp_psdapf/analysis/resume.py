"""Carrying on an interrupted Monte Carlo run (``qp-psdapf montecarlo --resume``).

A run records what it is in ``run.json`` before its first episode and streams its
finished rows into ``metrics.csv``. :func:`resumed_rows` checks that the folder's
run is the one asked for again (:data:`RESUME_KEYS`: the same scenario, first seed,
methods, options, perception, simulation settings, oracle and controller
configuration; the number of episodes and the backend may differ) and returns the
rows it may keep, so that only the missing ``(seed, method)`` episodes run and the
run ends with the rows a whole run gives.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ..core.atomic import write_text
from ..core.exceptions import ConfigError, InputFileError
from .metrics_csv import read_metrics_csv

__all__ = ["RESUME_KEYS", "read_finished_rows", "resumed_rows", "run_differences"]

#: The ``run.json`` entries a resumed run must share with the run it carries on.
RESUME_KEYS = (
    "scenario",
    "first_seed",
    "methods",
    "options",
    "perception",
    "sim",
    "oracle",
    "config",
)

#: How many differences a refusal lists.
SHOWN_DIFFERENCES = 6

_MISSING = object()


def resumed_rows(
    out: Path, record: Mapping[str, Any], keys: Iterable[tuple[int, str]]
) -> list[dict[str, Any]]:
    """The rows of the run in ``out`` that the run ``record`` describes may keep.

    Args:
        out: The run's folder.
        record: The new run's ``run.json`` record.
        keys: The run's ``(seed, method)`` episodes; rows of others are dropped.

    Returns:
        The finished rows, each ``(seed, method)`` once (the first); none when
        ``out`` holds no run (nothing to resume: the run starts afresh).

    Raises:
        ConfigError: ``out/run.json`` records a different run (the message names
            every entry that differs), or cannot be read.
        InputFileError: ``out/metrics.csv`` is malformed beyond a partial last line.
    """
    path = out / "run.json"
    if not path.is_file():
        return []
    try:
        recorded = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ConfigError(f"--resume: cannot read {path}: {error}") from error
    differences = run_differences(recorded, record)
    if differences:
        shown = "; ".join(differences[:SHOWN_DIFFERENCES])
        more = len(differences) - SHOWN_DIFFERENCES
        raise ConfigError(
            f"--resume: {out} holds a different run: {shown}"
            + (f"; and {more} more" if more > 0 else "")
            + " (run it into another --out, or drop --resume to start afresh)"
        )
    wanted = set(keys)
    kept: dict[tuple[int, str], dict[str, Any]] = {}
    for row in read_finished_rows(out / "metrics.csv"):
        key = (int(row["seed"]), str(row["method"]))
        if key in wanted and key not in kept:
            kept[key] = row
    return list(kept.values())


def run_differences(recorded: Mapping[str, Any], record: Mapping[str, Any]) -> list[str]:
    """What differs between a recorded run and a new one, over :data:`RESUME_KEYS`.

    Args:
        recorded: The ``run.json`` of the earlier run, as read.
        record: The new run's record (compared as JSON, so tuples equal lists).

    Returns:
        One ``"name (recorded X, now Y)"`` per differing entry, nested entries
        dotted (``config.psych``); empty when the runs are the same.
    """
    now = json.loads(json.dumps(dict(record), default=str))
    found: list[str] = []
    for key in RESUME_KEYS:
        found += _differences(recorded.get(key, _MISSING), now.get(key, _MISSING), key)
    return found


def _differences(recorded: Any, now: Any, where: str) -> list[str]:
    if isinstance(recorded, dict) and isinstance(now, dict):
        found: list[str] = []
        for key in sorted(set(recorded) | set(now)):
            found += _differences(
                recorded.get(key, _MISSING), now.get(key, _MISSING), f"{where}.{key}"
            )
        return found
    if _text(recorded) == _text(now):
        return []
    return [f"{where} (recorded {_text(recorded)}, now {_text(now)})"]


def _text(value: Any) -> str:
    if value is _MISSING:
        return "nothing"
    return json.dumps(value, sort_keys=True, default=str)


def read_finished_rows(path: Path) -> list[dict[str, Any]]:
    """The rows of a ``metrics.csv`` a run was writing, without a partial last line.

    The run writes the file atomically, so it is whole; but a line cut short (a
    file copied or written by something else when it was killed) is dropped, the
    file rewritten without it, rather than refused.

    Args:
        path: The ``metrics.csv``; missing: no rows.

    Returns:
        Its complete rows, in file order.

    Raises:
        InputFileError: The file is malformed elsewhere than its last line.
    """
    if not path.is_file():
        return []
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputFileError(path, f"cannot read: {error}") from error
    if not text.strip():
        return []
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]  # the partial last line goes
        if not text:
            return []  # not even the header was finished
        write_text(path, text)
    return read_metrics_csv(path)
