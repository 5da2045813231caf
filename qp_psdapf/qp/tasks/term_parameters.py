r"""Where a term of the objective's fast path keeps its parameters: one row of numbers.

A task's parameters (its cost, gain, goal, force, ...) are attributes as usual, but
each is stored in the task's :attr:`~.ObjectiveTerm.row`, a float array laid out by
:func:`row_layout`: the scalars first, in the order given, then the vectors. The
objective reads every term's row in one compiled call
(:func:`~qp_psdapf.qp.objective.add_terms`), so no Python runs per term in the tick,
and a parameter set in any way (mink's ``__init__``, ``set_cost``, a plain
assignment) is in the row the next tick reads.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: Row kinds, the compiled forms :func:`~qp_psdapf.qp.objective.add_terms` knows; a term
#: with another (:data:`NO_ROW`) adds itself in Python.
NO_ROW, ATTRACTION, SITE_FORCE, POSTURE, DAMPING, SMOOTHING = -1, 0, 1, 2, 3, 4


class Slot(NamedTuple):
    """Where one parameter is in a row.

    Attributes:
        start: Its first entry.
        size: Its length (0: a scalar).
        flag: The entry that says it is set (1) or ``None`` (0); -1: always set.
    """

    start: int
    size: int
    flag: int


def row_layout(
    slots: Sequence[tuple[str, int]], flags: Mapping[str, str] | None = None
) -> tuple[dict[str, Slot], int]:
    """The slots of ``slots`` (``(name, size)``, 0 for a scalar), in order, and the row's length.

    Args:
        slots: The parameters in the order the compiled form reads them.
        flags: For a parameter that may be ``None``, the scalar slot that says whether
            it is set.

    Returns:
        ``(layout, length)``.
    """
    flags = flags or {}
    layout: dict[str, Slot] = {}
    start = 0
    for name, size in slots:
        layout[name] = Slot(start, size, -1)
        start += max(size, 1)
    for name, flag in flags.items():
        slot = layout[name]
        layout[name] = Slot(slot.start, slot.size, layout[flag].start)
    return layout, start


class TermParameter:
    """A task attribute kept in the task's ``row`` at the slot of its name (``row_layout``).

    Reading gives a float (a scalar) or a view of the row (a vector); writing copies
    into the row. A slot with a flag reads ``None`` while unset.
    """

    name = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        start, size, flag = obj.row_layout[self.name]
        row = obj.row
        if flag >= 0 and row[flag] == 0.0:
            return None
        return float(row[start]) if size == 0 else row[start : start + size]

    def __set__(self, obj: Any, value: Any) -> None:
        start, size, flag = obj.row_layout[self.name]
        row = obj.row
        if value is None and flag >= 0:
            row[flag] = 0.0
            return
        if size == 0:
            row[start] = value
        else:
            row[start : start + size] = value
        if flag >= 0:
            row[flag] = 1.0


__all__ = [
    "ATTRACTION",
    "DAMPING",
    "NO_ROW",
    "POSTURE",
    "SITE_FORCE",
    "SMOOTHING",
    "Slot",
    "TermParameter",
    "row_layout",
]
