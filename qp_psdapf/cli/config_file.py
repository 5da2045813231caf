"""A run's TOML file (``--config run.toml``): read, checked and turned into the configuration.

:func:`load_run_file` reads the file into a :class:`RunFile`: the controller's
:class:`ControllerConfig`, the simulation's :class:`SimConfig` (``[perception]``
and ``[simulation]``), the :class:`ScenarioOptions` (``[scenario]`` and
``[person]``) and the run's own ``seed``, ``methods``, ``oracle`` and scenario
``name``. Every key is checked (:mod:`qp_psdapf.cli.config_schema` says which keys
there are): an unknown one, a value of the wrong type, or one its dataclass refuses
is a :class:`ConfigFileError` naming the file, the line, the table and the key.
Relative paths (``face_csv``, ``hand_data``) are relative to the file's folder.
"""

from __future__ import annotations

import difflib
import re
import sys
import types
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

from ..analysis.methods import parse_methods
from ..core.exceptions import ConfigError, InputFileError, QpPsdapfError
from ..qp import ControllerConfig
from ..sim.config import SimConfig
from ..sim.scenarios import ScenarioOptions
from .config_schema import (
    OWNERS,
    Entry,
    dataclass_at,
    dataclass_of,
    file_keys,
    optional_table,
    table_entries,
    table_owner,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["ConfigFileError", "RunFile", "load_run_file", "parse_run_file"]


class ConfigFileError(InputFileError, ConfigError):
    """A run's TOML file is malformed or holds a value that is refused.

    Both an :class:`InputFileError` (``file:line: message``) and a :class:`ConfigError`.
    """


@dataclass(frozen=True)
class RunFile:
    """What a run's TOML file says, the defaults for everything it leaves out.

    Attributes:
        controller: The QP controller's parameters (``[controller]`` and its sub-tables).
        sim: The simulation (``[perception]`` and ``[simulation]``).
        options: The scenario options (``[scenario]`` and ``[person]``).
        scenario: The scenario's name (``[scenario] name``), ``None`` when not given.
        seed: The random seed (montecarlo: the first episode's) [-].
        methods: The methods to run, ``None``: the command's default.
        oracle: Run the evasion oracle on episodes below ``d_min``.
        path: The file read (``None`` for the defaults); not part of the comparison.
    """

    controller: ControllerConfig = field(default_factory=ControllerConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    options: ScenarioOptions = field(default_factory=ScenarioOptions)
    scenario: str | None = None
    seed: int = 0
    methods: tuple[str, ...] | None = None
    oracle: bool = True
    path: Path | None = field(default=None, compare=False)


@dataclass(frozen=True)
class _Source:
    """The text being read, for error messages and relative paths."""

    path: Path
    text: str

    def error(self, table: str, key: str | None, reason: str) -> ConfigFileError:
        where = f"[{table}]" if table else "top level"
        name = f"{where} {key}" if key else where
        return ConfigFileError(self.path, f"{name}: {reason}", _line_of(self.text, table, key))


def load_run_file(path: str | Path) -> RunFile:
    """Read and check a run's TOML file.

    Args:
        path: The file.

    Returns:
        The configuration it gives, the defaults elsewhere.

    Raises:
        InputFileError: The file cannot be read.
        ConfigFileError: Bad TOML (with its line), an unknown key, a wrong type or a
            refused value (naming the key).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputFileError(path, "no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputFileError(path, f"cannot read it ({error})") from None
    return parse_run_file(text, path)


def parse_run_file(text: str, path: str | Path = "<config>") -> RunFile:
    """:func:`load_run_file` on text already read (``path`` names it in messages)."""
    source = _Source(Path(path), text)
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        match = re.search(r"\s*\(at line (\d+), column (\d+)\)$", message)
        if match is None:
            raise ConfigFileError(source.path, f"not valid TOML: {message}") from None
        reason = f"not valid TOML: {message[: match.start()]}"
        line, column = int(match.group(1)), int(match.group(2))
        raise ConfigFileError(source.path, reason, line, column) from None
    values = _read_tables(document, source)
    _check_run(values.get(("", ()), {}), source)
    built = {owner: _build(owner, (), values, source) for owner in OWNERS}
    run = values.get(("", ()), {})
    name = values.get(("scenario", ()), {}).get("name")
    return RunFile(
        controller=built["controller"],
        sim=built["sim"],
        options=built["options"],
        scenario=name,
        seed=run.get("seed", 0),
        methods=run.get("methods"),
        oracle=run.get("oracle", True),
        path=source.path,
    )


def _check_run(run: Mapping[str, Any], source: _Source) -> None:
    """The run's own keys: a seed >= 0, known methods."""
    if run.get("seed", 0) < 0:
        raise source.error("", "seed", f"must be >= 0 (a numpy seed), got {run['seed']}")
    if run.get("methods") is not None:
        try:
            parse_methods(run["methods"])
        except ConfigError as error:
            raise source.error("", "methods", str(error)) from None


_Values = dict[tuple[str, tuple[str, ...]], dict[str, Any]]
"""Converted values by (owner, path): ``("controller", ("separation",))`` -> fields."""


def _read_tables(document: Mapping[str, Any], source: _Source) -> _Values:
    """Every key of the document checked and converted, grouped by the dataclass it sets."""
    tables = table_entries()
    values: _Values = {}
    pending: list[tuple[str, Mapping[str, Any]]] = [("", document)]
    while pending:
        table, content = pending.pop(0)
        known = {e.name: e for e in tables[table]}
        subtables = {t.rpartition(".")[2]: t for t in tables if t and t.rpartition(".")[0] == table}
        for key, value in content.items():
            if key in subtables:
                child = subtables[key]
                if isinstance(value, dict):
                    pending.append((child, value))
                elif value is False and optional_table(child):
                    owner, path = table_owner(child)
                    values.setdefault((owner, path[:-1]), {})[key] = None
                else:
                    hint = " or false (none)" if optional_table(child) else ""
                    reason = f"must be a table ([{child}]){hint}, got {_kind(value)}"
                    if child == "scenario":
                        reason += '; the scenario is named in it: [scenario] name = "..."'
                    raise source.error(table, key, reason)
            elif key in known:
                entry = known[key]
                group = values.setdefault((entry.owner or table, entry.path), {})
                group[key] = _convert(value, entry, source)
            else:
                raise source.error(table, key, _unknown(key, [*known, *subtables]))
    return values


def _unknown(key: str, valid: Iterable[str]) -> str:
    valid = list(valid)
    close = difflib.get_close_matches(key, valid, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"unknown key{hint} (valid keys: {', '.join(valid)})"


def _build(owner: str, path: tuple[str, ...], values: _Values, source: _Source) -> Any:
    """The dataclass at ``path`` of ``owner`` from the values; the defaults where none."""
    cls = dataclass_at(owner, path)
    fields = dict(values.get((owner, path), {}))
    hints = get_type_hints(cls)
    for name in file_keys(cls):
        child = (*path, name)
        named = any(o == owner and p[: len(child)] == child for o, p in values)
        if name not in fields and named and dataclass_of(hints[name]) is not None:
            fields[name] = _build(owner, child, values, source)
    return _construct(cls, fields, owner, path, source)


def _construct(
    cls: type, fields: dict[str, Any], owner: str, path: tuple[str, ...], source: _Source
) -> Any:
    """``cls(**fields)``; a refusal names the key to blame.

    The key to blame is the one without which the others are accepted; when there
    is none (values refused together), the refusal names the table.
    """
    try:
        return cls(**fields)
    except QpPsdapfError as error:
        reason = str(error)
    tables = {
        e.name: e.table
        for found in table_entries().values()
        for e in found
        if e.owner == owner and e.path == path
    }
    for key in fields:
        if _accepted(cls, {k: v for k, v in fields.items() if k != key}):
            raise source.error(tables.get(key, ""), key, reason)
    given = sorted({tables.get(key, "") for key in fields})
    raise source.error(given[0] if given else "", None, reason)


def _accepted(cls: type, fields: Mapping[str, Any]) -> bool:
    try:
        cls(**fields)
    except QpPsdapfError:
        return False
    return True


def _kind(value: object) -> str:
    """How TOML calls a value's type, for messages."""
    kinds: tuple[tuple[type, str], ...] = (
        (bool, "a boolean"),
        (int, "an integer"),
        (float, "a number"),
        (str, "a string"),
        (list, "an array"),
        (dict, "a table"),
    )
    for kind, name in kinds:
        if isinstance(value, kind):
            return f"{name} ({value!r})" if kind not in (list, dict) else name
    return type(value).__name__


def _convert(value: object, entry: Entry, source: _Source) -> Any:
    try:
        return _as(value, entry.hint, source.path.parent)
    except ConfigError as error:
        raise source.error(entry.table, entry.name, str(error)) from None


def _as(value: object, hint: Any, base: Path) -> Any:
    """``value`` as the type ``hint`` (ConfigError when it is not one)."""
    origin, args = get_origin(hint), get_args(hint)
    if origin in (Union, types.UnionType):
        options = [a for a in args if a is not type(None)]
        for option in sorted(options, key=lambda a: a is not bool and a is not type(value)):
            try:
                return _as(value, option, base)
            except ConfigError:
                continue
        raise ConfigError(f"must be {' or '.join(_name(a) for a in options)}, got {_kind(value)}")
    if origin is Literal:
        if value in args:
            return value
        close = difflib.get_close_matches(str(value), [str(a) for a in args], n=1)
        hint_text = f"; did you mean {close[0]!r}?" if close else ""
        choices = ", ".join(repr(a) for a in args)
        raise ConfigError(f"must be one of {choices}, got {value!r}{hint_text}")
    if origin is tuple:
        if not isinstance(value, list):
            raise ConfigError(f"must be an array, got {_kind(value)}")
        items = args[:1] * len(value) if len(args) == 2 and args[1] is Ellipsis else args
        if len(items) != len(value):
            raise ConfigError(f"must be an array of {len(items)}, got {len(value)} items")
        return tuple(_as(v, a, base) for v, a in zip(value, items, strict=True))
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"must be a table, got {_kind(value)}")
        return {str(k): _as(v, args[1], base) for k, v in value.items()}
    return _scalar(value, hint, base)


def _scalar(value: object, hint: Any, base: Path) -> Any:
    if hint is bool and isinstance(value, bool):
        return value
    if hint is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if hint is float and isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if hint is str and isinstance(value, str):
        return value
    if hint is Path and isinstance(value, str):
        return Path(value) if Path(value).is_absolute() else base / value
    raise ConfigError(f"must be {_name(hint)}, got {_kind(value)}")


def _name(hint: Any) -> str:
    names = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
    return names.get(hint, "a path (a string)" if hint is Path else str(hint))


def _line_of(text: str, table: str, key: str | None) -> int | None:
    """The 1-based line of ``key`` in ``[table]`` (of the table's header without a key)."""
    current = ""
    header_line = None
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        header = re.match(r"^\[\s*([\w.\s]+?)\s*\]", stripped)
        if header:
            current = re.sub(r"\s+", "", header.group(1))
            if current == table:
                header_line = number
            if key and current == (f"{table}.{key}" if table else key):
                return number  # the key is a table
            continue
        if current == table and key and re.match(rf"^{re.escape(key)}\s*=", stripped):
            return number
    return header_line
