"""What a run's TOML file may hold: its tables, its keys, their types, units and meanings.

The keys are the fields of the configuration dataclasses (:class:`ControllerConfig`
and the dataclasses nested in it, :class:`SimConfig`, :class:`ScenarioOptions`) plus
the run's own (``seed``, ``methods``, ``oracle``, the scenario's ``name``). Each key's
one-line description and unit come from its dataclass's docstring (the Google-style
``Attributes:`` section, units in brackets), so the printed defaults
(``qp-psdapf config``), ``docs/configuration.md`` and the code say the same.
"""

from __future__ import annotations

import dataclasses
import inspect
import re
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from typing import Any, get_args, get_type_hints

from ..human.prediction import ArmMotionModel
from ..qp import ControllerConfig
from ..sim.config import SimConfig
from ..sim.scenarios import MAX_HAND_SPEED, ScenarioOptions
from ..sim.strike import STRIKE_DIRECTIONS

__all__ = [
    "OWNERS",
    "TABLES",
    "Entry",
    "attribute_docs",
    "dataclass_at",
    "dataclass_of",
    "entries",
    "file_keys",
    "is_optional",
    "optional_table",
    "table_class",
    "table_entries",
    "table_owner",
    "table_title",
]

#: The fields no file sets: the compared method comes from ``methods``, a fitted
#: calibration from its own JSON file.
EXCLUDED: frozenset[tuple[type, str]] = frozenset(
    {(ControllerConfig, "method"), (ArmMotionModel, "calibration")}
)

#: Which table each field of the flat dataclasses goes to; the owner's table listing no
#: keys takes the rest ([person]: hand_speed, face_csv, hand_data, ...).
SCENARIO_KEYS = ("duration", "direction", "aim", "strike_start", "second_hand")
SIMULATION_KEYS = ("control_dt", "physics", "max_reference_lag")

#: The run's attribute each owner table fills: ``RunFile.<owner>`` is built from it.
OWNERS: dict[str, type] = {
    "options": ScenarioOptions,
    "sim": SimConfig,
    "controller": ControllerConfig,
}

#: The top-level tables, in file order: (name, owner, fields, title).
TABLES: tuple[tuple[str, str, tuple[str, ...], str], ...] = (
    ("scenario", "options", SCENARIO_KEYS, "The scenario: which one, how long, the strike."),
    ("person", "options", (), "The simulated person: their hand's speed, replayed recordings."),
    (
        "perception",
        "sim",
        (),
        "The perception model: camera rate, latency, noise, dropout, phantom hands.",
    ),
    ("simulation", "sim", SIMULATION_KEYS, "The simulated loop: its rate, servos."),
    ("controller", "controller", (), "The QP controller (ControllerConfig)."),
)

#: The run's own keys (top level and the scenario's name): (table, name, hint, description).
RUN_KEYS: tuple[tuple[str, str, Any, str], ...] = (
    (
        "",
        "seed",
        int,
        "Random seed (the person, the face stream, the noise); montecarlo: the first episode's [-]",
    ),
    (
        "",
        "methods",
        tuple[str, ...] | None,
        "The methods run, in order (unset: compare runs apf, sdapf, psdapf, qp_psdapf, "
        "mink_ca; montecarlo qp_psdapf, mink_ca)",
    ),
    ("", "oracle", bool, "Run the evasion oracle on episodes below d_min (--no-oracle: false)"),
    (
        "scenario",
        "name",
        str | None,
        "The scenario (compare: facial, head_turn, pick_place, replay, random, strike; "
        "montecarlo: random or strike, its default random)",
    ),
)

#: An example value for each key whose default is unset, shown commented out.
EXAMPLES: dict[str, object] = {
    "methods": ["qp_psdapf", "mink_ca"],
    "name": "head_turn",
    "hand_speed": 0.6,
    "duration": 10.0,
    "strike_start": 1.0,
    "second_hand": "left",
    "face_csv": "face.csv",
    "hand_data": "hand.csv",
    "dropout_start": 1.0,
}

