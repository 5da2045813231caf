r"""Attention and hand-motion prediction (paper, Sec. III-C).

The turning angle :math:`A_t` of the head or eyes from a raw OpenFace reading,
and the predicted hand position :math:`P_{pre}` and velocity :math:`V_{pre}` that
a turn implies. Angles are in [rad], positions in [m], velocities in [m/s].
"""

from __future__ import annotations

import numpy as np

from ..core.exceptions import ConfigError
from .vectors import HALF_PI, ArrayLike, FloatArray, col


def turning_angle(value: ArrayLike, center: ArrayLike, max_value: ArrayLike) -> FloatArray:
    r"""Turning angle of the head or eyes (paper, Sec. III-C, Eq. A_t).

    .. math::

        A_t = \frac{P_t[0] - P_c}{P_{max}} \frac{\pi}{2}

    Args:
        value: The raw OpenFace reading :math:`P_t[0]` (gaze angle or head rotation) [rad].
        center: Its calibrated centre value :math:`P_c` [rad].
        max_value: Its calibrated maximum :math:`P_{max}` (the reading at a quarter
            turn) [rad]; must be non-zero.

    Returns:
        The turning angle :math:`A_t` [rad], the shape of the broadcast inputs.

    Raises:
        ConfigError: If ``max_value`` is zero anywhere (a ``ValueError``).
    """
    value = np.asarray(value, dtype=float)
    max_value = np.asarray(max_value, dtype=float)
    if np.any(max_value == 0.0):
        raise ConfigError("turning_angle: max_value (P_max) must be non-zero")
    return np.asarray((value - np.asarray(center, dtype=float)) / max_value * HALF_PI)


def predicted_hand_position(
    p_hand: ArrayLike, turn_direction: ArrayLike, p_max: float, a_h: ArrayLike
) -> FloatArray:
    r"""Predicted hand position from a head/gaze turn (paper, Eq. P_pre).

    .. math::

        P_{pre} = P_{ot} + (P_t - P_{t-1}) \, P_{max} \, A_h / \tfrac{\pi}{2}

    The paper's :math:`P_t - P_{t-1}` is a difference of head/gaze poses [rad];
    it is used here only for its direction, mapped into the world frame by the
    caller, so the displacement has length :math:`P_{max} A_h / (\pi/2)` [m]
    (see ``docs/interpretation.md``).

    Args:
        p_hand: Current hand position :math:`P_{ot}`, shape (..., 3) [m].
        turn_direction: World-frame direction the turn points the hand to,
            :math:`P_t - P_{t-1}` mapped into the world (a unit vector, or zero for
            no turn), shape (..., 3) [-].
        p_max: Maximum arm displacement for a quarter turn, :math:`P_{max}` [m].
        a_h: Turning angle of head and gaze, :math:`A_h` [rad] (its magnitude is
            used with the direction carried by ``turn_direction``); a scalar or
            shape (...).

    Returns:
        :math:`P_{pre}`, shape (..., 3) [m].
    """
    p_hand = np.asarray(p_hand, dtype=float)
    turn = np.asarray(turn_direction, dtype=float)
    a = col(np.asarray(a_h, dtype=float))
    return np.asarray(p_hand + turn * p_max * a / HALF_PI)


def predicted_hand_velocity(p_pre: ArrayLike, p_hand: ArrayLike, dt: float) -> FloatArray:
    r"""Predicted hand velocity (paper, Eq. V_pre).

    .. math::

        V_{pre} = \frac{P_{pre} - P_{ot}}{\Delta t}

    Args:
        p_pre: Predicted hand position, shape (..., 3) [m].
        p_hand: Current hand position, shape (..., 3) [m].
        dt: The time :math:`\Delta t` over which the move is expected [s] (> 0).
            The paper calls it "the cycle of program execution"; with a 10 ms
            control tick that would give metres per second for centimetres of
            displacement, so callers should pass the expected duration of the
            hand's move instead (``docs/interpretation.md``).

    Returns:
        :math:`V_{pre}`, shape (..., 3) [m/s].

    Raises:
        ConfigError: If ``dt`` is not positive (a ``ValueError``).
    """
    if not dt > 0.0:
        raise ConfigError(f"predicted_hand_velocity: dt must be > 0, got {dt!r}")
    return np.asarray((np.asarray(p_pre, dtype=float) - np.asarray(p_hand, dtype=float)) / dt)


__all__ = ["predicted_hand_position", "predicted_hand_velocity", "turning_angle"]
