r"""The P-SDAPF repulsions at the gripper, summed over the person's obstacle points.

:math:`F_{rep}` (:func:`~qp_psdapf.fields.repulsive_force`) and :math:`F_{rev}`
(:func:`~qp_psdapf.fields.velocity_repulsive_force_safe`) at the current hand and, for
P-SDAPF, at the predicted one; both vanish beyond their influence radii, so far
points are skipped. For finite points the sum is one compiled call
(:func:`point_forces`) with the formulas of the fields' float paths (tested equal to
them); anything else goes through the fields' own functions, which propagate NaN.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np
import numpy.typing as npt

from .. import fields as eq
from ..fields.vectors import DISTANCE_EPS, SMALL_LENGTH, UPSCALE
from ..planners import PsdapfConfig

FloatArray = npt.NDArray[np.float64]

_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)


def repulsive_forces(
    config: PsdapfConfig,
    x: FloatArray,
    v_ee: npt.ArrayLike,
    goal: FloatArray,
    points: Sequence[tuple[FloatArray, FloatArray]],
) -> tuple[FloatArray, FloatArray]:
    """:math:`(F_{rep}, F_{rev})` at the gripper ``x`` [m] moving at ``v_ee`` [m/s].

    Args:
        config: The P-SDAPF gains and radii.
        x: Gripper position [m].
        v_ee: Gripper velocity [m/s].
        goal: Goal position [m] (the second repulsion term scales with its distance).
        points: ``(position [m], velocity [m/s])`` of each obstacle point.
    """
    f = config
    count = len(points)
    if 0 < count <= 2:
        # One writable block and one parameter vector: the kernel has one signature,
        # loaded at the controller's warm-up, whatever arrays the caller holds.
        vectors = np.empty((7, 3))
        try:
            vectors[0], vectors[1], vectors[2] = x, v_ee, goal
            vectors[3], vectors[4] = points[0]
            vectors[5], vectors[6] = points[-1]
        except (TypeError, ValueError):  # not 3-vectors of numbers: the fields say why
            pass
        else:
            params = force_parameters(f)
            out = np.empty((2, 3))
            if point_forces(vectors, count, params, out):
                return out[0], out[1]
    f_rep, f_rev = _ZERO3, _ZERO3
    for x_o, v_o in points:
        p = _distance(x, x_o)
        if p < f.p0:
            f_rep = f_rep + eq.repulsive_force(x, goal, x_o, f.k_rep, f.p0, f.n)
        if p < f.p_max:
            f_rev = f_rev + eq.velocity_repulsive_force_safe(
                x, v_ee, x_o, v_o, f.k_ro, f.p_min, f.p_max, f.gamma
            )
    return f_rep, f_rev


#: The kernel's parameter vector of the last configurations seen, by identity.
_PARAMETERS: dict[int, tuple[PsdapfConfig, FloatArray]] = {}


def force_parameters(f: PsdapfConfig) -> FloatArray:
    """The gains and radii of ``f`` in :func:`point_forces`' order, built once per config."""
    cached = _PARAMETERS.get(id(f))
    if cached is not None and cached[0] is f:
        return cached[1]
    params = np.array((f.k_rep, f.p0, f.n, f.k_ro, f.p_min, f.p_max, f.gamma, DISTANCE_EPS))
    if len(_PARAMETERS) >= 16:
        _PARAMETERS.clear()
    _PARAMETERS[id(f)] = (f, params)
    return params


@numba.njit(cache=True)
def _norm3(x: float, y: float, z: float) -> float:
    return math.hypot(math.hypot(x, y), z)


@numba.njit(cache=True)
def _unit3(x: float, y: float, z: float, length: float) -> tuple[float, float, float]:
    """:func:`~qp_psdapf.fields.vectors.unit3`: tiny vectors scaled up first (exact)."""
    if length == 0.0:
        return 0.0, 0.0, 0.0
    if length < SMALL_LENGTH:
        x, y, z = x * UPSCALE, y * UPSCALE, z * UPSCALE
        length = _norm3(x, y, z)
    return x / length, y / length, z / length


