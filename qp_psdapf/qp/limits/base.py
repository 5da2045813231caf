r"""What every row-writing limit shares: preallocated rows the solver stacks blindly.

A :class:`RowBlock` owns ``n_rows`` rows of :math:`G \Delta q \le h`, written in place
each tick by :meth:`RowBlock.compute_rows`: the first ``count`` active, the rest
relaxed (:math:`G = 0`, :math:`h =` :data:`NO_BOUND`), so the persistent solver's
sparsity never changes. Each active row says what it is (:attr:`RowBlock.row_kind`,
which sets its slack weight in the elastic problem) and is named for diagnostics
(:attr:`RowBlock.row_names`): the solver and the controller need no knowledge of the
block's type.
"""

from __future__ import annotations

import abc
import math

import mink
import numpy as np
import numpy.typing as npt

from ...core.exceptions import DataError
from ...human.bodies import PART_KINDS

#: "No bound" in a row's right-hand side, for solvers that dislike ``inf``.
NO_BOUND = 1e30

#: Row kinds: a measured body part, a predicted one, a part's path (the body part
#: kinds, with the same codes), the environment.
ROW_KINDS = (*PART_KINDS, "environment")
ENVIRONMENT = ROW_KINDS.index("environment")


def checked_period(dt: float) -> float:
    """``dt`` [s] as a float, refused unless finite and > 0.

    For the mink entry points (``compute_qp_inequalities``), which anyone may call:
    a zero period divided by zero, a negative or NaN one gave rows that meant nothing,
    or none.

    Raises:
        DataError: ``dt`` is no finite period > 0.
    """
    period = float(dt)
    if not (math.isfinite(period) and period > 0.0):
        raise DataError(f"dt must be a finite period > 0 s, got {dt!r}")
    return period


class RowBlock(mink.Limit):
    """A mink limit that also writes its rows into preallocated buffers.

    Attributes:
        n_rows: Rows owned (fixed for the block's life).
        G: Row coefficients, shape ``(n_rows, nv)``.
        h: Row bounds, shape ``(n_rows,)``.
        kinds: The kind of each active row as its index in :data:`ROW_KINDS`,
            shape ``(n_rows,)`` (rows past :attr:`n_active`: unspecified).
        n_active: Active rows after the last :meth:`compute_rows`.
    """

    n_rows: int
    G: npt.NDArray[np.float64]
    h: npt.NDArray[np.float64]
    kinds: npt.NDArray[np.intp]
    n_active: int

    @abc.abstractmethod
    def compute_rows(self, configuration: mink.Configuration, dt: float) -> int:
        """Write this tick's rows into :attr:`G` and :attr:`h`; return the active count."""

    @property
    def row_kind(self) -> list[str]:
        """The kind (one of :data:`ROW_KINDS`) of each active row."""
        return [ROW_KINDS[k] for k in self.kinds[: self.n_active].tolist()]

    @property
    @abc.abstractmethod
    def row_names(self) -> list[str]:
        """A name for each active row (``"<limit>:<robot geom>/<other>"``)."""

    def row_name(self, row: int) -> str:
        """The name of active row ``row``: :attr:`row_names`' entry (a block may make it alone)."""
        return self.row_names[row]

    def compute_qp_inequalities(
        self, configuration: mink.Configuration, dt: float
    ) -> mink.Constraint:
        """The active rows as a mink constraint (inactive when there are none)."""
        count = self.compute_rows(configuration, checked_period(dt))
        if not count:
            return mink.Constraint()
        return mink.Constraint(G=self.G[:count].copy(), h=self.h[:count].copy())


__all__ = ["ENVIRONMENT", "NO_BOUND", "ROW_KINDS", "RowBlock", "checked_period"]
