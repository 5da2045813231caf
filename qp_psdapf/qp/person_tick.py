r"""The tracked person of one tick in one compiled call: trackers, prediction, parts.

With the tracker, :meth:`~.perceived_person.PerceivedPerson.perceive` hands the tick's
measurements and face here, and this call does in order what three did:

1. the hand's, the elbow's and the head's trackers stepped and the rows' entries written
   (:func:`~.person_perception.perceive_person`);
2. once a hand was seen, the predicted hand from its estimate
   (:func:`~.hand_prediction.predict_hand`), when the controller predicts;
3. the parts present drawn into the output rows (:func:`~.person_parts.person_parts`):
   the head once it is known, the hand (and its forearm) once seen, the predicted hand.

The same kernels, in the same order, on the same arrays: the same bits as the calls
one by one (tested). The arrays reach it as one value, a
:class:`~qp_psdapf.qp.person_state.PersonState`.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from ..human import hand_filter as hf
from . import person_parts as pp
from . import person_perception as ppc
from .hand_prediction import NO_PREDICTION, predict_hand

FloatArray = npt.NDArray[np.float64]


@numba.njit(cache=True)
def perceive_tick(
    s: Any,
    now: float,
    face_valid: bool,
    attention: bool,
    h: float,
    v: float,
    a_h: float,
    predicted_radius: float,
) -> tuple[int, int, int]:
    """The steps of the module docstring.

    Args:
        s: The person's arrays, a :class:`~qp_psdapf.qp.person_state.PersonState`: from
            ``states`` to ``sizes``, :func:`~.person_perception.perceive_person`'s
            arguments (``vectors`` gets the predicted hand's row too, ``sizes`` its
            radius); ``fixed_vectors``, ``fixed_scalars``, ``forearm`` (the forearm's
            segment in the hand's frame [m]), ``vectors_out`` and ``scalars_out``,
            :func:`~.person_parts.person_parts`' (the output written); ``forearm_bit``,
            ``person_parts.FOREARM`` when the scene has a forearm, else 0;
            ``predicting``, whether the controller predicts the hand;
            ``prediction_constants`` and ``held``, :func:`~.hand_prediction.predict_hand`'s;
            ``predicted``, written when there is a prediction (:math:`P_{pre}`,
            :math:`V_{pre}`).
        now: The tick's time [s].
        face_valid: :func:`~.hand_prediction.predict_hand`'s, up to ``a_h``.
        attention: See ``face_valid``.
        h: See ``face_valid``.
        v: See ``face_valid``.
        a_h: See ``face_valid``.
        predicted_radius: The predicted hand's radius [m].

    Returns:
        ``(the hand's track state, the parts' bits as person_parts returns them, the
        prediction's kind)``.
    """
    outs, points, vectors, sizes = s.outs, s.points, s.vectors, s.sizes
    code = ppc.perceive_person(
        s.states, s.rings, s.ordered, s.params, s.ages, s.measurements, now, s.constants,
        outs, s.codes, points, vectors, sizes,
    )  # fmt: skip
    present = pp.HEAD if points[ppc.HEAD, ppc.KNOWN] != 0.0 else 0
    kind = NO_PREDICTION
    if code != hf.NONE:
        present |= pp.HAND | s.forearm_bit
        if s.predicting:
            out, predicted = outs[0], s.predicted
            kind = predict_hand(
                out[hf.OUT_POSITION : hf.OUT_POSITION + 3],
                out[hf.OUT_VELOCITY : hf.OUT_VELOCITY + 3],
                now, face_valid, attention, h, v, a_h, s.prediction_constants, s.held,
                predicted,
            )  # fmt: skip
            if kind != NO_PREDICTION:
                present |= pp.PREDICTED_HAND
                vectors[ppc.PREDICTED_ROW] = predicted[0]
    sizes[pp.PREDICTED_RADIUS] = predicted_radius
    present = pp.person_parts(
        s.fixed_vectors, s.fixed_scalars, s.forearm, vectors, sizes, present, s.vectors_out,
        s.scalars_out,
    )  # fmt: skip
    return code, present, kind


__all__ = ["perceive_tick"]