@numba.njit(cache=True)
def point_forces(vectors: FloatArray, count: int, params: FloatArray, out: FloatArray) -> bool:
    r""":math:`F_{rep}` into ``out[0]`` and :math:`F_{rev}^{safe}` into ``out[1]``, summed.

    ``vectors`` holds the gripper's position, velocity and goal, then the
    positions and velocities of ``count`` (1 or 2) obstacle points, (7, 3) [m, m/s];
    ``params`` is :math:`(k_r, p_0, n, k_{ro}, p_{min}, p_{max}, \gamma, \epsilon)`,
    valid (a :class:`PsdapfConfig` is checked). The formulas of
    :func:`~qp_psdapf.fields.repulsive_force` and
    :func:`~qp_psdapf.fields.velocity_repulsive_force_safe` (their float paths):

    .. math::

        F_{rep} = k_r a \frac{\rho_g^n}{p^2} \hat r + \frac{n}{2} k_r a^2 \rho_g^{n-1} \hat g,
        \quad a = \max(1/p - 1/p_0, 0), \qquad
        F_{rev}^{safe} = -k_{ro} f_d |v_r \mp v_o| \, \hat d

    with :math:`\hat d` towards the obstacle and :math:`f_d` zero unless the gripper
    closes on it. Each force is skipped beyond its radius (:math:`p_0`,
    :math:`p_{max}`), as the Python loop does.

    Returns:
        ``False`` (``out`` undefined) when an input is not finite: the caller then
        takes the fields' functions, which propagate NaN.
    """
    used = 3 + 2 * count
    total = 0.0
    for i in range(used):
        total += vectors[i, 0] + vectors[i, 1] + vectors[i, 2]
    if not math.isfinite(total):
        return False
    for c in range(3):
        out[0, c] = 0.0
        out[1, c] = 0.0
    k_rep, p0, n, k_ro, p_min, p_max, gamma, eps = (
        params[0], params[1], params[2], params[3], params[4], params[5], params[6], params[7]
    )  # fmt: skip
    for i in range(count):
        _add_point_forces(
            vectors[0], vectors[1], vectors[2], vectors[3 + 2 * i], vectors[4 + 2 * i],
            k_rep, p0, n, k_ro, p_min, p_max, gamma, eps, out,
        )  # fmt: skip
    return True


@numba.njit(cache=True)
def _add_point_forces(
    x: FloatArray,
    v_ee: FloatArray,
    goal: FloatArray,
    x_o: FloatArray,
    v_o: FloatArray,
    k_rep: float,
    p0: float,
    n: float,
    k_ro: float,
    p_min: float,
    p_max: float,
    gamma: float,
    eps: float,
    out: FloatArray,
) -> None:
    """One point's two forces added to ``out`` (see :func:`point_forces`)."""
    gx, gy, gz = x[0] - x_o[0], x[1] - x_o[1], x[2] - x_o[2]
    gate = math.sqrt(gx * gx + gy * gy + gz * gz)
    if gate < p0:
        rx, ry, rz = gx, gy, gz
        ax, ay, az = goal[0] - x[0], goal[1] - x[1], goal[2] - x[2]
        p = _norm3(rx, ry, rz)
        rho = _norm3(ax, ay, az)
        inv_p = 1.0 / max(p, eps)
        a = max(inv_p - 1.0 / p0, 0.0)
        f1 = k_rep * a * rho**n * inv_p * inv_p
        f2 = 0.5 * n * k_rep * a * a * max(rho, eps) ** (n - 1.0)
        ux, uy, uz = _unit3(rx, ry, rz, p)
        wx, wy, wz = _unit3(ax, ay, az, rho)
        out[0, 0] += f1 * ux + f2 * wx
        out[0, 1] += f1 * uy + f2 * wy
        out[0, 2] += f1 * uz + f2 * wz
    if gate < p_max:
        dx, dy, dz = x_o[0] - x[0], x_o[1] - x[1], x_o[2] - x[2]
        p = _norm3(dx, dy, dz)
        eta = p_max * p_min / (p_max - p_min)
        f_d = max(eta * (1.0 / max(p, eps) - 1.0 / p_max), 0.0)
        s = gamma * _norm3(v_o[0], v_o[1], v_o[2]) - _norm3(v_ee[0], v_ee[1], v_ee[2])
        sign = 1.0 if s > 0.0 else -1.0
        bx, by, bz = v_ee[0] + sign * v_o[0], v_ee[1] + sign * v_o[1], v_ee[2] + sign * v_o[2]
        closing = (v_ee[0] - v_o[0]) * dx + (v_ee[1] - v_o[1]) * dy + (v_ee[2] - v_o[2]) * dz
        weight = f_d if closing > 0.0 else 0.0
        scale = -k_ro * weight * _norm3(bx, by, bz)
        ux, uy, uz = _unit3(dx, dy, dz, p)
        out[1, 0] += scale * ux
        out[1, 1] += scale * uy
        out[1, 2] += scale * uz


def _distance(a: FloatArray, b: FloatArray) -> float:
    """Euclidean distance of two 3-vectors, in plain floats (cheaper than numpy here)."""
    dx, dy, dz = float(a[0] - b[0]), float(a[1] - b[1]), float(a[2] - b[2])
    return math.sqrt(dx * dx + dy * dy + dz * dz)


__all__ = ["force_parameters", "point_forces", "repulsive_forces"]
