r"""The predicted hand of one tick, compiled: :math:`P_{pre}` and :math:`V_{pre}`, or none.

What :class:`~qp_psdapf.human.prediction.ArmMotionModel` predicts from the face, with
the controller's rules around it (:meth:`~.perceived_person.PerceivedPerson.predict`):

1. A lost face: the current hand, with its velocity (the cautious mode's sphere).
2. A turn (while :math:`H = 1`, unless the model does not require it): its direction
   in the person's plane :math:`(h, v)`, made a unit vector and carried into the world,
   :math:`d = \hat h\,\hat l + \hat v\,\hat u`, and

   .. math::

       P_{pre} = P_{ot} + d\, P_{max}\, a / \tfrac{\pi}{2}, \qquad
       V_{pre} = (P_{pre} - P_{ot}) / \Delta t_{move},

   with :math:`a = |A_h|` (the literal form) or :math:`a = \max(0, \alpha + \beta
   |A_h|) / P_{max} \cdot \tfrac{\pi}{2}` (the fitted one). The prediction is held.
3. No turn: the held prediction while it is at most ``prediction_hold`` old, else none.

The same float operations as the model's numpy (tested bit for bit).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ..human import FaceState
from ..human.prediction import ArmMotionModel
from .config import ControllerConfig

FloatArray = npt.NDArray[np.float64]

HALF_PI = math.pi / 2.0
#: ``constants``: :math:`P_{max}` [m], :math:`\alpha` [m], :math:`\beta` [m/rad], 1.0 for
#: the fitted form, :math:`\Delta t_{move}` [s], ``prediction_hold`` [s], 1.0 when the
#: model requires attention; the person's left, then up, in the world [-].
P_MAX, ALPHA, BETA, FITTED, MOVE_DURATION, HOLD, REQUIRE_ATTENTION = range(7)
LEFT, UP = 7, 10
CONSTANTS_SIZE = 13
#: ``held``: 1.0 while a prediction is held, its time [s], :math:`P_{pre}` [m],
#: :math:`V_{pre}` [m/s].
HELD, HELD_T, HELD_P, HELD_V = 0, 1, 2, 5
HELD_SIZE = 8
#: What :func:`predict_hand` gives: no prediction, the current hand (a lost face), a
#: fresh one, the held one.
NO_PREDICTION, CURRENT, FRESH, KEPT = 0, 1, 2, 3


def prediction_constants(config: ControllerConfig) -> FloatArray:
    """:func:`predict_hand`'s ``constants`` for the controller's model and hold."""
    model: ArmMotionModel = config.arm_motion
    constants = np.zeros(CONSTANTS_SIZE)
    constants[:REQUIRE_ATTENTION] = (
        model.p_max, model.alpha, model.beta, 1.0 if model.form == "fitted" else 0.0,
        model.move_duration, config.prediction_hold,
    )  # fmt: skip
    constants[REQUIRE_ATTENTION] = 1.0 if model.require_attention else 0.0
    frame = config.human_frame
    constants[LEFT : LEFT + 3], constants[UP : UP + 3] = frame.left, frame.up
    return constants


def face_turn(face: FaceState, from_turn: bool) -> tuple[float, float]:
    """The turn :func:`predict_hand` takes, ``(h, v)`` as floats.

    The face's turn direction (``from_turn``, the model's ``direction_source="turn"``) or
    its turning angles; zeros for a lost face, whose turn is not read. Floats whatever
    the arrays hold: the compiled call is typed for floats.
    """
    if not face.valid:
        return 0.0, 0.0
    h, v = (face.turn_direction if from_turn else face.turn_angles).tolist()
    return float(h), float(v)


@numba.njit(cache=True)
def predict_hand(
    hand: FloatArray,
    velocity: FloatArray,
    now: float,
    face_valid: bool,
    attention: bool,
    h: float,
    v: float,
    a_h: float,
    constants: FloatArray,
    held: FloatArray,
    out: FloatArray,
) -> int:
    r"""This tick's :math:`(P_{pre}, V_{pre})` into ``out`` (module docstring).

    Args:
        hand: The hand :math:`P_{ot}` [m].
        velocity: Its velocity [m/s].
        now: The tick's time [s].
        face_valid: Whether the face is tracked.
        attention: :math:`H`.
        h: The turn's direction in the person's plane, horizontal (the face's turn
            direction or turning angles, as the model's ``direction_source`` says).
        v: Its vertical.
        a_h: :math:`A_h` [rad].
        constants: :func:`prediction_constants`.
        held: The held prediction (layout above), updated.
        out: Written unless ``NO_PREDICTION``, (2, 3): :math:`P_{pre}` [m], :math:`V_{pre}` [m/s].

    Returns:
        ``NO_PREDICTION``, ``CURRENT``, ``FRESH`` or ``KEPT``.
    """
    if not face_valid:
        out[0], out[1] = hand, velocity
        return CURRENT
    c = constants
    norm = math.hypot(h, v)
    if (attention or c[REQUIRE_ATTENTION] == 0.0) and norm > 0.0 and math.isfinite(norm):
        th, tv = h / norm, v / norm
        p_max = c[P_MAX]
        a = abs(a_h)
        if c[FITTED] != 0.0:
            d = c[ALPHA] + c[BETA] * a
            if not (d > 0.0 or math.isnan(d)):  # np.maximum(0.0, d): NaN goes through
                d = 0.0
            a = d / p_max * HALF_PI
        for k in range(3):
            direction = th * c[LEFT + k] + tv * c[UP + k]
            p = hand[k] + direction * p_max * a / HALF_PI
            out[0, k] = p
            out[1, k] = (p - hand[k]) / c[MOVE_DURATION]
        held[HELD], held[HELD_T] = 1.0, now
        held[HELD_P : HELD_P + 3], held[HELD_V : HELD_V + 3] = out[0], out[1]
        return FRESH
    if held[HELD] != 0.0 and now - held[HELD_T] <= c[HOLD]:
        out[0], out[1] = held[HELD_P : HELD_P + 3], held[HELD_V : HELD_V + 3]
        return KEPT
    held[HELD] = 0.0
    return NO_PREDICTION


__all__ = [
    "CONSTANTS_SIZE",
    "CURRENT",
    "FRESH",
    "HELD_SIZE",
    "KEPT",
    "NO_PREDICTION",
    "face_turn",
    "predict_hand",
    "prediction_constants",
]
