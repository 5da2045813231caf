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
from numba.core import types
from numba.experimental import structref


@structref.register
class OsqpStateType(types.StructRef):
    """numba's type of :class:`OsqpState`."""

    def preprocess_fields(self, fields: Any) -> tuple[tuple[str, Any], ...]:
        """The fields' types as declared (no literal types)."""
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class OsqpState(structref.StructRefProxy):
    """A workspace's arrays (:data:`FIELDS`), as compiled code holds them."""


structref.define_boxing(OsqpStateType, OsqpState)

_F, _I, _B = types.float64, types.intp, types.boolean
_F1, _F2, _F3 = types.float64[::1], types.float64[:, ::1], types.float64[:, :, ::1]
_I1, _I2, _N1 = types.intp[::1], types.intp[:, ::1], types.int32[::1]

#: The fields, as :func:`~qp_psdapf.qp.osqp_tick.load_and_solve` documents them.
FIELDS = (
    ("solver", _I),
    ("P", _F2),
    ("A", _F2),
    ("q", _F1),
    ("lower", _F1),
    ("upper", _F1),
    ("p_flat", _I1),
    ("a_flat", _I1),
    ("px", _F1),
    ("ax", _F1),
    ("q_in", _F1),
    ("lower_in", _F1),
    ("upper_in", _F1),
    ("n", _I),
    ("m", _I),
    ("x_osqp", _F1),
    ("y_osqp", _F1),
    ("info_ints", _N1),
    ("info_floats", _F1),
    ("polish_here", _B),
    ("matrices", _F3),
    ("vectors", _F2),
    ("indices", _I2),
    ("kkt_tolerance", _F),
    ("kept", _I1),
    ("warm_x", _F1),
    ("warm_y", _F1),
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
