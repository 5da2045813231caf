"""A run's configuration written out: as a ready TOML file, or as Markdown tables of the keys.

:func:`render_toml` writes every key of :mod:`~qp_psdapf.cli.config_schema` with
its value, unit and one-line description, so that reading the text back
(:func:`~qp_psdapf.cli.config_file.parse_run_file`) gives the same
:class:`~qp_psdapf.cli.config_file.RunFile`. :func:`render_markdown` is the same
listing as the tables of ``docs/configuration.md``.
"""

from __future__ import annotations

import json
import math
import re
import textwrap
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Literal, get_args, get_origin

from .. import __version__
from .config_file import RunFile
from .config_schema import EXAMPLES, Entry, optional_table, table_entries, table_title

__all__ = ["render_markdown", "render_toml", "toml_value"]

#: The width of the comments [characters].
WIDTH = 99

HEADER = """\
# A qp-psdapf run configuration{what} (qp-psdapf {version}).
#   qp-psdapf compare --config run.toml [flags]      (or: qp-psdapf montecarlo --config ...)
# Flags given on the command line win over this file; a key left out keeps its default.
# Units are in brackets; a commented-out key is unset by default (an example value is shown).
# Relative paths are relative to this file's folder."""

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def toml_value(value: Any) -> str:
    """``value`` as TOML: booleans, numbers, strings and paths, arrays, inline tables."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return (
            repr(value)
            if math.isfinite(value)
            else ("nan" if math.isnan(value) else ("inf" if value > 0 else "-inf"))
        )
    if isinstance(value, str | Path):
        return json.dumps(str(value), ensure_ascii=False)
    if isinstance(value, tuple | list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = (
            f"{k if _BARE.match(str(k)) else json.dumps(str(k))} = {toml_value(v)}"
            for k, v in value.items()
        )
        return "{ " + ", ".join(items) + " }"
    return json.dumps(str(value))


def _choices(hint: Any) -> tuple[Any, ...]:
    """The values of a ``Literal`` hint (or of the ``Literal`` in an optional one)."""
    for candidate in (hint, *get_args(hint)):
        if get_origin(candidate) is Literal:
            return get_args(candidate)
    return ()


def _description(entry: Entry) -> str:
    text = entry.description.rstrip(".") + "."
    choices = _choices(entry.hint)
    if choices and not all(toml_value(c) in text for c in choices):
        text += " One of " + ", ".join(toml_value(c) for c in choices) + "."
    return text


def _value(run: RunFile, entry: Entry) -> tuple[bool, Any]:
    """``(present, value)`` of an entry in ``run`` (absent under a ``None`` sub-table)."""
    if not entry.owner:
        own = {"seed": run.seed, "methods": run.methods, "oracle": run.oracle}
        return True, own.get(entry.name, run.scenario)
    value = getattr(run, entry.owner)
    for name in entry.path:
        value = getattr(value, name)
        if value is None:
            return False, None
    return True, getattr(value, entry.name)


def _entry_lines(entry: Entry, value: Any) -> Iterator[str]:
    unit = f"  # [{entry.unit}]" if entry.unit else ""
    text = _description(entry)
    if value is None:
        text += " Unset by default; for example:"
    yield from textwrap.wrap(text, WIDTH, initial_indent="# ", subsequent_indent="# ")
    if value is None:
        yield f"# {entry.name} = {toml_value(EXAMPLES.get(entry.name, ''))}{unit}"
    else:
        yield f"{entry.name} = {toml_value(value)}{unit}"


def _none_tables(run: RunFile, table: str) -> Iterator[tuple[str, str]]:
    """The optional sub-tables of ``table`` that are ``None`` in ``run``: (key, table)."""
    for child in table_entries():
        parent, _, name = child.rpartition(".")
        if parent != table or not table_entries()[child]:
            continue
        entry = table_entries()[child][0]
        present, _ = _value(run, entry)
        if not present:
            yield name, child


def _hidden(run: RunFile, table: str) -> bool:
    """Whether a table is under a ``None`` optional field (nothing to write)."""
    found = table_entries()[table]
    return bool(found) and not _value(run, found[0])[0]


def _optional_note(table: str) -> str | None:
    """The comment of an optional sub-table: how to switch it off."""
    if not optional_table(table):
        return None
    parent, _, name = table.rpartition(".")
    return f"(Or, instead of this table, `{name} = false` in [{parent}]: none.)"


def render_toml(run: RunFile | None = None) -> str:
    """The configuration as a ready TOML file, every key with its unit and description.

    Args:
        run: The configuration to write (``None``: the defaults).

    Returns:
        The text; :func:`~qp_psdapf.cli.config_file.parse_run_file` reads it back as ``run``.
    """
    what = "" if run is None or run.path is None else f", complete, as read from {run.path}"
    run = run or RunFile()
    lines = [HEADER.format(what=what or ": every key at its default", version=__version__)]
    for table, found in table_entries().items():
        if table and _hidden(run, table):
            continue
        if table:
            lines += ["", ""]
            lines += textwrap.wrap(
                table_title(table), WIDTH, initial_indent="# ", subsequent_indent="# "
            )
            note = _optional_note(table)
            if note is not None:
                lines.append(f"# {note}")
            lines.append(f"[{table}]")
        for entry in found:
            lines.append("")
            lines += _entry_lines(entry, _value(run, entry)[1])
        for key, child in _none_tables(run, table):
            text = f"{table_title(child)} Switched off (false)."
            lines += ["", *textwrap.wrap(text, WIDTH, initial_indent="# ", subsequent_indent="# ")]
            lines.append(f"{key} = false")
    return "\n".join(lines) + "\n"


def render_markdown() -> str:
    """The keys of the file as Markdown: one table per TOML table, with defaults and units."""
    defaults = RunFile()
    out: list[str] = []
    for table, found in table_entries().items():
        if not found:
            continue
        title = "top level" if not table else f"`[{table}]`"
        out += ["", f"### {title}", ""]
        if table:
            out += [table_title(table), ""]
        out += ["| key | default | unit | description |", "|---|---|---|---|"]
        for entry in found:
            value = _value(defaults, entry)[1]
            shown = "unset" if value is None else f"`{toml_value(value)}`"
            text = _description(entry).replace("|", "\\|")
            out.append(f"| `{entry.name}` | {shown} | {entry.unit or ''} | {text} |")
    return "\n".join(out).lstrip("\n") + "\n"
