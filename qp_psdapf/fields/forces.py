r"""The position fields of SDAPF and of the plain APF (paper, Sec. IV-A and IV-C).

The attractive force :math:`F_{att}`, Khatib's classic repulsion (the paper's APF
baseline), and the goal-aware repulsive force :math:`F_{rep}` of SDAPF: its two
terms, their sum, and the printed element-wise vector power kept for reference.
Positions in [m]; forces in the field's own units.

:func:`repulsive_force_terms` takes a float fast path for single finite points
(:func:`repulsive_terms_point`); both paths compute the terms' magnitudes with
one formula.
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
    Real,
    as_floats,
    col,
    finite_scalars,
    norm,
    norm3,
    point3,
    unit,
    unit3,
)


def attractive_force(x: ArrayLike, x_goal: ArrayLike, k_att: float) -> FloatArray:
    r"""Attractive force towards the goal (paper, Eq. F, the :math:`F_{att}` term).

    .. math::

        F_{att} = k_{att} \, (X_g - X)

    Args:
        x: End-effector position :math:`X`, shape (..., 3) [m].
        x_goal: Goal position :math:`X_g`, shape (..., 3) [m].
        k_att: Attractive gain :math:`k_{att}` [force/m].

    Returns:
        :math:`F_{att}`, shape (..., 3) [force].
    """
    return np.asarray(k_att * (as_floats(x_goal) - as_floats(x)))


def _excess(p: Real, p0: float, eps: float, maximum: Bound[Real]) -> tuple[Real, Real]:
    r"""``(1 / p, 1/p - 1/p_0)`` [1/m], ``p`` floored at ``eps`` and the excess at 0."""
    inv_p = 1.0 / maximum(p, eps)
    return inv_p, maximum(inv_p - 1.0 / p0, 0.0)  # the excess is 0 exactly when p >= p0


def _repulsive_magnitudes(
    p: Real, rho: Real, k_rep: float, p0: float, n: float, eps: float, maximum: Bound[Real]
) -> tuple[Real, Real]:
    r""":math:`|F_{rep1}|, |F_{rep2}|` [force] from :math:`p` and :math:`\rho_g` [m]."""
    inv_p, a = _excess(p, p0, eps, maximum)
    # Magnitudes use the floored distances, directions the exact unit vectors.
    f1 = k_rep * a * rho**n * inv_p * inv_p
    f2 = 0.5 * n * k_rep * a * a * maximum(rho, eps) ** (n - 1.0)
    return f1, f2


def classic_repulsive_force(
    x: ArrayLike, x_obstacle: ArrayLike, k_rep: float, p0: float, *, eps: float = DISTANCE_EPS
) -> FloatArray:
    r"""Khatib's repulsive force of the traditional APF (the paper's baseline).

    .. math::

        F_{rep}^{APF} = k_{rep} \left(\frac{1}{p} - \frac{1}{p_0}\right) \frac{1}{p^2}
            \frac{X - X_o}{p}, \quad p = |X - X_o| \le p_0,

    and zero for :math:`p > p_0`.

    Args:
        x: End-effector position :math:`X`, shape (..., 3) [m].
        x_obstacle: Obstacle position :math:`X_o`, shape (..., 3) [m].
        k_rep: Repulsive gain :math:`k_{rep}` [force·m²] (>= 0).
        p0: Influence radius :math:`p_0` [m] (> 0).
        eps: Distance floor [m], see :data:`~qp_psdapf.fields.DISTANCE_EPS`.

    Returns:
        The force, shape (..., 3) [force]; zero at exactly ``x == x_obstacle``
        (no defined direction) and outside ``p0``.

    Raises:
        ConfigError: If ``p0 <= 0`` or ``k_rep < 0`` (a ``ValueError``).
    """
    if not (p0 > 0.0 and k_rep >= 0.0):
        raise ConfigError(
            f"classic_repulsive_force: need p0 > 0, k_rep >= 0, got p0={p0!r}, k_rep={k_rep!r}"
        )
    r = as_floats(x) - as_floats(x_obstacle)
    p = norm(r)
    inv_p, a = _excess(p, p0, eps, ARRAY_MAX)
    return np.asarray(col(k_rep * a * inv_p * inv_p) * unit(r, p))


def repulsive_force_terms(
    x: ArrayLike,
    x_goal: ArrayLike,
    x_obstacle: ArrayLike,
    k_rep: float,
    p0: float,
    n: float,
    *,
    eps: float = DISTANCE_EPS,
) -> tuple[FloatArray, FloatArray]:
    r"""The two terms :math:`F_{rep1}, F_{rep2}` of the repulsive force (paper, Eq. F_rep).

    The printed :math:`(X - X_g)^n` is read as the power of the goal distance
    :math:`\rho_g = |X - X_g|`, each term along a unit vector (Ge and Cui's
    form, which removes the goal-unreachable problem the paper cites):

    .. math::

        F_{rep1} &= k_{rep} \left(\frac{1}{p} - \frac{1}{p_0}\right) \frac{\rho_g^n}{p^2}
            \, \frac{X - X_o}{p} \\
        F_{rep2} &= \frac{n}{2} k_{rep} \left(\frac{1}{p} - \frac{1}{p_0}\right)^2
            \rho_g^{n-1} \, \frac{X_g - X}{\rho_g}

    with :math:`p = |X - X_o|`; both are zero for :math:`p \ge p_0` (continuous at
    :math:`p_0`). :math:`F_{rep1}` points away from the obstacle (strictly, for
    :math:`0 < p < p_0` and :math:`\rho_g > 0`); :math:`F_{rep2}` points at the goal.
    The printed minus sign of :math:`F_{rep2}` is the one of
    :math:`-(X - X_g) = X_g - X`.

    Args:
        x: End-effector position :math:`X`, shape (..., 3) [m].
        x_goal: Goal position :math:`X_g`, shape (..., 3) [m].
        x_obstacle: Obstacle position :math:`X_o`, shape (..., 3) [m].
        k_rep: Repulsive gain :math:`k_r` [force·m^(2-n)] (>= 0).
        p0: Influence radius :math:`p_0` of the obstacle [m] (> 0).
        n: Goal-distance exponent :math:`n` [-] (> 0).
        eps: Distance floor [m] for :math:`p` and :math:`\rho_g`, see
            :data:`~qp_psdapf.fields.DISTANCE_EPS`.

    Returns:
        ``(F_rep1, F_rep2)``, each of shape (..., 3) [force]. At exactly
        ``x == x_obstacle`` the away direction is undefined and :math:`F_{rep1}`
        is zero; at exactly ``x == x_goal`` both are zero.

    Raises:
        ConfigError: If ``p0 <= 0``, ``n <= 0`` or ``k_rep < 0`` (a ``ValueError``).
    """
    if not (p0 > 0.0 and n > 0.0 and k_rep >= 0.0):
        raise ConfigError(
            "repulsive_force: need p0 > 0, n > 0, k_rep >= 0, "
            f"got p0={p0!r}, n={n!r}, k_rep={k_rep!r}"
        )
    fast = repulsive_terms_point(x, x_goal, x_obstacle, k_rep, p0, n, eps)
    if fast is not None:
        return fast
    x = as_floats(x)
    r = x - as_floats(x_obstacle)
    g = as_floats(x_goal) - x
    p = norm(r)
    rho = norm(g)
    f1, f2 = _repulsive_magnitudes(p, rho, k_rep, p0, n, eps, ARRAY_MAX)
    return np.asarray(col(f1) * unit(r, p)), np.asarray(col(f2) * unit(g, rho))


def repulsive_terms_point(
    x: ArrayLike,
    x_goal: ArrayLike,
    x_obstacle: ArrayLike,
    k_rep: float,
    p0: float,
    n: float,
    eps: float,
) -> tuple[FloatArray, FloatArray] | None:
    r""":func:`repulsive_force_terms` for one finite point of each, in floats.

    The parameters are not checked: :func:`repulsive_force_terms` checks them first.

    Args:
        x: End-effector position :math:`X`, a 3-vector [m].
        x_goal: Goal position :math:`X_g`, a 3-vector [m].
        x_obstacle: Obstacle position :math:`X_o`, a 3-vector [m].
        k_rep: Repulsive gain :math:`k_r` [force·m^(2-n)].
        p0: Influence radius :math:`p_0` [m].
        n: Goal-distance exponent :math:`n` [-].
        eps: Distance floor [m] for :math:`p` and :math:`\rho_g`.

    Returns:
        ``(F_rep1, F_rep2)``, each of shape (3,) [force]; ``None`` unless every input
        is finite and each point a single 3-vector (the batch path takes those).
    """
    xp, gp, op = point3(x), point3(x_goal), point3(x_obstacle)
    if xp is None or gp is None or op is None or not finite_scalars(k_rep, p0, n, eps):
        return None
    rx, ry, rz = xp[0] - op[0], xp[1] - op[1], xp[2] - op[2]
    gx, gy, gz = gp[0] - xp[0], gp[1] - xp[1], gp[2] - xp[2]
    p = norm3(rx, ry, rz)
    rho = norm3(gx, gy, gz)
    f1, f2 = _repulsive_magnitudes(p, rho, k_rep, p0, n, eps, FLOAT_MAX)
    ux, uy, uz = unit3(rx, ry, rz, p)  # unit vectors first, as the batch path's unit()
    vx, vy, vz = unit3(gx, gy, gz, rho)
    return (
        np.array([f1 * ux, f1 * uy, f1 * uz]),
        np.array([f2 * vx, f2 * vy, f2 * vz]),
    )


def repulsive_force(
    x: ArrayLike,
    x_goal: ArrayLike,
    x_obstacle: ArrayLike,
    k_rep: float,
    p0: float,
    n: float,
    *,
    eps: float = DISTANCE_EPS,
) -> FloatArray:
    r"""Goal-aware repulsive force :math:`F_{rep} = F_{rep1} + F_{rep2}` (paper, Eq. F_rep).

    See :func:`repulsive_force_terms` for the two terms and the reading of the
    printed :math:`(X - X_g)^n`. The sum is zero for :math:`p \ge p_0`. Inside,
    with :math:`\theta` the angle between :math:`X_g - X` and :math:`X - X_o`,
    its component along :math:`X - X_o` is positive exactly when

    .. math::

        \frac{\rho_g}{p^2} + \frac{n}{2}\left(\frac{1}{p} - \frac{1}{p_0}\right)\cos\theta > 0,

    so always when the goal is not behind the obstacle (:math:`\cos\theta \ge 0`),
    and whenever :math:`\rho_g > \tfrac{n}{2} p (1 - p/p_0)`, in particular whenever
    :math:`\rho_g > n p_0 / 8`. Only close to a goal that lies behind the obstacle
    may the sum pull towards the obstacle: that is what keeps the goal reachable.

    Args:
        x: End-effector position :math:`X`, shape (..., 3) [m].
        x_goal: Goal position :math:`X_g`, shape (..., 3) [m].
        x_obstacle: Obstacle position :math:`X_o`, shape (..., 3) [m].
        k_rep: Repulsive gain :math:`k_r` [force·m^(2-n)] (>= 0).
        p0: Influence radius :math:`p_0` of the obstacle [m] (> 0).
        n: Goal-distance exponent :math:`n` [-] (> 0).
        eps: Distance floor [m], see :data:`~qp_psdapf.fields.DISTANCE_EPS`.

    Returns:
        :math:`F_{rep}`, shape (..., 3) [force], finite for finite inputs.

    Raises:
        ConfigError: If ``p0 <= 0``, ``n <= 0`` or ``k_rep < 0`` (a ``ValueError``).
    """
    f1, f2 = repulsive_force_terms(x, x_goal, x_obstacle, k_rep, p0, n, eps=eps)
    return np.asarray(f1 + f2)


def repulsive_force_literal(
    x: ArrayLike,
    x_goal: ArrayLike,
    x_obstacle: ArrayLike,
    k_rep: float,
    p0: float,
    n: int,
    *,
    eps: float = DISTANCE_EPS,
) -> FloatArray:
    r"""The repulsive force exactly as printed, with an element-wise vector power.

    .. math::

        F_{rep1} &= k_r \left(\frac{1}{p} - \frac{1}{p_0}\right) \frac{1}{p^2} (X - X_g)^n \\
        F_{rep2} &= -n \frac{k_r}{2} \left(\frac{1}{p} - \frac{1}{p_0}\right)^2 (X - X_g)^{n-1}

    with :math:`(\cdot)^n` taken component-wise. Kept for reference only: this
    "repulsion" never points away from the obstacle (it lies along powers of
    :math:`X - X_g`), depends on the axes of the frame, and for ``n = 1`` makes
    :math:`F_{rep2}` a multiple of (1, 1, 1). Use :func:`repulsive_force`.

    Args:
        x: End-effector position :math:`X`, shape (..., 3) [m].
        x_goal: Goal position :math:`X_g`, shape (..., 3) [m].
        x_obstacle: Obstacle position, shape (..., 3) [m].
        k_rep: Repulsive gain :math:`k_r` (>= 0).
        p0: Influence radius :math:`p_0` [m] (> 0).
        n: Exponent, a positive integer (the element-wise power of a negative
            component is undefined otherwise).
        eps: Distance floor [m], see :data:`~qp_psdapf.fields.DISTANCE_EPS`.

    Returns:
        The printed :math:`F_{rep1} + F_{rep2}`, shape (..., 3); zero for :math:`p > p_0`.

    Raises:
        ConfigError: If ``n`` is not a positive integer, ``p0 <= 0`` or ``k_rep < 0``
            (a ``ValueError``).
    """
    if not (float(n).is_integer() and n >= 1 and p0 > 0.0 and k_rep >= 0.0):
        raise ConfigError(
            f"repulsive_force_literal: need integer n >= 1, p0 > 0, k_rep >= 0, got n={n!r}"
        )
    ni = int(n)
    x = as_floats(x)
    e = x - as_floats(x_goal)
    p = norm(x - as_floats(x_obstacle))
    pc = np.maximum(p, eps)
    a = np.maximum(1.0 / pc - 1.0 / p0, 0.0)
    f1 = col(k_rep * a / pc**2) * e**ni
    f2 = col(-0.5 * ni * k_rep * a**2) * e ** (ni - 1)
    return np.asarray(f1 + f2)


__all__ = [
    "attractive_force",
    "classic_repulsive_force",
    "repulsive_force",
    "repulsive_force_literal",
    "repulsive_force_terms",
    "repulsive_terms_point",
]
