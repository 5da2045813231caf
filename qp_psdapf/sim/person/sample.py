"""The person's true state at one instant, and what the closed loop can move.

A :class:`Person` is a pure function of time: :meth:`Person.sample` returns the
true state at ``t`` as a :class:`PersonSample`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from ...human.state import Expression

FloatArray = npt.NDArray[np.float64]


def read_only(values: Sequence[float]) -> FloatArray:
    """A read-only float array of ``values`` (shared safely between samples).

    Args:
        values: The numbers (any unit: they are copied as given).

    Returns:
        The array, ``writeable`` off.
    """
    a = np.array(values, dtype=float)
    a.flags.writeable = False
    return a


_ZERO3 = read_only((0.0, 0.0, 0.0))
_IDENTITY_QUAT = read_only((1.0, 0.0, 0.0, 0.0))


class PersonSample(NamedTuple):
    """The person's true state at one instant (world frame, SI units).

    Attributes:
        t: Time [s].
        hand: Hand centre [m], shape (3,).
        elbow: Elbow [m], shape (3,).
        head: Head centre [m], shape (3,).
        head_quat: Orientation (w, x, y, z) of the ``human_head`` mocap body; its
            local +x is where the face points, shape (4,).
        expression: The true (scripted) expression.
        attentive: False while the combined head/gaze turn is at or past the
            attention threshold (default 22°), else True.
        turn_angle: True signed horizontal turn of the gaze (head plus eyes) [rad],
            + = the person's left, as :mod:`qp_psdapf.human.attention` reports it.
        gaze_angle: True ``(gaze_angle_x, gaze_angle_y)`` in OpenFace's convention
            [rad] (x + = the person's left, y + = down), shape (2,).
        head_rotation: True ``(pose_Rx, pose_Ry, pose_Rz)`` = (pitch, yaw, roll) in
            OpenFace's convention [rad] (yaw + = the person's right, pitch + =
            down), shape (3,).
        hand_velocity: True hand velocity [m/s], shape (3,).
        hand_quat: Orientation (w, x, y, z) of the ``human_hand`` mocap body, whose
            local +x runs along the forearm from the hand to the elbow, shape (4,).
        second_hand: A second hand's centre [m], shape (3,), or ``None`` (one hand).
    """

    t: float
    hand: FloatArray
    elbow: FloatArray
    head: FloatArray
    head_quat: FloatArray
    expression: Expression
    attentive: bool
    turn_angle: float
    gaze_angle: FloatArray
    head_rotation: FloatArray
    hand_velocity: FloatArray = _ZERO3
    hand_quat: FloatArray = _IDENTITY_QUAT
    second_hand: FloatArray | None = None


class Person(Protocol):
    """Anything the closed-loop runner can move: a pure function of time.

    Attributes:
        duration: Length of the scripted or recorded behaviour [s]; sampling past
            it is allowed (the person holds still).
    """

    duration: float

    def sample(self, t: float) -> PersonSample:
        """The true state at time ``t`` [s]."""
        ...


__all__ = ["FloatArray", "Person", "PersonSample", "read_only"]
