"""The JSON file of an arm-motion model: its keys, reading it, and checking every field.

Format ``qp-psdapf/arm-motion-model``, version 1: ``alpha_m`` [m],
``beta_m_per_rad`` [m/rad], ``move_duration_s`` [s] (optional), ``form``,
``direction_source``, ``require_attention`` and ``calibration`` (the bin values, or
``null``). Every problem is an :class:`~qp_psdapf.core.exceptions.InputFileError`
naming the file and, where it can be found, the line of the offending key.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ...core.exceptions import InputFileError
from .calibration import ArmCalibration

FILE_FORMAT = "qp-psdapf/arm-motion-model"
FILE_VERSION = 1

#: The keys of the file, all the reader knows.
MODEL_KEYS = frozenset(
    {
        "format",
        "version",
        "alpha_m",
        "beta_m_per_rad",
        "move_duration_s",
        "form",
        "direction_source",
        "require_attention",
        "calibration",
    }
)

Fail = Callable[..., InputFileError]


def calibration_to_dict(calibration: ArmCalibration | None) -> dict[str, Any] | None:
    """The ``calibration`` entry of the file (``None`` for an uncalibrated model).

    Args:
        calibration: The bin values, or ``None``.

    Returns:
        JSON-ready bin centres [deg], displacements [m], people and turns.
    """
    if calibration is None:
        return None
    return {
        "bin_centers_deg": list(calibration.bin_centers_deg),
        "bin_displacement_m": list(calibration.bin_displacement),
        "people": calibration.people,
        "turns": calibration.turns,
    }


def read_model_json(path: Path) -> tuple[Any, str]:
    """The parsed JSON of a model file, and its text.

    Args:
        path: The file.

    Returns:
        ``(data, text)``.

    Raises:
        InputFileError: The file cannot be read, is not UTF-8, or is not JSON
            (with line and column).
    """
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputFileError(path, "no such file") from None
    except UnicodeDecodeError:
        raise InputFileError(path, "not UTF-8 text") from None
    except OSError as error:
        raise InputFileError(path, f"cannot read: {error.strerror or error}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise InputFileError(
            path, f"invalid JSON: {error.msg}", line=error.lineno, column=error.colno
        ) from None
    return data, text


def model_arguments(data: Any, path: Path, text: str) -> dict[str, Any]:
    """The keyword arguments of the model a file's data describes, every field checked.

    An absent ``move_duration_s`` is left out (the model's default applies).

    Args:
        data: The parsed JSON.
        path: The file, for the messages (``<dict>`` for in-memory data).
        text: The file's text, to find the line of a bad key (``""``: none).

    Returns:
        ``alpha``, ``beta``, ``move_duration``, ``form``, ``direction_source``,
        ``require_attention`` and ``calibration``.

    Raises:
        InputFileError: A wrong format or version, unknown, missing or mistyped keys.
    """

    def fail(reason: str, key: str | None = None) -> InputFileError:
        return InputFileError(path, reason, line=key_line(text, key) if key else None)

    if not isinstance(data, dict):
        raise fail(f"expected a JSON object, got {type(data).__name__}")
    if data.get("format") != FILE_FORMAT:
        raise fail(f"'format' must be {FILE_FORMAT!r}, got {data.get('format')!r}", "format")
    if data.get("version") != FILE_VERSION:
        raise fail(
            f"unsupported 'version' {data.get('version')!r} (this reader knows {FILE_VERSION})",
            "version",
        )
    unknown = sorted(set(data) - MODEL_KEYS)
    if unknown:
        raise fail(
            f"unknown key {unknown[0]!r} (known: {', '.join(sorted(MODEL_KEYS))})", unknown[0]
        )

    def number(key: str, required: bool = True) -> float | None:
        if key not in data:
            if required:
                raise fail(f"missing key {key!r}")
            return None
        value = data[key]
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise fail(f"{key!r} must be a finite number, got {value!r}", key)
        return float(value)

    require = data.get("require_attention", True)
    if not isinstance(require, bool):
        raise fail(
            f"'require_attention' must be true or false, got {require!r}", "require_attention"
        )
    arguments: dict[str, Any] = {
        "calibration": calibration_from(data.get("calibration"), fail),
        "alpha": number("alpha_m"),
        "beta": number("beta_m_per_rad"),
    }
    move_duration = number("move_duration_s", required=False)
    if move_duration is not None:
        arguments["move_duration"] = move_duration
    arguments |= {
        "form": data.get("form", "literal"),
        "direction_source": data.get("direction_source", "turn"),
        "require_attention": require,
    }
    return arguments


def key_line(text: str, key: str | None) -> int | None:
    """The 1-based line of the first ``"key"`` in ``text``, ``None`` when absent."""
    if not key or not text:
        return None
    needle = f'"{key}"'
    pos = text.find(needle)
    return text.count("\n", 0, pos) + 1 if pos >= 0 else None


def calibration_from(value: Any, fail: Fail) -> ArmCalibration | None:
    """The ``calibration`` entry of a file, checked.

    Args:
        value: The entry (an object or ``None``).
        fail: Makes the error to raise from a reason and the key to locate.

    Returns:
        The bin values, or ``None``.

    Raises:
        InputFileError: (made by ``fail``) a malformed entry.
    """
    if value is None:
        return None
    if not isinstance(value, dict):
        raise fail("'calibration' must be an object or null", "calibration")
    try:
        centers = tuple(float(c) for c in value["bin_centers_deg"])
        disp = tuple(None if v is None else float(v) for v in value["bin_displacement_m"])
        people = value["people"]
        turns = value.get("turns", 0)
    except (KeyError, TypeError, ValueError) as error:
        raise fail(f"malformed 'calibration': {error!r}", "calibration") from None
    if len(centers) != len(disp):
        raise fail(
            "'calibration': bin_centers_deg and bin_displacement_m differ in length", "calibration"
        )
    if not all(math.isfinite(c) for c in centers) or not all(
        v is None or math.isfinite(v) for v in disp
    ):
        raise fail("'calibration': non-finite bin values", "calibration")
    if isinstance(people, bool) or not isinstance(people, int) or people < 1:
        raise fail(
            f"'calibration': people must be a positive integer, got {people!r}", "calibration"
        )
    if isinstance(turns, bool) or not isinstance(turns, int) or turns < 0:
        raise fail(
            f"'calibration': turns must be a non-negative integer, got {turns!r}", "calibration"
        )
    return ArmCalibration(centers, disp, people, turns)
