"""Values that describe the person's face and attention at one instant.

These are the hand-off between the human-state estimators (this package) and
the planners and the controller, which only read them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np
import numpy.typing as npt

from ..core.vectors import real_number


class Expression(IntEnum):
    """Facial expression, coded as in the paper's Fig. 3.

    0 expressionless, 1 surprise, 2 sadness, 3 happiness.
    """

    NEUTRAL = 0
    SURPRISE = 1
    SAD = 2
    HAPPY = 3


def _zero2() -> npt.NDArray[np.float64]:
    return np.zeros(2)


@dataclass(frozen=True)
class FaceState:
    """The person's face and attention, as the controller sees it at time ``t``.

    Attributes:
        t: Time stamp of the face frame this state comes from [s].
        valid: Whether the face was tracked in that frame. A lost face
            (``success = 0``, low confidence, NaN) has ``valid=False``, ``e_x=1`` and
            ``attention=1``: the controller treats it as abnormal and inattentive.
        expression: The smoothed expression.
        e_x: The paper's :math:`E_x`: 0 when the face is normal (neutral), 1 otherwise.
        expression_confidence: Confidence of ``expression`` in [0, 1] [-].
        attention: The paper's :math:`H`: 1 when the head or eyes turn past the
            threshold (or the face is lost), else 0.
        a_h: The paper's :math:`A_h`, the magnitude of the head/gaze turning angle
            that drives prediction and slowing [rad] (>= 0).
        turn_angles: Signed turning angles (horizontal, vertical) after the
            22-degree rule [rad]; sign conventions in :mod:`qp_psdapf.human.attention`.
        turn_direction: Unit direction of the turn, the paper's :math:`P_t - P_{t-1}`
            normalised, in the face's (horizontal, vertical) plane [-]; zero when the
            head and eyes are still.
        turn_rate: Angular speed of the turn [rad/s] (>= 0).
        lost_reason: Why the face is invalid (``None`` when valid).
    """

    t: float
    valid: bool = True
    expression: Expression = Expression.NEUTRAL
    e_x: int = 0
    expression_confidence: float = 1.0
    attention: int = 0
    a_h: float = 0.0
    turn_angles: npt.NDArray[np.float64] = field(default_factory=_zero2)
    turn_direction: npt.NDArray[np.float64] = field(default_factory=_zero2)
    turn_rate: float = 0.0
    lost_reason: str | None = None

    @property
    def abnormal(self) -> bool:
        """True when the paper shrinks the step: abnormal face or attention flag set."""
        return bool(self.e_x or self.attention)

    def check(self, now: float | None = None) -> str | None:
        """What is malformed about this state (``None``: nothing).

        A state built by hand can hold anything its annotations do not enforce. A
        *valid* one must have a finite time not after ``now`` [s] (when given),
        :math:`E_x` and :math:`H` of 0 or 1, a known expression, a confidence in
        [0, 1], :math:`A_h` and the turn rate finite and >= 0, and finite 2-vectors
        for the turn. A lost one (``valid`` false) is read as lost whatever else it
        holds; ``valid`` itself must be a bool, and the time a number.
        """
        valid = self.valid
        if not isinstance(valid, (bool, np.bool_)):
            return f"valid must be a bool, got {valid!r}"
        t = real_number(self.t)
        if t is None:
            return f"face time must be a number of seconds, got {self.t!r}"
        if not valid:
            return None
        if not math.isfinite(t):
            return f"a valid face's time must be finite, got {self.t!r}"
        if now is not None and t > now + 1e-9:
            return f"face time {t:.6f} s is after the tick's {now:.6f} s"
        return self._check_values()

    def _check_values(self) -> str | None:
        """The flags, the expression and the turn of a valid state (:meth:`check`)."""
        try:
            if self.e_x not in (0, 1) or self.attention not in (0, 1):
                return f"e_x and attention must be 0 or 1, got {self.e_x!r}, {self.attention!r}"
            expression = self.expression
            # An Expression is one (its hash is Python code: the type is asked first).
            if type(expression) is not Expression and expression not in _EXPRESSION_CODES:
                return f"expression must be 0 to 3, got {self.expression!r}"
            if not 0.0 <= self.expression_confidence <= 1.0:
                return (
                    f"expression_confidence must be in [0, 1], got {self.expression_confidence!r}"
                )
            if not (0.0 <= self.a_h < math.inf and 0.0 <= self.turn_rate < math.inf):
                return (
                    f"a_h, turn_rate must be finite and >= 0, got {self.a_h!r}, {self.turn_rate!r}"
                )
        except (TypeError, ValueError):
            return "e_x, attention, expression, its confidence, a_h, turn_rate must be numbers"
        return _pair_problem("turn_angles", self.turn_angles) or _pair_problem(
            "turn_direction", self.turn_direction
        )


def _pair_problem(name: str, pair: object) -> str | None:
    """What is wrong with a face's 2-vector ``pair`` (``None``: nothing)."""
    if not (type(pair) is np.ndarray and pair.shape == (2,) and pair.dtype.kind in "fiu"):
        return f"{name} must be a numpy array of 2 numbers, got {pair!r}"
    first, second = pair.tolist()
    if not (math.isfinite(first) and math.isfinite(second)):
        return f"{name} must be finite, got {pair!r}"
    return None


_EXPRESSION_CODES = frozenset(int(e) for e in Expression)


def _zero3() -> npt.NDArray[np.float64]:
    return np.zeros(3)


@dataclass(frozen=True)
class HandState:
    """The tracked human hand (the paper's moving obstacle) at time ``t``.

    Attributes:
        t: Time stamp of the measurement [s].
        position: Hand centre in the world frame, :math:`P_{ot}` [m], shape (3,).
        velocity: Hand velocity in the world frame, :math:`v_o` [m/s], shape (3,).
        predicted_position: The paper's :math:`P_{pre}` [m], or ``None`` when no
            prediction is made (plain SDAPF, or no turn).
        predicted_velocity: The paper's :math:`V_{pre}` [m/s], or ``None``.
    """

    t: float
    position: npt.NDArray[np.float64] = field(default_factory=_zero3)
    velocity: npt.NDArray[np.float64] = field(default_factory=_zero3)
    predicted_position: npt.NDArray[np.float64] | None = None
    predicted_velocity: npt.NDArray[np.float64] | None = None
