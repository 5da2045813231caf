r"""A persistent OSQP workspace's arrays, held by compiled code as one value.

:func:`~qp_psdapf.qp.osqp_tick.load_and_solve` reads some twenty arrays a tick (the
QP's images, OSQP's values and solution, the polish's work) that stay the same for the
workspace's life; numba would unbox each of them at every call. They are one
:class:`OsqpState` (a numba structure, as :mod:`~qp_psdapf.qp.assembly_state`), built
once per workspace (:func:`osqp_state`): its fields are ``load_and_solve``'s arguments
of the same names.
"""

from __future__ import annotations

from typing import Any

import numba
from numba.experimental import structref

from .fixed_fields import (
    FLAG,
    FLOAT,
    FLOATS1,
    FLOATS2,
    FLOATS3,
    INDEX,
    INDICES1,
    INDICES2,
    INT32S1,
    FixedFieldsType,
)


@structref.register
class OsqpStateType(FixedFieldsType):
    """numba's type of :class:`OsqpState`."""


class OsqpState(structref.StructRefProxy):
    """A workspace's arrays (:data:`FIELDS`), as compiled code holds them."""


structref.define_boxing(OsqpStateType, OsqpState)


#: The fields, as :func:`~qp_psdapf.qp.osqp_tick.load_and_solve` documents them.
FIELDS = (
    ("solver", INDEX),
    ("P", FLOATS2),
    ("A", FLOATS2),
    ("q", FLOATS1),
    ("lower", FLOATS1),
    ("upper", FLOATS1),
    ("p_flat", INDICES1),
    ("a_flat", INDICES1),
    ("px", FLOATS1),
    ("ax", FLOATS1),
    ("q_in", FLOATS1),
    ("lower_in", FLOATS1),
    ("upper_in", FLOATS1),
    ("n", INDEX),
    ("m", INDEX),
    ("x_osqp", FLOATS1),
    ("y_osqp", FLOATS1),
    ("info_ints", INT32S1),
    ("info_floats", FLOATS1),
    ("polish_here", FLAG),
    ("matrices", FLOATS3),
    ("vectors", FLOATS2),
    ("indices", INDICES2),
    ("kkt_tolerance", FLOAT),
    ("kept", INDICES1),
    ("warm_x", FLOATS1),
    ("warm_y", FLOATS1),
)

_STATE = OsqpStateType(list(FIELDS))


@numba.njit(cache=True)
def osqp_state(
    solver: Any,
    P: Any,
    A: Any,
    q: Any,
    lower: Any,
    upper: Any,
    p_flat: Any,
    a_flat: Any,
    px: Any,
    ax: Any,
    q_in: Any,
    lower_in: Any,
    upper_in: Any,
    n: Any,
    m: Any,
    x_osqp: Any,
    y_osqp: Any,
    info_ints: Any,
    info_floats: Any,
    polish_here: Any,
    matrices: Any,
    vectors: Any,
    indices: Any,
    kkt_tolerance: Any,
    kept: Any,
    warm_x: Any,
    warm_y: Any,
) -> OsqpState:
    """A new state of the fields (:data:`FIELDS`), in their order."""
    state: Any = structref.new(_STATE)  # type: ignore[call-arg]
    state.solver = solver
    state.P = P
    state.A = A
    state.q = q
    state.lower = lower
    state.upper = upper
    state.p_flat = p_flat
    state.a_flat = a_flat
    state.px = px
    state.ax = ax
    state.q_in = q_in
    state.lower_in = lower_in
    state.upper_in = upper_in
    state.n = n
    state.m = m
    state.x_osqp = x_osqp
    state.y_osqp = y_osqp
    state.info_ints = info_ints
    state.info_floats = info_floats
    state.polish_here = polish_here
    state.matrices = matrices
    state.vectors = vectors
    state.indices = indices
    state.kkt_tolerance = kkt_tolerance
    state.kept = kept
    state.warm_x = warm_x
    state.warm_y = warm_y
    return state


__all__ = ["FIELDS", "OsqpState", "OsqpStateType", "osqp_state"]
