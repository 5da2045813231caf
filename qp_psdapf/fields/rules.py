r"""The speed and step-size rules (paper, Sec. IV-A and IV-B).

SDAPF's adaptive step (Eq. S), and P-SDAPF's psychological rules: the velocity
rule literally as printed (:func:`psdapf_velocity`), the safe reading of it on the
speed that the planners use (:func:`psdapf_speed`), and the step-size rule
(:func:`psdapf_step_size`). Distances and steps in [m], speeds in [m/s], angles
in [rad]; each rule advances one period (the caller scales per-second rates).

:func:`psdapf_speed` and :func:`psdapf_step_size` take a float fast path for
plain scalar inputs; both paths compute each rule with one formula, given the
float or the numpy ``max`` and ``min``. :func:`speed_rule` and :func:`step_rule` are also
numba-compiled, by :mod:`qp_psdapf.qp.compiled_rules` for the controller's tick.
"""

from __future__ import annotations

import numpy as np

from ..core.exceptions import ConfigError
from .vectors import (
    ARRAY_MAX,
    ARRAY_MIN,
    FLOAT_MAX,
    FLOAT_MIN,
    HALF_PI,
    ArrayLike,
    Bound,
    FloatArray,
    Real,
    as_floats,
    finite_scalars,
    norm,
)


def _per_item(a: ArrayLike, like: FloatArray) -> FloatArray:
    """Broadcast a per-item scalar (...) against ``like``, which may be (..., 3)."""
    arr = np.asarray(a, dtype=float)
    if arr.ndim and like.ndim == arr.ndim + 1:
        return arr[..., None]
    return arr


def sdapf_step_size(
    p: ArrayLike,
    p_rate: ArrayLike,
    v_robot: ArrayLike,
    dt_m: float,
    d0: float,
    p_d: float,
    goal_distance: ArrayLike,
) -> FloatArray:
    r"""Adaptive step size of SDAPF (paper, Eq. S).

    .. math::

        S = \begin{cases}
            |v_r| \, \Delta t_m & P(X_t, X_{ot}) > p_d,\ \nabla P \le 0 \\
            d_0 & P(X_t, X_{ot}) \le p_d \\
            \text{toGoal} & P(X_t, X_{ot}) > p_d,\ \nabla P > 0
        \end{cases}

    "toGoal" (the goal becomes the next point) is returned as the step that
    reaches it, ``goal_distance``. At ``p == p_d`` the step is ``d0``; a distance
    that neither grows nor shrinks (``p_rate == 0``) counts as closing.

    Args:
        p: Distance end effector to obstacle :math:`P(X_t, X_{ot})` [m], shape (...).
        p_rate: Its time derivative :math:`\nabla P` [m/s], shape (...).
        v_robot: End-effector velocity :math:`v_r`, shape (..., 3) [m/s].
        dt_m: The time :math:`\Delta t_m` the arm may move freely outside :math:`p_d` [s] (> 0).
        d0: The initial (near-obstacle) step size :math:`d_0` [m] (> 0).
        p_d: Distance below which the step is :math:`d_0` [m] (> 0; the paper asks
            :math:`p_d \ge p_{max}`).
        goal_distance: Distance from the end effector to the goal [m], shape (...).

    Returns:
        :math:`S` [m], shape (...).

    Raises:
        ConfigError: If ``dt_m``, ``d0`` or ``p_d`` is not positive (a ``ValueError``).
    """
    if not (dt_m > 0.0 and d0 > 0.0 and p_d > 0.0):
        raise ConfigError(f"sdapf_step_size: need dt_m, d0, p_d > 0, got {dt_m!r}, {d0!r}, {p_d!r}")
    p = as_floats(p)
    moving = norm(as_floats(v_robot)) * dt_m
    far = np.where(as_floats(p_rate) > 0.0, as_floats(goal_distance), moving)
    return np.asarray(np.where(p <= p_d, d0, far))


