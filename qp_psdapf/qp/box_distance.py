r"""The distance from a segment to an oriented box, compiled.

For a box of half-sizes :math:`e` and a segment :math:`a + t d`, :math:`t \in [0, 1]`
(in the box's frame), the least signed distance :math:`\min_t \operatorname{sd}(a + t d)`
and its witnesses. Clear of the box, the squared distance outside it,
:math:`\sum_k \max(|a_k + t d_k| - e_k, 0)^2`, is convex, continuously differentiable
and quadratic between the parameters where the segment crosses the faces' planes, so
its minimum is found exactly (in ~70 ns, a fifth of the search's time). When the segment enters
the box, :math:`\operatorname{sd}` is convex in :math:`t` (a convex set's signed
distance is) and a golden-section search finds the deepest point.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

_GOLDEN = 0.5 * (math.sqrt(5.0) - 1.0)
_SEARCH_STEPS = 48  # the bracket shrinks to 0.618^48 ~ 1e-10 of the part's length
_TOUCHING = 1e-20  # [m²]: a segment closer to a box than 1e-10 m is searched as inside


@numba.njit(cache=True)
def box_signed_distance(px: float, py: float, pz: float, ex: float, ey: float, ez: float) -> float:
    """Signed distance of the local point ``p`` to the box ``[-e, e]`` [m]."""
    qx, qy, qz = abs(px) - ex, abs(py) - ey, abs(pz) - ez
    ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, qy, qz), 0.0)


@numba.njit(cache=True)
def _box_witness(
    px: float, py: float, pz: float, ex: float, ey: float, ez: float
) -> tuple[float, float, float, float, float, float]:
    """The box point closest to local ``p`` and the outward normal there (box frame)."""
    if abs(px) > ex or abs(py) > ey or abs(pz) > ez:
        bx, by, bz = min(max(px, -ex), ex), min(max(py, -ey), ey), min(max(pz, -ez), ez)
        nx, ny, nz = px - bx, py - by, pz - bz
        norm = math.sqrt(nx * nx + ny * ny + nz * nz)
        return bx, by, bz, nx / norm, ny / norm, nz / norm
    # Inside: the nearest face.
    bx, by, bz = px, py, pz
    nx, ny, nz = 0.0, 0.0, 0.0
    qx, qy, qz = abs(px) - ex, abs(py) - ey, abs(pz) - ez
    if qx >= qy and qx >= qz:
        sign = 1.0 if px >= 0.0 else -1.0
        bx, nx = sign * ex, sign
    elif qy >= qz:
        sign = 1.0 if py >= 0.0 else -1.0
        by, ny = sign * ey, sign
    else:
        sign = 1.0 if pz >= 0.0 else -1.0
        bz, nz = sign * ez, sign
    return bx, by, bz, nx, ny, nz


@numba.njit(cache=True)
def _deepest(
    ax: float,
    ay: float,
    az: float,
    dx: float,
    dy: float,
    dz: float,
    ex: float,
    ey: float,
    ez: float,
) -> tuple[float, float]:
    r"""Where on ``a + t d``, :math:`t \in [0, 1]`, the box's signed distance is least.

    A golden-section search (the signed distance of a convex set is convex along a
    line), then the bracket's middle and the ends: ``(t, signed distance)``.
    """
    t = 0.0
    best = box_signed_distance(ax, ay, az, ex, ey, ez)
    lo, hi = 0.0, 1.0
    x1 = hi - _GOLDEN * (hi - lo)
    x2 = lo + _GOLDEN * (hi - lo)
    f1 = box_signed_distance(ax + x1 * dx, ay + x1 * dy, az + x1 * dz, ex, ey, ez)
    f2 = box_signed_distance(ax + x2 * dx, ay + x2 * dy, az + x2 * dz, ex, ey, ez)
    for _ in range(_SEARCH_STEPS):
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - _GOLDEN * (hi - lo)
            f1 = box_signed_distance(ax + x1 * dx, ay + x1 * dy, az + x1 * dz, ex, ey, ez)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + _GOLDEN * (hi - lo)
            f2 = box_signed_distance(ax + x2 * dx, ay + x2 * dy, az + x2 * dz, ex, ey, ez)
    # The search brackets an interior minimum; the ends may be lower still.
    mid = 0.5 * (lo + hi)
    for candidate in (mid, 1.0):
        cx, cy, cz = ax + candidate * dx, ay + candidate * dy, az + candidate * dz
        value = box_signed_distance(cx, cy, cz, ex, ey, ez)
        if value < best:
            best, t = value, candidate
    return t, best


@numba.njit(cache=True, inline="always")
def _excess_slope(
    t: float,
    ax: float,
    ay: float,
    az: float,
    dx: float,
    dy: float,
    dz: float,
    ex: float,
    ey: float,
    ez: float,
) -> float:
    """Half the derivative in ``t`` of the squared excess of ``a + t d`` over ``[-e, e]``."""
    slope = 0.0
    for a, d, e in ((ax, dx, ex), (ay, dy, ey), (az, dz, ez)):
        p = a + t * d
        if p > e:
            slope += (p - e) * d
        elif p < -e:
            slope += (p + e) * d
    return slope


@numba.njit(cache=True)
def _outside_minimum(
    ax: float,
    ay: float,
    az: float,
    dx: float,
    dy: float,
    dz: float,
    ex: float,
    ey: float,
    ez: float,
) -> tuple[float, float]:
    r"""Where on ``a + t d`` (:math:`t \in [0, 1]`) the squared excess over ``[-e, e]`` is least.

    Per axis the excess :math:`\max(|a_k + t d_k| - e_k, 0)` is affine between the
    parameters where the line crosses the faces :math:`\pm e_k`, so the squared
    distance is convex, continuously differentiable and quadratic between those
    crossings: its slope is non-decreasing and affine between them. Its zero lies
    between the last crossing where the slope is negative and the first where it is
    positive, where it is found exactly; at an end when the slope has one sign.

    Returns:
        ``(t, squared distance)``.
    """
    lo, hi = 0.0, 1.0
    g_lo = _excess_slope(lo, ax, ay, az, dx, dy, dz, ex, ey, ez)
    g_hi = _excess_slope(hi, ax, ay, az, dx, dy, dz, ex, ey, ez)
    if g_lo >= 0.0:
        t = lo
    elif g_hi <= 0.0:
        t = hi
    else:
        t = -1.0
        for a, d, e in ((ax, dx, ex), (ay, dy, ey), (az, dz, ez)):
            if d != 0.0:
                for face in (e, -e):
                    c = (face - a) / d
                    if lo < c < hi:
                        g = _excess_slope(c, ax, ay, az, dx, dy, dz, ex, ey, ez)
                        if g < 0.0:
                            lo, g_lo = c, g
                        elif g > 0.0:
                            hi, g_hi = c, g
                        else:
                            t = c
        if t < 0.0:
            t = lo - g_lo * (hi - lo) / (g_hi - g_lo)
            t = min(max(t, lo), hi)
    ox = max(abs(ax + t * dx) - ex, 0.0)
    oy = max(abs(ay + t * dy) - ey, 0.0)
    oz = max(abs(az + t * dz) - ez, 0.0)
    return t, ox * ox + oy * oy + oz * oz


@numba.njit(cache=True, inline="always")
def box_pair(
    centre: FloatArray,
    rot: FloatArray,
    half: FloatArray,
    h0: FloatArray,
    h1: FloatArray,
    radius: float,
    robot_point: FloatArray,
    normal: FloatArray,
) -> float:
    """Distance of a box (centre, rotation, half-sizes) and a capsule; writes witnesses."""
    ex, ey, ez = half[0], half[1], half[2]
    # The part's segment in the box frame: a = R^T (h0 - c), d = R^T (h1 - h0).
    ux, uy, uz = h0[0] - centre[0], h0[1] - centre[1], h0[2] - centre[2]
    ax = rot[0, 0] * ux + rot[1, 0] * uy + rot[2, 0] * uz
    ay = rot[0, 1] * ux + rot[1, 1] * uy + rot[2, 1] * uz
    az = rot[0, 2] * ux + rot[1, 2] * uy + rot[2, 2] * uz
    wx, wy, wz = h1[0] - h0[0], h1[1] - h0[1], h1[2] - h0[2]
    dx = rot[0, 0] * wx + rot[1, 0] * wy + rot[2, 0] * wz
    dy = rot[0, 1] * wx + rot[1, 1] * wy + rot[2, 1] * wz
    dz = rot[0, 2] * wx + rot[1, 2] * wy + rot[2, 2] * wz
    t = 0.0
    best = box_signed_distance(ax, ay, az, ex, ey, ez)
    if dx * dx + dy * dy + dz * dz > 1e-18:
        t, outside = _outside_minimum(ax, ay, az, dx, dy, dz, ex, ey, ez)
        # Clear of the box (by more than the rounding of a point clamped to a face,
        # 1e-10 m): the exact minimum; else in it somewhere, the deepest point.
        if outside > _TOUCHING:
            best = box_signed_distance(ax + t * dx, ay + t * dy, az + t * dz, ex, ey, ez)
        else:
            t, best = _deepest(ax, ay, az, dx, dy, dz, ex, ey, ez)
    bx, by, bz, nx, ny, nz = _box_witness(ax + t * dx, ay + t * dy, az + t * dz, ex, ey, ez)
    for k in range(3):
        robot_point[k] = centre[k] + rot[k, 0] * bx + rot[k, 1] * by + rot[k, 2] * bz
        normal[k] = rot[k, 0] * nx + rot[k, 1] * ny + rot[k, 2] * nz
    return best - radius


__all__ = ["box_pair", "box_signed_distance"]