_GREEK = {
    r"\alpha": "α",
    r"\beta": "β",
    r"\gamma": "γ",
    r"\lambda": "λ",
    r"\sigma": "σ",
    r"\rho": "ρ",
    r"\tau": "τ",
    r"\xi": "ξ",
    r"\eta": "η",
    r"\Delta": "Δ",
}
#: The names of constants a description mentions, spelt out.
_CONSTANTS = {
    "MAX_HAND_SPEED": f"{MAX_HAND_SPEED:g} m/s",
    "STRIKE_DIRECTIONS": ", ".join(STRIKE_DIRECTIONS),
}
_ROLE = re.compile(r":(?:math|class|func|data|attr|mod|meth|obj):`~?([^`]*)`")
_UNIT = re.compile(r"\s*\[([^\[\]]+)\]")
_NUMBERS = re.compile(r"^(?=.*\d)[\d.\s,()+-]+$")
#: A description longer than this is cut at its first ": " (outside parentheses).
LONG = 90


@dataclass(frozen=True)
class Entry:
    """One key of the file.

    Attributes:
        table: Its table, dotted (``"controller.separation"``); ``""`` at the top level.
        name: The key.
        hint: Its type (``float``, ``Literal[...]``, ``X | None``, ...).
        description: What it is, one sentence, without the unit.
        unit: Its unit (``"m/s"``, ``"-"``), ``""`` when it has none.
        owner: The :class:`RunFile` attribute it is part of (``""``: the run's own).
        path: The fields leading from the owner to the key's dataclass.
    """

    table: str
    name: str
    hint: Any
    description: str
    unit: str
    owner: str
    path: tuple[str, ...]


def is_optional(hint: Any) -> bool:
    """Whether a type hint admits ``None``."""
    return type(None) in get_args(hint)


def dataclass_of(hint: Any) -> type | None:
    """The dataclass a field holds (``X`` or ``X | None``), or ``None`` for a plain value."""
    for candidate in (hint, *get_args(hint)):
        if isinstance(candidate, type) and dataclasses.is_dataclass(candidate):
            return candidate
    return None


@cache
def file_keys(cls: type) -> tuple[str, ...]:
    """The fields of ``cls`` a file may set, in declaration order."""
    return tuple(f.name for f in dataclasses.fields(cls) if (cls, f.name) not in EXCLUDED)


@cache
def attribute_docs(cls: type) -> dict[str, str]:
    """Each documented attribute of ``cls`` and its bases: name -> the full text, cleaned.

    Read from the ``Attributes:`` sections of the docstrings, a subclass's entry
    replacing its base's; Sphinx roles and double back-quotes are removed.
    """
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        docs.update(_attributes(inspect.cleandoc(klass.__dict__.get("__doc__") or "")))
    return docs


def _attributes(doc: str) -> dict[str, str]:
    found: dict[str, list[str]] = {}
    current: list[str] | None = None
    inside = False
    for line in doc.splitlines():
        if line.strip() == "Attributes:":
            inside = True
            continue
        if not inside:
            continue
        if line.strip() and not line.startswith("    "):
            break  # the section ends where its indentation does
        match = re.match(r"^    (\w+): (.*)$", line)
        if match:
            current = found.setdefault(match.group(1), [match.group(2)])
        elif current is not None and line.strip():
            current.append(line.strip())
    return {name: _clean(" ".join(parts)) for name, parts in found.items()}


def _clean(text: str) -> str:
    text = _ROLE.sub(lambda m: m.group(1).rsplit(".", 1)[-1], text)
    text = text.replace("``", "")
    for latex, letter in (*_GREEK.items(), *_CONSTANTS.items()):
        text = text.replace(latex, letter)
    return text.replace("\\", "")


def first_sentence(text: str) -> str:
    """The text up to the first ``". "`` or ``"; "`` outside parentheses, without the period.

    One longer than :data:`LONG` characters is cut at its first ``": "`` outside
    parentheses, when that leaves at least 20 characters.
    """
    sentence = _cut(text, ".;").rstrip(".")
    if len(sentence) > LONG and len(short := _cut(sentence, ":")) >= 20:
        return short
    return sentence


def _cut(text: str, marks: str) -> str:
    """``text`` up to the first of ``marks`` outside parentheses that a space follows."""
    depth = 0
    for i, char in enumerate(text):
        depth += {"(": 1, ")": -1}.get(char, 0)
        if depth == 0 and char in marks and (i + 1 == len(text) or text[i + 1] == " "):
            return text[:i]
    return text