def psdapf_velocity(
    v_t: ArrayLike,
    turn_direction: ArrayLike,
    v_max: float,
    a_h: ArrayLike,
    e_x: ArrayLike,
    v_b: ArrayLike,
    h: ArrayLike,
) -> FloatArray:
    r"""The robot's next velocity from expression and attention, literally (paper, Eqs. V_p, V_t+1).

    .. math::

        V_p &= V_t + (P_t - P_{t-1}) \, V_{max} \, A_h / \tfrac{\pi}{2} \\
        V_{t+1} &= (1 - H)(V_t - E_x V_b) + H \, V_p

    :math:`V_t` may be a 3-vector (the paper's reading) or a speed; ``turn_direction``
    (the paper's :math:`P_t - P_{t-1}`) and ``v_b`` broadcast against it: a
    scalar ``v_b`` is subtracted from every component of a vector :math:`V_t`,
    as printed. With :math:`E_x = H = 0` it returns :math:`V_t` unchanged.

    Warning:
        As printed, a turn whose direction agrees with :math:`V_t` *speeds the robot
        up*, the speed never recovers once reduced, and with :math:`H = 1` the
        expression term is dropped (a lost face, :math:`E_x = H = 1, A_h = 0`,
        does not slow the robot). The planners use :func:`psdapf_speed`.

    Args:
        v_t: Current velocity :math:`V_t`, shape (..., 3) [m/s] or speeds (...) [m/s].
        turn_direction: :math:`P_t - P_{t-1}` as a direction, broadcastable to ``v_t``
            (a world-frame vector (..., 3), or a signed scalar for a speed) [-].
        v_max: :math:`V_{max}`, the largest velocity change per period [m/s].
        a_h: Head/gaze turning angle :math:`A_h` [rad], scalar or (...).
        e_x: Expression flag :math:`E_x` (0 normal, 1 abnormal), scalar or (...).
        v_b: Velocity decrement :math:`V_b` per period [m/s], broadcastable to ``v_t``.
        h: Attention flag :math:`H` (1 when head/eyes turned past the threshold),
            scalar or (...).

    Returns:
        :math:`V_{t+1}`, the shape of ``v_t`` broadcast with the other inputs [m/s].
    """
    v = as_floats(v_t)
    a = _per_item(a_h, v)
    ex = _per_item(e_x, v)
    hh = _per_item(h, v)
    v_p = v + as_floats(turn_direction) * v_max * a / HALF_PI
    return np.asarray((1.0 - hh) * (v - ex * as_floats(v_b)) + hh * v_p)


def speed_rule(
    speed: Real,
    recover: Real,
    rates: tuple[Real, Real, Real, float, float],
    bounds: tuple[float, float],
    maximum: Bound[Real],
    minimum: Bound[Real],
) -> Real:
    """:func:`psdapf_speed` from ``rates = (e_x, h, a_h, v_max, v_b)``, for floats or arrays."""
    e_x, h, a_h, v_max, v_b = rates
    slow = maximum(e_x * v_b, h * v_max * abs(a_h) / HALF_PI)
    return minimum(maximum(speed - slow + recover, bounds[0]), bounds[1])


def speed_update(
    speed: float,
    v_max: float,
    a_h: float,
    e_x: float,
    v_b: float,
    h: float,
    speed_min: float,
    speed_max: float,
    v_up: float,
) -> float:
    """:func:`psdapf_speed` for finite floats, without its argument checks (its float path).

    For a caller that checked the rates once (a rule stepped every tick); the arguments
    are those of :func:`psdapf_speed` [m/s, rad, -].
    """
    recover = v_up if (e_x == 0.0 and h == 0.0) else 0.0
    rates = (e_x, h, a_h, v_max, v_b)
    return speed_rule(speed, recover, rates, (speed_min, speed_max), FLOAT_MAX, FLOAT_MIN)


def psdapf_speed(
    speed: ArrayLike,
    v_max: float,
    a_h: ArrayLike,
    e_x: ArrayLike,
    v_b: float,
    h: ArrayLike,
    *,
    speed_min: float = 0.0,
    speed_max: float = np.inf,
    v_up: float = 0.0,
) -> FloatArray:
    r"""Safe reading of the P-SDAPF velocity rule, on the speed (used by the planners).

    .. math::

        s_{t+1} = \operatorname{clip}\Big(s_t
            - \max\big(E_x V_b,\ H \, V_{max} |A_h| / \tfrac{\pi}{2}\big)
            + [E_x = 0 \wedge H = 0]\, V_{up},\ s_{min},\ s_{max}\Big)

    Differences from :func:`psdapf_velocity`, each a reading of the paper's text
    ("robot's velocity and step-size need to be reduced"; "velocity ... return[s]
    to normal values when detected facial expressions is normal"):
    the turn always slows (its magnitude is used, never its sign); under
    :math:`H = 1` the larger of the two decrements applies instead of dropping the
    expression term; a normal, attentive face recovers by :math:`V_{up}` per
    period; the speed stays in :math:`[s_{min}, s_{max}]`. The direction of
    motion comes from the field, not from this rule.

    Args:
        speed: Current speed :math:`s_t = |V_t|` [m/s], scalar or (...).
        v_max: :math:`V_{max}`, the largest speed change a turn causes per period [m/s] (>= 0).
        a_h: Head/gaze turning angle :math:`A_h` [rad], scalar or (...).
        e_x: Expression flag :math:`E_x` in [0, 1], scalar or (...).
        v_b: Speed decrement :math:`V_b` per period for an abnormal face [m/s] (>= 0).
        h: Attention flag :math:`H` in [0, 1], scalar or (...).
        speed_min: Lowest speed the rule may reach [m/s] (>= 0).
        speed_max: Highest speed (the nominal speed) [m/s] (>= ``speed_min``).
        v_up: Speed increment per period while the face is normal and attentive [m/s] (>= 0).

    Returns:
        :math:`s_{t+1}` [m/s], in ``[speed_min, speed_max]``.

    Raises:
        ConfigError: On negative rates or ``speed_min > speed_max`` (a ``ValueError``).
    """
    if not (v_max >= 0.0 and v_b >= 0.0 and v_up >= 0.0 and 0.0 <= speed_min <= speed_max):
        raise ConfigError(
            "psdapf_speed: need v_max, v_b, v_up >= 0 and 0 <= speed_min <= speed_max"
        )
    bounds = (speed_min, speed_max)
    if finite_scalars(speed, a_h, e_x, h):
        floats = float(speed), float(a_h), float(e_x), float(h)  # type: ignore[arg-type]
        s, a, ex_f, h_f = floats
        return np.asarray(speed_update(s, v_max, a, ex_f, v_b, h_f, speed_min, speed_max, v_up))
    ex, hh = as_floats(e_x), as_floats(h)
    recover = v_up * ((ex == 0.0) & (hh == 0.0))
    rates = (ex, hh, as_floats(a_h), v_max, v_b)
    return np.asarray(speed_rule(as_floats(speed), recover, rates, bounds, ARRAY_MAX, ARRAY_MIN))


