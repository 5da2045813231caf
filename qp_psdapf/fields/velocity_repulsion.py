r"""The velocity repulsive force of SDAPF and its factors (paper, Sec. IV-A).

The distance influence factor :math:`f_d` (with its scale :math:`\eta`), the
speed influence factor :math:`k_v`, and the velocity repulsive force
:math:`F_{rev}` they weight: literally as printed, and the safe form that keeps
the printed magnitude but always points away from the obstacle (the one the
planners and the controller use). Positions in [m], velocities in [m/s].

:func:`velocity_repulsive_force_safe` takes a float fast path for single finite
points (:func:`velocity_repulsion_point`); it shares the formulas of
:math:`\eta` and :math:`f_d` with the batch path.
"""

from __future__ import annotations

import numpy as np

from ..core.exceptions import ConfigError
from .vectors import (
    ARRAY_MAX,
    DISTANCE_EPS,
    FLOAT_MAX,
    ArrayLike,
    Bound,
    FloatArray,
    IntArray,
    Point3,
    Real,
    as_floats,
    col,
    dot,
    finite_scalars,
    norm,
    norm3,
    point3,
    unit,
    unit3,
)


def _scale(p_min: Real, p_max: Real) -> Real:
    r""":math:`\eta = p_{max} p_{min} / (p_{max} - p_{min})` [m], for floats or arrays."""
    return p_max * p_min / (p_max - p_min)


def _influence(p: Real, eta: Real, p_max: float, eps: float, maximum: Bound[Real]) -> Real:
    r""":math:`f_d` [-] of distances ``p`` [m], floored at ``eps``, for floats or arrays."""
    # 1/p - 1/p_max is negative exactly when p > p_max (division is monotone), so the
    # clamp at 0 is the "otherwise 0" branch; np.maximum also propagates NaN.
    return maximum(eta * (1.0 / maximum(p, eps) - 1.0 / p_max), 0.0)


def distance_scale(p_min: ArrayLike, p_max: ArrayLike) -> FloatArray:
    r"""Distance scale factor of the distance influence factor (paper, Eq. eta).

    .. math::

        \eta = \frac{p_{max} \, p_{min}}{p_{max} - p_{min}}

    It normalises :func:`distance_factor` to 1 at :math:`p = p_{min}`.

    Args:
        p_min: Minimum influence radius of the moving obstacle :math:`p_{min}` [m] (> 0).
        p_max: Maximum influence radius :math:`p_{max}` [m] (> ``p_min``).

    Returns:
        :math:`\eta` [m].

    Raises:
        ConfigError: Unless ``0 < p_min < p_max`` (a ``ValueError``).
    """
    if isinstance(p_min, float | int) and isinstance(p_max, float | int):
        ok = 0.0 < p_min < p_max
    else:
        ok = bool(np.all((as_floats(p_min) > 0.0) & (as_floats(p_max) > as_floats(p_min))))
    if not ok:
        raise ConfigError(
            f"distance_scale: need 0 < p_min < p_max, got p_min={p_min!r}, p_max={p_max!r}"
        )
    return np.asarray(_scale(as_floats(p_min), as_floats(p_max)))


def distance_factor(
    p: ArrayLike, p_min: float, p_max: float, *, eps: float = DISTANCE_EPS
) -> FloatArray:
    r"""Distance influence factor :math:`f_d` (paper, Eq. f_d).

    .. math::

        f_d = \begin{cases}
            \eta \left(\frac{1}{p} - \frac{1}{p_{max}}\right) & p \le p_{max} \\
            0 & \text{otherwise}
        \end{cases}

    It is 0 at :math:`p = p_{max}` (so continuous there), 1 at :math:`p = p_{min}`,
    greater than 1 inside :math:`p_{min}`, and non-increasing in :math:`p`.

    Args:
        p: Robot-obstacle distance :math:`p(X)` [m], any shape. Values below ``eps``
            (including 0 and negative values) are taken as ``eps``; NaN propagates.
        p_min: Minimum influence radius :math:`p_{min}` [m].
        p_max: Maximum influence radius :math:`p_{max}` [m].
        eps: Distance floor [m], see :data:`~qp_psdapf.fields.DISTANCE_EPS`.

    Returns:
        :math:`f_d` [-], the shape of ``p``; finite for finite ``p``.

    Raises:
        ConfigError: Unless ``0 < p_min < p_max`` (a ``ValueError``).
    """
    eta = distance_scale(p_min, p_max)
    return np.asarray(_influence(as_floats(p), eta, p_max, eps, ARRAY_MAX))


