r"""What the compiled structures of fixed arrays share: their base type and field types.

A kernel that reads many arrays fixed for a long time (the tick's assembly, an OSQP
workspace) takes them as one numba structure (``numba.experimental.structref``)
rather than as arguments, each of which numba would unbox at every call (some 60 ns
an array; typing the structure costs about 0.4 µs, so it pays for some ten arrays
or more). :class:`FixedFieldsType` is the structures' common base; the names below
are the field types they declare.
"""

from __future__ import annotations

from typing import Any

from numba.core import types


class FixedFieldsType(types.StructRef):
    """A structure's numba type, its fields typed as declared (no literal types)."""

    def preprocess_fields(self, fields: Any) -> tuple[tuple[str, Any], ...]:
        """The fields' types as declared."""
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


#: Scalars: a float, an index, a flag.
FLOAT, INDEX, FLAG = types.float64, types.intp, types.boolean
#: C-contiguous float arrays of one, two and three dimensions; a 2-D view of any layout.
FLOATS1, FLOATS2, FLOATS3, FLOATS2_ANY = (
    types.float64[::1],
    types.float64[:, ::1],
    types.float64[:, :, ::1],
    types.float64[:, :],
)
#: C-contiguous index arrays of one and two dimensions, 32-bit integers, 2-D flags.
INDICES1, INDICES2, INT32S1, FLAGS2 = (
    types.intp[::1],
    types.intp[:, ::1],
    types.int32[::1],
    types.boolean[:, ::1],
)

__all__ = [
    "FLAG",
    "FLAGS2",
    "FLOAT",
    "FLOATS1",
    "FLOATS2",
    "FLOATS2_ANY",
    "FLOATS3",
    "INDEX",
    "INDICES1",
    "INDICES2",
    "INT32S1",
    "FixedFieldsType",
]