def split_unit(sentence: str, full: str) -> tuple[str, str]:
    """``(sentence without its unit, unit)``: the first bracketed unit of the text."""
    for match in _UNIT.finditer(full):
        if not _NUMBERS.match(match.group(1)):
            return sentence.replace(match.group(0), "", 1).strip(), match.group(1)
    return sentence, ""


def _entries_of(
    cls: type, table: str, owner: str, path: tuple[str, ...], keys: tuple[str, ...]
) -> Iterator[Entry]:
    """The entries of ``cls``'s fields in ``keys``, then its nested dataclasses' tables."""
    hints = get_type_hints(cls)
    docs = attribute_docs(cls)
    nested = []
    for name in keys:
        if dataclass_of(hints[name]) is not None:
            nested.append(name)
            continue
        full = docs.get(name, "")
        description, unit = split_unit(first_sentence(full), full)
        yield Entry(table, name, hints[name], description, unit, owner, path)
    for name in nested:
        sub = dataclass_of(hints[name])
        assert sub is not None
        yield from _entries_of(sub, f"{table}.{name}", owner, (*path, name), file_keys(sub))


@cache
def entries() -> tuple[Entry, ...]:
    """Every key of the file, in file order (top level first, then each table)."""
    found = [
        Entry(table, name, hint, *split_unit(text, text), "", ())
        for table, name, hint, text in RUN_KEYS
        if not table
    ]
    for table, owner, own, _ in TABLES:
        cls = OWNERS[owner]
        keys = own
        if not keys:  # the fields no other table of this owner takes
            taken = {k for t, o, ks, _ in TABLES if o == owner for k in ks}
            keys = tuple(k for k in file_keys(cls) if k not in taken)
        found += [
            Entry(table, name, hint, *split_unit(text, text), "", ())
            for t, name, hint, text in RUN_KEYS
            if t == table
        ]
        found += _entries_of(cls, table, owner, (), keys)
    return tuple(found)


@cache
def table_entries() -> dict[str, tuple[Entry, ...]]:
    """The entries by table, in file order, every table present (even one without keys)."""
    tables: dict[str, list[Entry]] = {"": []}
    for table, owner, _, _ in TABLES:
        tables.setdefault(table, [])
        if owner == "controller":
            for name in _nested_tables(ControllerConfig, table):
                tables.setdefault(name, [])
    for entry in entries():
        tables.setdefault(entry.table, []).append(entry)
    return {table: tuple(found) for table, found in tables.items()}


def _nested_tables(cls: type, table: str) -> Iterator[str]:
    hints = get_type_hints(cls)
    for name in file_keys(cls):
        sub = dataclass_of(hints[name])
        if sub is not None:
            yield f"{table}.{name}"
            yield from _nested_tables(sub, f"{table}.{name}")


def table_title(table: str) -> str:
    """The comment above a table's header: its own title or its field's description."""
    for name, _, _, title in TABLES:
        if name == table:
            return title
    parent, _, name = table.rpartition(".")
    full = attribute_docs(table_class(parent)).get(name, "")
    return first_sentence(full) + "."


def table_owner(table: str) -> tuple[str, tuple[str, ...]]:
    """The owner a table fills and the fields leading to its dataclass (``[controller.x]``)."""
    head, *rest = table.split(".")
    return next(o for t, o, _, _ in TABLES if t == head), tuple(rest)


def dataclass_at(owner: str, path: tuple[str, ...]) -> type:
    """The dataclass reached from an owner's along ``path`` (``("separation",)``)."""
    cls = OWNERS[owner]
    for name in path:
        sub = dataclass_of(get_type_hints(cls)[name])
        assert sub is not None, f"{cls.__name__}.{name} is not a dataclass"
        cls = sub
    return cls


def table_class(table: str) -> type:
    """The dataclass a table configures."""
    return dataclass_at(*table_owner(table))


def optional_table(table: str) -> bool:
    """Whether a sub-table's field may be ``None`` (``tracker = false``: no tracker)."""
    parent, _, name = table.rpartition(".")
    return bool(parent) and is_optional(get_type_hints(table_class(parent))[name])