def speed_factor(v_obstacle: ArrayLike, v_robot: ArrayLike, gamma: float) -> IntArray:
    r"""Speed influence factor :math:`k_v` (paper, Eq. k_v).

    .. math::

        k_v = \operatorname{sgn}(\gamma \, |v_o| - |v_r|)

    With :math:`\operatorname{sgn}(0) = 0`, so equal (or both zero) speeds give
    :math:`k_v = 0`, which :func:`velocity_repulsive_force` treats like a slow
    obstacle (:math:`k_v \le 0`).

    Args:
        v_obstacle: Obstacle velocity :math:`v_o`, shape (..., 3) [m/s], finite.
        v_robot: Robot (end-effector) velocity :math:`v_r`, shape (..., 3) [m/s], finite.
        gamma: Speed scale factor :math:`\gamma` [-] (>= 0).

    Returns:
        :math:`k_v` in {-1, 0, 1}, integer array of shape (...).

    Raises:
        ConfigError: If ``gamma`` is negative (a ``ValueError``).
    """
    if not (gamma >= 0.0):
        raise ConfigError(f"speed_factor: gamma must be >= 0, got {gamma!r}")
    s = gamma * norm(as_floats(v_obstacle)) - norm(as_floats(v_robot))
    return np.sign(s).astype(np.int64)


