r"""The tracked person's arrays, held by compiled code as one value.

:func:`~qp_psdapf.qp.person_tick.perceive_tick` reads twenty arrays a tick (the
trackers' bank, the elbow's and the head's rows, the parts' vectors and sizes, the
fixed parts, the prediction's, the output rows) that stay the same for the person's
life; numba would unbox each of them at every call. They are one :class:`PersonState`
(a numba structure, as :mod:`~qp_psdapf.qp.assembly_state`), built once per person
(:func:`person_state`): its fields are ``perceive_tick``'s arguments of the same names.
"""

from __future__ import annotations

from typing import Any

import numba
from numba.experimental import structref

from .fixed_fields import FLAG, FLOATS1, FLOATS2, FLOATS3, INDEX, INDICES1, FixedFieldsType


@structref.register
class PersonStateType(FixedFieldsType):
    """numba's type of :class:`PersonState`."""


class PersonState(structref.StructRefProxy):
    """A person's arrays (:data:`FIELDS`), as compiled code holds them."""


structref.define_boxing(PersonStateType, PersonState)


#: The fields, as :func:`~qp_psdapf.qp.person_tick.perceive_tick` documents them.
FIELDS = (
    ("states", FLOATS2),
    ("rings", FLOATS2),
    ("ordered", FLOATS2),
    ("params", FLOATS2),
    ("ages", FLOATS3),
    ("measurements", FLOATS2),
    ("constants", FLOATS1),
    ("outs", FLOATS2),
    ("codes", INDICES1),
    ("points", FLOATS2),
    ("vectors", FLOATS2),
    ("sizes", FLOATS1),
    ("fixed_vectors", FLOATS3),
    ("fixed_scalars", FLOATS2),
    ("forearm", FLOATS2),
    ("forearm_bit", INDEX),
    ("vectors_out", FLOATS3),
    ("scalars_out", FLOATS2),
    ("predicting", FLAG),
    ("prediction_constants", FLOATS1),
    ("held", FLOATS1),
    ("predicted", FLOATS2),
)

_STATE = PersonStateType(list(FIELDS))


@numba.njit(cache=True)
def person_state(
    states: Any,
    rings: Any,
    ordered: Any,
    params: Any,
    ages: Any,
    measurements: Any,
    constants: Any,
    outs: Any,
    codes: Any,
    points: Any,
    vectors: Any,
    sizes: Any,
    fixed_vectors: Any,
    fixed_scalars: Any,
    forearm: Any,
    forearm_bit: Any,
    vectors_out: Any,
    scalars_out: Any,
    predicting: Any,
    prediction_constants: Any,
    held: Any,
    predicted: Any,
) -> PersonState:
    """A new state of the fields (:data:`FIELDS`), in their order."""
    state: Any = structref.new(_STATE)  # type: ignore[call-arg]
    state.states = states
    state.rings = rings
    state.ordered = ordered
    state.params = params
    state.ages = ages
    state.measurements = measurements
    state.constants = constants
    state.outs = outs
    state.codes = codes
    state.points = points
    state.vectors = vectors
    state.sizes = sizes
    state.fixed_vectors = fixed_vectors
    state.fixed_scalars = fixed_scalars
    state.forearm = forearm
    state.forearm_bit = forearm_bit
    state.vectors_out = vectors_out
    state.scalars_out = scalars_out
    state.predicting = predicting
    state.prediction_constants = prediction_constants
    state.held = held
    state.predicted = predicted
    return state


__all__ = ["FIELDS", "PersonState", "PersonStateType", "person_state"]
