r"""Distances between the robot's collision shapes and the person's body parts, compiled.

The person is a set of capsules (a sphere is a capsule of zero length); the robot is
its collision geoms, each seen as a capsule (spheres, capsules, and the bounding
capsule of a cylinder or the bounding sphere of an ellipsoid) or as an oriented box
(boxes, and the bounding box of a mesh). For a robot shape :math:`R` and a body part
with core segment :math:`[a, b]` and radius :math:`r`,

.. math::

    d = \min_{t \in [0, 1]} \operatorname{sd}_R\big(a + t (b - a)\big) - r,

with :math:`\operatorname{sd}_R` the signed distance to the shape (negative inside).
For a capsule the closest points of two segments are found in closed form; for a box,
see :mod:`~qp_psdapf.qp.box_distance`. The witness points and the unit normal :math:`n`
(from the robot point towards the body part, :math:`n = \nabla \operatorname{sd}`)
give the distance's gradient in the joints,

.. math::

    \frac{\partial d}{\partial q} = -n^\top J_{p_r}(q),

the translational Jacobian of the robot witness point, built here from the joints'
axes and anchors (:func:`qp_psdapf.qp.gradients.distance_gradients`), tested against
``mj_jac``.

Everything runs in numba (``cache=True``: compiled once per machine, then loaded); a
tick's pairs cost a few microseconds where MuJoCo's collision pipeline, fed through
mocap bodies, cost ten.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from .box_distance import box_pair, box_signed_distance
from .shapes import CAPSULE, PLANE, ShapeArrays

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
#: What :func:`pair_distances` writes for each pair found, in :func:`pair_buffers`:
#: ``(distance, robot point, normal, shape index, part index)``.
PairBuffers = tuple[FloatArray, FloatArray, FloatArray, IntArray, IntArray]


@numba.njit(cache=True, inline="always")
def _clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@numba.njit(cache=True, inline="always")
def _closest_on_segments(
    p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray
) -> tuple[float, float]:
    """Parameters ``(s, t)`` of the closest points of ``[p0, p1]`` and ``[q0, q1]``.

    Ericson, *Real-Time Collision Detection*, 5.1.9 (clamped, degenerate-safe); in
    scalars, so the kernel allocates nothing.
    """
    d1x, d1y, d1z = p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]
    d2x, d2y, d2z = q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]
    rx, ry, rz = p0[0] - q0[0], p0[1] - q0[1], p0[2] - q0[2]
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    eps = 1e-18
    if a <= eps and e <= eps:
        return 0.0, 0.0
    if a <= eps:
        return 0.0, _clamp01(f / e)
    c = d1x * rx + d1y * ry + d1z * rz
    if e <= eps:
        return _clamp01(-c / a), 0.0
    b = d1x * d2x + d1y * d2y + d1z * d2z
    denom = a * e - b * b
    s = _clamp01((b * f - c * e) / denom) if denom > eps else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t = 0.0
        s = _clamp01(-c / a)
    elif t > 1.0:
        t = 1.0
        s = _clamp01((b - c) / a)
    return s, t


@numba.njit(cache=True, inline="always")
def _capsule_pair(
    geom_pos: FloatArray,
    rot: FloatArray,
    half_length: float,
    robot_radius: float,
    h0: FloatArray,
    h1: FloatArray,
    radius: float,
    segment: FloatArray,
    robot_point: FloatArray,
    normal: FloatArray,
) -> float:
    """Distance of a robot capsule (centre, axis ``rot[:, 2]``) and a part; writes witnesses."""
    ax, ay, az = rot[0, 2] * half_length, rot[1, 2] * half_length, rot[2, 2] * half_length
    segment[0, 0], segment[1, 0] = geom_pos[0] - ax, geom_pos[0] + ax
    segment[0, 1], segment[1, 1] = geom_pos[1] - ay, geom_pos[1] + ay
    segment[0, 2], segment[1, 2] = geom_pos[2] - az, geom_pos[2] + az
    r0, r1 = segment[0], segment[1]
    s, t = _closest_on_segments(r0, r1, h0, h1)
    c1x = r0[0] + s * (r1[0] - r0[0])
    c1y = r0[1] + s * (r1[1] - r0[1])
    c1z = r0[2] + s * (r1[2] - r0[2])
    nx = h0[0] + t * (h1[0] - h0[0]) - c1x
    ny = h0[1] + t * (h1[1] - h0[1]) - c1y
    nz = h0[2] + t * (h1[2] - h0[2]) - c1z
    core = math.sqrt(nx * nx + ny * ny + nz * nz)
    if core < 1e-9:
        # Cores touch: no direction from the closest points; use the centres' line.
        nx = 0.5 * (h0[0] + h1[0]) - geom_pos[0]
        ny = 0.5 * (h0[1] + h1[1]) - geom_pos[1]
        nz = 0.5 * (h0[2] + h1[2]) - geom_pos[2]
        norm = math.sqrt(nx * nx + ny * ny + nz * nz)
        if norm < 1e-9:
            nx, ny, nz, norm = 0.0, 0.0, 1.0, 1.0
        nx, ny, nz = nx / norm, ny / norm, nz / norm
    else:
        nx, ny, nz = nx / core, ny / core, nz / core
    normal[0], normal[1], normal[2] = nx, ny, nz
    robot_point[0] = c1x + robot_radius * nx
    robot_point[1] = c1y + robot_radius * ny
    robot_point[2] = c1z + robot_radius * nz
    return core - robot_radius - radius


@numba.njit(cache=True, inline="always")
def _plane_pair(
    centre: FloatArray,
    rot: FloatArray,
    h0: FloatArray,
    h1: FloatArray,
    radius: float,
    point: FloatArray,
    normal: FloatArray,
) -> float:
    """Distance of a part above a plane (local z up); writes the plane's witness point."""
    z0 = (
        rot[0, 2] * (h0[0] - centre[0])
        + rot[1, 2] * (h0[1] - centre[1])
        + rot[2, 2] * (h0[2] - centre[2])
    )
    z1 = (
        rot[0, 2] * (h1[0] - centre[0])
        + rot[1, 2] * (h1[1] - centre[1])
        + rot[2, 2] * (h1[2] - centre[2])
    )
    low, z = (h0, z0) if z0 <= z1 else (h1, z1)
    for k in range(3):
        normal[k] = rot[k, 2]
        point[k] = low[k] - z * rot[k, 2]
    return z - radius