def _velocity_repulsion_terms(
    x_robot: ArrayLike,
    v_robot: ArrayLike,
    x_obstacle: ArrayLike,
    v_obstacle: ArrayLike,
    p_min: float,
    p_max: float,
    gamma: float,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    r"""The parts of :math:`F_{rev}` both forms use, for stacks: ``(d, p, weight, branch)``.

    :math:`d = X_o - X_r` (..., 3) [m], :math:`p = |d|` (...) [m], ``weight`` is
    :math:`f_d` where the robot closes on the obstacle and 0 elsewhere (...) [-],
    ``branch`` is :math:`v_r - v_o` (:math:`k_v \le 0`) or :math:`v_r + v_o`
    (:math:`k_v > 0`) (..., 3) [m/s]. Raises ``ConfigError`` on invalid radii or ``gamma``.
    """
    x_r, v_r = as_floats(x_robot), as_floats(v_robot)
    x_o, v_o = as_floats(x_obstacle), as_floats(v_obstacle)
    d = np.asarray(x_o - x_r)
    p = norm(d)
    f_d = distance_factor(p, p_min, p_max)
    k_v = speed_factor(v_o, v_r, gamma)
    sign = 2.0 * (k_v > 0) - 1.0  # +1: v_r + v_o (fast obstacle), -1: v_r - v_o
    branch = np.asarray(v_r + col(sign) * v_o)
    # alpha in (-pi/2, pi/2) <=> cos(alpha) > 0 <=> the robot closes on the obstacle;
    # f_d > 0 needs no test: a zero f_d zeroes the product.
    closing = dot(v_r - v_o, d) > 0.0
    return d, p, np.asarray(f_d * closing), branch


def velocity_repulsion_point(
    x_robot: ArrayLike,
    v_robot: ArrayLike,
    x_obstacle: ArrayLike,
    v_obstacle: ArrayLike,
    p_min: float,
    p_max: float,
    gamma: float,
) -> tuple[Point3, float, float, float] | None:
    r""":func:`_velocity_repulsion_terms` for one finite point of each, in floats.

    Args:
        x_robot: End-effector position :math:`X_r`, a 3-vector [m].
        v_robot: End-effector velocity :math:`v_r`, a 3-vector [m/s].
        x_obstacle: Obstacle position :math:`X_o`, a 3-vector [m].
        v_obstacle: Obstacle velocity :math:`v_o`, a 3-vector [m/s].
        p_min: Minimum influence radius :math:`p_{min}` [m].
        p_max: Maximum influence radius :math:`p_{max}` [m].
        gamma: Speed scale factor :math:`\gamma` [-].

    Returns:
        ``(d, p, weight, |branch|)`` as :func:`_velocity_repulsion_terms` gives them,
        with the branch velocity's length [m/s] in place of the branch; ``None`` when
        the inputs are not single finite points or the parameters are invalid (the
        batch path then raises the error).
    """
    xr, vr, xo, vo = point3(x_robot), point3(v_robot), point3(x_obstacle), point3(v_obstacle)
    if xr is None or vr is None or xo is None or vo is None:
        return None
    if not (finite_scalars(p_min, p_max, gamma) and 0.0 < p_min < p_max and gamma >= 0.0):
        return None
    dx, dy, dz = xo[0] - xr[0], xo[1] - xr[1], xo[2] - xr[2]
    p = norm3(dx, dy, dz)
    f_d = _influence(p, _scale(p_min, p_max), p_max, DISTANCE_EPS, FLOAT_MAX)
    s = gamma * norm3(*vo) - norm3(*vr)
    sign = 1.0 if s > 0.0 else -1.0
    bx, by, bz = vr[0] + sign * vo[0], vr[1] + sign * vo[1], vr[2] + sign * vo[2]
    closing = (vr[0] - vo[0]) * dx + (vr[1] - vo[1]) * dy + (vr[2] - vo[2]) * dz > 0.0
    weight = f_d if closing else 0.0
    return (dx, dy, dz), p, weight, norm3(bx, by, bz)


def _check_gain(caller: str, k_ro: float) -> None:
    if not (k_ro >= 0.0):
        raise ConfigError(f"{caller}: k_ro must be >= 0, got {k_ro!r}")


def velocity_repulsive_force(
    x_robot: ArrayLike,
    v_robot: ArrayLike,
    x_obstacle: ArrayLike,
    v_obstacle: ArrayLike,
    k_ro: float,
    p_min: float,
    p_max: float,
    gamma: float,
) -> FloatArray:
    r"""Velocity repulsive force :math:`F_{rev}`, literally as printed (paper, Eq. F_rev).

    .. math::

        F_{rev} = \begin{cases}
            k_{ro} f_d \, (v_r - v_o) & k_v \le 0,\ f_d > 0,\ |\alpha| < \frac{\pi}{2} \\
            k_{ro} f_d \, (v_r + v_o) & k_v > 0,\ f_d > 0,\ |\alpha| < \frac{\pi}{2} \\
            0 & \text{otherwise}
        \end{cases}

    with :math:`p = |X_o - X_r|` in :math:`f_d` and :math:`\alpha` the angle between
    :math:`v_r - v_o` and :math:`X_o - X_r` (strictly inside the interval: a zero
    relative velocity, or one perpendicular to the line of centres, gives zero).

    Warning:
        Added to the net force :math:`F = F_{att} + F_{rep} + F_{rev}` as printed,
        the :math:`k_v \le 0` branch points along the closing relative velocity,
        i.e. *towards* the obstacle, and the :math:`k_v > 0` branch has no fixed
        sign. The planners and the controller use
        :func:`velocity_repulsive_force_safe`; this literal form is kept for
        comparison and tests.

    Args:
        x_robot: End-effector position :math:`X_r`, shape (..., 3) [m].
        v_robot: End-effector velocity :math:`v_r`, shape (..., 3) [m/s].
        x_obstacle: Obstacle (hand) position :math:`X_o`, shape (..., 3) [m].
        v_obstacle: Obstacle velocity :math:`v_o`, shape (..., 3) [m/s].
        k_ro: Scale factor :math:`k_{ro}` [force·s/m] (>= 0).
        p_min: Minimum influence radius :math:`p_{min}` [m].
        p_max: Maximum influence radius :math:`p_{max}` [m].
        gamma: Speed scale factor :math:`\gamma` [-].

    Returns:
        :math:`F_{rev}`, shape (..., 3) [force].

    Raises:
        ConfigError: On invalid radii, negative ``gamma`` or negative ``k_ro``
            (a ``ValueError``).
    """
    _check_gain("velocity_repulsive_force", k_ro)
    _, _, weight, branch = _velocity_repulsion_terms(
        x_robot, v_robot, x_obstacle, v_obstacle, p_min, p_max, gamma
    )
    return np.asarray(col(k_ro * weight) * branch)


def velocity_repulsive_force_safe(
    x_robot: ArrayLike,
    v_robot: ArrayLike,
    x_obstacle: ArrayLike,
    v_obstacle: ArrayLike,
    k_ro: float,
    p_min: float,
    p_max: float,
    gamma: float,
) -> FloatArray:
    r"""Velocity repulsive force with the literal magnitude, always pointing away.

    .. math::

        F_{rev}^{safe} = -\,|F_{rev}| \, \frac{X_o - X_r}{|X_o - X_r|}

    Same activation (:math:`f_d > 0` and the robot closing on the obstacle) and
    the same magnitude :math:`k_{ro} f_d |v_r \mp v_o|` as
    :func:`velocity_repulsive_force` (so :math:`k_v` keeps its role), but the
    direction is fixed to the away direction along the line of centres. Hence
    :math:`F_{rev}^{safe} \cdot (X_o - X_r) \le 0` always: the term can only
    push the end effector away from the hand. This is the form the planners and
    the controller use (``docs/interpretation.md``, F_rev).

    Args:
        x_robot: End-effector position :math:`X_r`, shape (..., 3) [m].
        v_robot: End-effector velocity :math:`v_r`, shape (..., 3) [m/s].
        x_obstacle: Obstacle (hand) position :math:`X_o`, shape (..., 3) [m].
        v_obstacle: Obstacle velocity :math:`v_o`, shape (..., 3) [m/s].
        k_ro: Scale factor :math:`k_{ro}` [force·s/m] (>= 0).
        p_min: Minimum influence radius :math:`p_{min}` [m].
        p_max: Maximum influence radius :math:`p_{max}` [m].
        gamma: Speed scale factor :math:`\gamma` [-].

    Returns:
        :math:`F_{rev}^{safe}`, shape (..., 3) [force].

    Raises:
        ConfigError: On invalid radii, negative ``gamma`` or negative ``k_ro``
            (a ``ValueError``).
    """
    _check_gain("velocity_repulsive_force_safe", k_ro)
    fast = velocity_repulsion_point(x_robot, v_robot, x_obstacle, v_obstacle, p_min, p_max, gamma)
    if fast is not None:
        (dx, dy, dz), p_f, weight_f, branch_norm = fast
        scale = -k_ro * weight_f * branch_norm
        ux, uy, uz = unit3(dx, dy, dz, p_f)
        return np.array([scale * ux, scale * uy, scale * uz])
    d, p, weight, branch = _velocity_repulsion_terms(
        x_robot, v_robot, x_obstacle, v_obstacle, p_min, p_max, gamma
    )
    # The activation needs the robot to be closing, so p > 0 wherever weight > 0.
    return np.asarray(col(-k_ro * weight * norm(branch)) * unit(d, p))


__all__ = [
    "distance_factor",
    "distance_scale",
    "speed_factor",
    "velocity_repulsion_point",
    "velocity_repulsive_force",
    "velocity_repulsive_force_safe",
]
