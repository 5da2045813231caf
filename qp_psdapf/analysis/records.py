"""The JSON records a run writes beside ``metrics.csv``: ``run.json`` and ``summary.json``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..core.atomic import write_text
from ..safety.oracle import OracleVerdict

__all__ = ["verdict_record", "write_json"]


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