def step_rule(
    step: Real,
    shrink: Real,
    bounds: tuple[float, float],
    changes: tuple[float, float],
    maximum: Bound[Real],
    minimum: Bound[Real],
) -> Real:
    """:func:`psdapf_step_size` with ``shrink`` 1 or 0, ``changes = (decrement, increment)``."""
    decrement, increment = changes
    s = step + increment - (increment + decrement) * shrink
    return minimum(maximum(s, bounds[0]), bounds[1])


def step_update(
    step: float,
    abnormal: bool,
    step_min: float,
    step_max: float,
    decrement: float,
    increment: float,
) -> float:
    """:func:`psdapf_step_size` for a finite float and a flag, without its checks (its float path).

    The arguments are those of :func:`psdapf_step_size` [m].
    """
    shrink = 1.0 if abnormal else 0.0
    bounds, changes = (step_min, step_max), (decrement, increment)
    return step_rule(step, shrink, bounds, changes, FLOAT_MAX, FLOAT_MIN)


def psdapf_step_size(
    step: ArrayLike,
    abnormal: ArrayLike,
    step_min: float,
    step_max: float,
    decrement: float,
    increment: float,
) -> FloatArray:
    r"""One period of the P-SDAPF step-size rule (paper, Sec. IV-B).

    .. math::

        S_{t+1} = \begin{cases}
            \max(S_t - \Delta S_-,\ S_{min}) & \text{abnormal face or attention flag} \\
            \min(S_t + \Delta S_+,\ S_{max}) & \text{otherwise}
        \end{cases}

    The step starts at :math:`S_{max}` (the caller's initial value), shrinks each
    period while the face is abnormal or the head/gaze is past the threshold, down
    to :math:`S_{min}` (0.02 in the paper), and grows back each period when
    normal. The result is always in :math:`[S_{min}, S_{max}]`, even for a
    ``step`` outside it.

    Args:
        step: Current step size :math:`S_t` [m], scalar or (...).
        abnormal: Whether to shrink (``FaceState.abnormal``), scalar or (...).
        step_min: Floor :math:`S_{min}` [m] (> 0).
        step_max: Ceiling :math:`S_{max}` [m] (>= ``step_min``).
        decrement: Shrink per period :math:`\Delta S_-` [m] (>= 0).
        increment: Growth per period :math:`\Delta S_+` [m] (>= 0).

    Returns:
        :math:`S_{t+1}` [m].

    Raises:
        ConfigError: Unless ``0 < step_min <= step_max`` and the increments are >= 0
            (a ``ValueError``).
    """
    if not (0.0 < step_min <= step_max and decrement >= 0.0 and increment >= 0.0):
        raise ConfigError(
            "psdapf_step_size: need 0 < step_min <= step_max and decrement, increment >= 0, "
            f"got {step_min!r}, {step_max!r}, {decrement!r}, {increment!r}"
        )
    if isinstance(abnormal, (bool, int)) and finite_scalars(step):
        step_f = float(step)
        return np.asarray(
            step_update(step_f, bool(abnormal), step_min, step_max, decrement, increment)
        )
    bounds, changes = (step_min, step_max), (decrement, increment)
    shrink = as_floats(np.asarray(abnormal, dtype=bool))
    return np.asarray(step_rule(as_floats(step), shrink, bounds, changes, ARRAY_MAX, ARRAY_MIN))


__all__ = [
    "psdapf_speed",
    "psdapf_step_size",
    "psdapf_velocity",
    "sdapf_step_size",
    "speed_rule",
    "speed_update",
    "step_rule",
    "step_update",
]