def pair_buffers(size: int) -> PairBuffers:
    """Zeroed :data:`PairBuffers` for up to ``size`` pairs."""
    return (
        np.zeros(size), np.zeros((size, 3)), np.zeros((size, 3)),
        np.zeros(size, dtype=np.intp), np.zeros(size, dtype=np.intp),
    )  # fmt: skip


@numba.njit(cache=True, inline="always")
def pair_distances(
    shapes: ShapeArrays,
    geom_pos: FloatArray,
    geom_mat: FloatArray,
    part_start: FloatArray,
    part_end: FloatArray,
    part_radius: FloatArray,
    allowed: npt.NDArray[np.bool_],
    reach: FloatArray,
    out: PairBuffers,
) -> int:
    r"""Every allowed (robot shape, body part) pair closer than the part's ``reach``.

    Args:
        shapes: The robot's shapes, R of them
            (:attr:`~qp_psdapf.qp.shapes.RobotShapes.geometry`).
        geom_pos: ``data.geom_xpos``, every geom's world position [m], (ngeom, 3).
        geom_mat: ``data.geom_xmat``, every geom's world orientation, (ngeom, 9).
        part_start: One end of each part's core segment [m], (P, 3).
        part_end: The other end [m], (P, 3).
        part_radius: Each part's radius [m], (P,).
        allowed: Which pairs may make rows, (R, P).
        reach: Distance beyond which a part's pairs are skipped [m], (P,).
        out: Written, each at least R P long (:func:`pair_buffers`): each pair's surface
            distance [m], its robot witness point [m], its unit normal from the robot
            towards the part, its robot shape index and its part index.

    Returns:
        The number of pairs found.
    """
    geoms, kind, size, offset, rbound = shapes
    out_distance, out_point, out_normal, out_shape, out_part = out
    count = 0
    n_parts = part_start.shape[0]
    centre = np.empty(3)
    segment = np.empty((2, 3))
    for i in range(kind.shape[0]):
        g = geoms[i]
        rot = geom_mat[g].reshape(3, 3)
        o = offset[i]
        for k in range(3):
            centre[k] = geom_pos[g, k] + rot[k, 0] * o[0] + rot[k, 1] * o[1] + rot[k, 2] * o[2]
        for j in range(n_parts):
            if not allowed[i, j]:
                continue
            # Scalars first: most pairs end at this test, before any array view.
            s0, s1, s2 = part_start[j, 0], part_start[j, 1], part_start[j, 2]
            e0, e1, e2 = part_end[j, 0], part_end[j, 1], part_end[j, 2]
            mx = 0.5 * (s0 + e0) - centre[0]
            my = 0.5 * (s1 + e1) - centre[1]
            mz = 0.5 * (s2 + e2) - centre[2]
            lx, ly, lz = e0 - s0, e1 - s1, e2 - s2
            half_length = 0.5 * math.sqrt(lx * lx + ly * ly + lz * lz)
            gap = math.sqrt(mx * mx + my * my + mz * mz) - rbound[i] - half_length
            if gap - part_radius[j] > reach[j]:
                continue
            # The height above a plane and a box's signed distance are 1-Lipschitz: at
            # the segment's midpoint less its half length, lower bounds that spare the
            # exact distance (and its array views) for far pairs.
            shape_kind = kind[i]
            if shape_kind != CAPSULE:
                bx = rot[0, 0] * mx + rot[1, 0] * my + rot[2, 0] * mz
                by = rot[0, 1] * mx + rot[1, 1] * my + rot[2, 1] * mz
                bz = rot[0, 2] * mx + rot[1, 2] * my + rot[2, 2] * mz
                bound = (
                    bz
                    if shape_kind == PLANE
                    else box_signed_distance(bx, by, bz, size[i, 0], size[i, 1], size[i, 2])
                )
                if bound - half_length - part_radius[j] > reach[j]:
                    continue
            h0 = part_start[j]
            h1 = part_end[j]
            point = out_point[count]
            normal = out_normal[count]
            if shape_kind == CAPSULE:
                d = _capsule_pair(
                    centre, rot, size[i, 1], size[i, 0], h0, h1, part_radius[j],
                    segment, point, normal,
                )  # fmt: skip
            elif shape_kind == PLANE:
                d = _plane_pair(centre, rot, h0, h1, part_radius[j], point, normal)
            else:
                d = box_pair(centre, rot, size[i], h0, h1, part_radius[j], point, normal)
            if d > reach[j]:
                continue
            out_distance[count] = d
            out_shape[count] = i
            out_part[count] = j
            count += 1
    return count


__all__ = ["PairBuffers", "pair_buffers", "pair_distances"]
