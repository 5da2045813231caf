r"""The active set kept from the last hard answer, tried on this tick's QP in compiled code.

From one tick to the next the rows that bind rarely change. The rows that bound the
last certified hard answer (:func:`~qp_psdapf.qp.active_set_polish.polish` leaves
them in ``indices`` and ``vectors``) are taken as equalities on this tick's problem;
when that equality problem's answer is a KKT point, it is this tick's optimum (the QP
is convex) and no solver runs (:func:`answer_on_kept_set`).

OSQP's workspace (:mod:`~qp_psdapf.qp.osqp_tick`) and DAQP's problem
(:mod:`~qp_psdapf.qp.daqp_problem`) each keep one. A :class:`KeptSet` holds a
solver's arrays as one numba structure, so the assembly's compiled call
(:func:`~qp_psdapf.qp.assembly_kernel.fields_and_assembly`) tries it as soon as the
rows are written, without returning to Python in between.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np
import numpy.typing as npt
from numba.experimental import structref

from .active_set_polish import PolishWork, X, Y, certify_active_set
from .fixed_fields import (
    FLOAT,
    FLOATS1,
    FLOATS2,
    FLOATS3,
    INDEX,
    INDICES1,
    INDICES2,
    FixedFieldsType,
)

FloatArray = npt.NDArray[np.float64]

#: Entries of ``kept``: the size of the active set kept (-1: none), whether OSQP is to
#: start from the kept answer (in ``warm_x``, ``warm_y``) at its next solve.
KEPT_SIZE, WARM_PENDING = 0, 1
#: The size above which a row's multiplier marks it active (:func:`active_rows`).
ACTIVE_MULTIPLIER = 1e-9


class KeptAnswer(NamedTuple):
    """What the kept active set answered in the assembly's call.

    Attributes:
        answer: :math:`(x, y)`: the hard problem's unknowns, then its rows' multipliers.
        motion: The tick's motion, rate and target
            (:func:`~qp_psdapf.qp.tick_motion.tick_motion` of :math:`x`), (3, nv).
        active_rows: The rows of non-zero multipliers (:func:`active_rows`), in order.
    """

    answer: FloatArray
    motion: FloatArray
    active_rows: list[int]


@structref.register
class KeptSetType(FixedFieldsType):
    """numba's type of :class:`KeptSet`."""


class KeptSet(structref.StructRefProxy):
    """A solver's kept active set and the images it is tried on (:data:`FIELDS`)."""


structref.define_boxing(KeptSetType, KeptSet)

#: The fields, as :func:`answer_on_kept_set` reads them.
FIELDS = (
    ("P", FLOATS2),
    ("A", FLOATS2),
    ("q", FLOATS1),
    ("lower", FLOATS1),
    ("upper", FLOATS1),
    ("n", INDEX),
    ("m", INDEX),
    ("matrices", FLOATS3),
    ("vectors", FLOATS2),
    ("indices", INDICES2),
    ("kkt_tolerance", FLOAT),
    ("kept", INDICES1),
    ("warm_x", FLOATS1),
    ("warm_y", FLOATS1),
)
#: The numba type of every :class:`KeptSet` (a field of the assembly's structure).
KEPT_SET = KeptSetType(list(FIELDS))


@numba.njit(cache=True)
def _new_kept_set(
    P: Any, A: Any, q: Any, lower: Any, upper: Any, n: Any, m: Any, matrices: Any,
    vectors: Any, indices: Any, kkt_tolerance: Any, kept: Any, warm_x: Any, warm_y: Any,
) -> KeptSet:  # fmt: skip
    state: Any = structref.new(KEPT_SET)  # type: ignore[call-arg]
    state.P = P
    state.A = A
    state.q = q
    state.lower = lower
    state.upper = upper
    state.n = n
    state.m = m
    state.matrices = matrices
    state.vectors = vectors
    state.indices = indices
    state.kkt_tolerance = kkt_tolerance
    state.kept = kept
    state.warm_x = warm_x
    state.warm_y = warm_y
    return state


def kept_set(
    images: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
    n: int,
    m: int,
    work: PolishWork,
    kkt_tolerance: float,
    kept: npt.NDArray[np.intp],
    warm: tuple[FloatArray, FloatArray],
) -> KeptSet:
    """A kept set over the QP's ``images`` ``(P, q, A, lower, upper)`` (held, not copied).

    Args:
        images: The QP's dense images.
        n: Unknowns of the hard problem.
        m: Its rows.
        work: The solver's polish work (the active set in ``indices``, ``vectors``).
        kkt_tolerance: The residuals under which an answer is a KKT point.
        kept: (2,) integers, entries :data:`KEPT_SIZE` and :data:`WARM_PENDING`.
        warm: ``(x, y)`` at least ``n`` and ``m`` long: the kept answer is written there
            (OSQP's warm start at its next run).
    """
    P, q, A, lower, upper = images
    return _new_kept_set(
        P, A, q, lower, upper, n, m, work.matrices, work.vectors, work.indices,
        float(kkt_tolerance), kept, warm[0], warm[1],
    )  # fmt: skip


@numba.njit(cache=True)
def answer_on_kept_set(k: Any, answer: FloatArray) -> bool:
    r"""Whether the kept active set gives this problem's optimum; its ``(x, y)`` into ``answer``.

    ``k`` is a :class:`KeptSet`, or any structure with its fields (OSQP's
    :class:`~qp_psdapf.qp.osqp_state.OsqpState`). On success ``answer[:n]`` is
    :math:`x`, ``answer[n:n+m]`` the rows' multipliers :math:`y`, both also written
    to ``warm_x``, ``warm_y`` (``kept[WARM_PENDING]`` set). On failure the set is
    dropped (``kept[KEPT_SIZE] = -1``): the solver then solves from scratch.
    """
    kept, n, m = k.kept, k.n, k.m
    vectors = k.vectors
    if certify_active_set(
        k.P, k.q, k.A, k.lower, k.upper, n, m, kept[KEPT_SIZE], k.matrices, vectors,
        k.indices, k.kkt_tolerance,
    ):  # fmt: skip
        answer[:n] = vectors[X, :n]
        answer[n : n + m] = vectors[Y, :m]
        k.warm_x[:n] = vectors[X, :n]
        k.warm_y[:m] = vectors[Y, :m]
        kept[WARM_PENDING] = 1
        return True
    kept[KEPT_SIZE] = -1
    return False


@numba.njit(cache=True)
def active_rows(dual: FloatArray, tolerance: float, rows: npt.NDArray[np.intp]) -> int:
    """The rows whose multiplier is larger than ``tolerance`` in magnitude, in order.

    One compiled call: numpy's ``flatnonzero(abs(dual) > tolerance)`` took four. Written
    into ``rows`` (as long as ``dual``), their count returned: an array a compiled call
    returns carries a dtype numba unpickles each time.
    """
    count = 0
    for i in range(dual.shape[0]):
        if abs(dual[i]) > tolerance:
            rows[count] = i
            count += 1
    return count


__all__ = [
    "ACTIVE_MULTIPLIER",
    "FIELDS",
    "KEPT_SET",
    "KEPT_SIZE",
    "WARM_PENDING",
    "KeptAnswer",
    "KeptSet",
    "active_rows",
    "answer_on_kept_set",
    "kept_set",
]
