r"""Distances between the robot's collision shapes and the person's body parts, compiled.

The person is a set of capsules (a sphere is a capsule of zero length); the robot is
its collision geoms, each seen as a capsule (spheres, capsules, and the bounding
capsule of a cylinder or the bounding sphere of an ellipsoid) or as an oriented box
(boxes, and the bounding box of a mesh). For a robot shape :math:`R` and a body part
with core segment :math:`[a, b]` and radius :math:`r`,

.. math::

    d = \min_{t \in [0, 1]} \operatorname{sd}_R\big(a + t (b - a)\big) - r,

with :math:`\operatorname{sd}_R` the signed distance to the shape (negative inside).
It is convex in :math:`t` (a convex set's signed distance is convex), so for a box
a golden-section search finds the minimum; for a capsule the closest points of two
segments are found in closed form. The witness points and the unit normal :math:`n`
(from the robot point towards the body part, :math:`n = \nabla \operatorname{sd}`)
give the distance's gradient in the joints,

.. math::

    \frac{\partial d}{\partial q} = -n^\top J_{p_r}(q),

the translational Jacobian of the robot witness point, built here from the joints'
axes and anchors (:func:`point_jacobians`), tested against ``mj_jac``.

Everything runs in numba (``cache=True``: compiled once per machine, then loaded); a
tick's pairs cost a few microseconds where MuJoCo's collision pipeline, fed through
mocap bodies, cost ten.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numba
import numpy as np
import numpy.typing as npt

from ..exceptions import ConfigError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: Robot shape kinds in :class:`RobotShapes`.
CAPSULE, BOX = 0, 1

_GOLDEN = 0.5 * (math.sqrt(5.0) - 1.0)
_SEARCH_STEPS = 48  # the bracket shrinks to 0.618^48 ~ 1e-10 of the part's length


class RobotShapes(NamedTuple):
    """The robot's collision geoms as capsules and boxes, in their geoms' frames.

    Attributes:
        geoms: Geom ids, shape (R,).
        bodies: Body of each geom, shape (R,).
        kind: :data:`CAPSULE` or :data:`BOX` per geom, shape (R,).
        size: Capsule: (radius, half-length, 0); box: half-sizes [m], shape (R, 3).
        offset: Shape centre in the geom frame [m] (a mesh's box), shape (R, 3).
        rbound: Radius of a sphere about the shape centre holding the shape [m], (R,).
    """

    geoms: IntArray
    bodies: IntArray
    kind: IntArray
    size: FloatArray
    offset: FloatArray
    rbound: FloatArray

    @classmethod
    def from_model(cls, model: mujoco.MjModel, geoms: list[int]) -> RobotShapes:
        """The shapes of ``geoms`` (bounding shapes where MuJoCo's is neither).

        Raises:
            ConfigError: A plane, a height field or an SDF geom (no bounded shape).
        """
        g = mujoco.mjtGeom
        kinds, sizes, offsets = [], [], []
        for geom in geoms:
            kind = int(model.geom_type[geom])
            size = model.geom_size[geom]
            offset = np.zeros(3)
            if kind == g.mjGEOM_SPHERE:
                shape = (CAPSULE, (size[0], 0.0, 0.0))
            elif kind in (g.mjGEOM_CAPSULE, g.mjGEOM_CYLINDER):
                shape = (CAPSULE, (size[0], size[1], 0.0))  # a cylinder's bounding capsule
            elif kind == g.mjGEOM_ELLIPSOID:
                shape = (CAPSULE, (float(np.max(size[:3])), 0.0, 0.0))
            elif kind == g.mjGEOM_BOX:
                shape = (BOX, tuple(size[:3]))
            elif kind == g.mjGEOM_MESH:
                aabb = model.geom_aabb[geom]
                offset = np.array(aabb[:3], dtype=float)
                shape = (BOX, tuple(aabb[3:]))
            else:
                name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, geom) or str(geom)
                raise ConfigError(
                    f"robot geom {name!r} has no bounded shape (type {kind}): "
                    "use spheres, capsules, cylinders, ellipsoids, boxes or meshes"
                )
            kinds.append(shape[0])
            sizes.append(shape[1])
            offsets.append(offset)
        size_array = np.array(sizes, dtype=float).reshape(-1, 3)
        kind_array = np.array(kinds, dtype=np.intp)
        rbound = np.where(
            kind_array == CAPSULE,
            size_array[:, 0] + size_array[:, 1],
            np.linalg.norm(size_array, axis=1),
        )
        return cls(
            np.array(geoms, dtype=np.intp),
            np.array([int(model.geom_bodyid[x]) for x in geoms], dtype=np.intp),
            kind_array,
            size_array,
            np.array(offsets, dtype=float).reshape(-1, 3),
            rbound,
        )


@numba.njit(cache=True)
def _clamp01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@numba.njit(cache=True)
def _closest_on_segments(
    p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray
) -> tuple[float, float]:
    """Parameters ``(s, t)`` of the closest points of ``[p0, p1]`` and ``[q0, q1]``.

    Ericson, *Real-Time Collision Detection*, 5.1.9 (clamped, degenerate-safe).
    """
    d1 = p1 - p0
    d2 = q1 - q0
    r = p0 - q0
    a = float(d1 @ d1)
    e = float(d2 @ d2)
    f = float(d2 @ r)
    eps = 1e-18
    if a <= eps and e <= eps:
        return 0.0, 0.0
    if a <= eps:
        return 0.0, _clamp01(f / e)
    c = float(d1 @ r)
    if e <= eps:
        return _clamp01(-c / a), 0.0
    b = float(d1 @ d2)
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


@numba.njit(cache=True)
def _box_signed_distance(p: FloatArray, half: FloatArray) -> float:
    """Signed distance of the local point ``p`` to the box ``[-half, half]`` [m]."""
    outside = 0.0
    inside = -1e300
    for k in range(3):
        qk = abs(p[k]) - half[k]
        if qk > 0.0:
            outside += qk * qk
        inside = max(inside, qk)
    return math.sqrt(outside) + min(inside, 0.0)


@numba.njit(cache=True)
def _box_witness(p: FloatArray, half: FloatArray, point: FloatArray, normal: FloatArray) -> None:
    """Closest box point to the local point ``p`` and the outward normal there."""
    outside = False
    for k in range(3):
        if abs(p[k]) > half[k]:
            outside = True
    if outside:
        norm = 0.0
        for k in range(3):
            point[k] = min(max(p[k], -half[k]), half[k])
            normal[k] = p[k] - point[k]
            norm += normal[k] * normal[k]
        norm = math.sqrt(norm)
        for k in range(3):
            normal[k] /= norm
        return
    # Inside: the nearest face.
    best, axis = -1e300, 0
    for k in range(3):
        qk = abs(p[k]) - half[k]
        if qk > best:
            best, axis = qk, k
    for k in range(3):
        point[k] = p[k]
        normal[k] = 0.0
    sign = 1.0 if p[axis] >= 0.0 else -1.0
    point[axis] = sign * half[axis]
    normal[axis] = sign


@numba.njit(cache=True)
def _capsule_pair(
    r0: FloatArray,
    r1: FloatArray,
    robot_radius: float,
    h0: FloatArray,
    h1: FloatArray,
    radius: float,
    centre: FloatArray,
    robot_point: FloatArray,
    normal: FloatArray,
) -> float:
    """Distance of two capsules; writes the robot witness point and the normal."""
    s, t = _closest_on_segments(r0, r1, h0, h1)
    c1 = r0 + s * (r1 - r0)
    c2 = h0 + t * (h1 - h0)
    n = c2 - c1
    core = math.sqrt(n @ n)
    if core < 1e-9:
        # Cores touch: no direction from the closest points; use the centres' line.
        n = 0.5 * (h0 + h1) - centre
        core_c = math.sqrt(n @ n)
        n = np.array((0.0, 0.0, 1.0)) if core_c < 1e-9 else n / core_c
    else:
        n = n / core
    for k in range(3):
        normal[k] = n[k]
        robot_point[k] = c1[k] + robot_radius * n[k]
    return core - robot_radius - radius


@numba.njit(cache=True)
def _box_pair(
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
    a = rot.T @ (h0 - centre)
    b = rot.T @ (h1 - centre)
    d = b - a
    lo, hi = 0.0, 1.0
    if d @ d > 1e-18:
        x1 = hi - _GOLDEN * (hi - lo)
        x2 = lo + _GOLDEN * (hi - lo)
        f1 = _box_signed_distance(a + x1 * d, half)
        f2 = _box_signed_distance(a + x2 * d, half)
        for _ in range(_SEARCH_STEPS):
            if f1 <= f2:
                hi, x2, f2 = x2, x1, f1
                x1 = hi - _GOLDEN * (hi - lo)
                f1 = _box_signed_distance(a + x1 * d, half)
            else:
                lo, x1, f1 = x1, x2, f2
                x2 = lo + _GOLDEN * (hi - lo)
                f2 = _box_signed_distance(a + x2 * d, half)
        t = 0.5 * (lo + hi)
        # The search brackets an interior minimum; the ends may be lower still.
        best = _box_signed_distance(a + t * d, half)
        for end in (0.0, 1.0):
            value = _box_signed_distance(a + end * d, half)
            if value < best:
                best, t = value, end
    else:
        t = 0.0
        best = _box_signed_distance(a, half)
    p = a + t * d
    local_point = np.empty(3)
    local_normal = np.empty(3)
    _box_witness(p, half, local_point, local_normal)
    world_point = centre + rot @ local_point
    world_normal = rot @ local_normal
    for k in range(3):
        robot_point[k] = world_point[k]
        normal[k] = world_normal[k]
    return best - radius


@numba.njit(cache=True)
def pair_distances(
    geoms: IntArray,
    kind: IntArray,
    size: FloatArray,
    offset: FloatArray,
    rbound: FloatArray,
    geom_pos: FloatArray,
    geom_mat: FloatArray,
    part_start: FloatArray,
    part_end: FloatArray,
    part_radius: FloatArray,
    allowed: npt.NDArray[np.bool_],
    reach: FloatArray,
    out_distance: FloatArray,
    out_point: FloatArray,
    out_normal: FloatArray,
    out_shape: IntArray,
    out_part: IntArray,
) -> int:
    r"""Every allowed (robot shape, body part) pair closer than the part's ``reach``.

    Args:
        geoms: :attr:`RobotShapes.geoms`, (R,).
        kind: :attr:`RobotShapes.kind`, (R,).
        size: :attr:`RobotShapes.size`, (R, 3).
        offset: :attr:`RobotShapes.offset`, (R, 3).
        rbound: :attr:`RobotShapes.rbound`, (R,).
        geom_pos: ``data.geom_xpos``, every geom's world position [m], (ngeom, 3).
        geom_mat: ``data.geom_xmat``, every geom's world orientation, (ngeom, 9).
        part_start: One end of each part's core segment [m], (P, 3).
        part_end: The other end [m], (P, 3).
        part_radius: Each part's radius [m], (P,).
        allowed: Which pairs may make rows, (R, P).
        reach: Distance beyond which a part's pairs are skipped [m], (P,).
        out_distance: Surface distance of each pair found [m], length >= R P.
        out_point: Its robot witness point [m], (>= R P, 3).
        out_normal: Its unit normal from the robot towards the part, (>= R P, 3).
        out_shape: Its robot shape index, length >= R P.
        out_part: Its part index, length >= R P.

    Returns:
        The number of pairs found.
    """
    count = 0
    n_parts = part_start.shape[0]
    for i in range(kind.shape[0]):
        g = geoms[i]
        rot = geom_mat[g].reshape(3, 3)
        centre = geom_pos[g] + rot @ offset[i]
        for j in range(n_parts):
            if not allowed[i, j]:
                continue
            h0 = part_start[j]
            h1 = part_end[j]
            mid = 0.5 * (h0 + h1)
            gap = mid - centre
            half_length = 0.5 * math.sqrt((h1 - h0) @ (h1 - h0))
            bound = math.sqrt(gap @ gap) - rbound[i] - half_length - part_radius[j]
            if bound > reach[j]:
                continue
            point = out_point[count]
            normal = out_normal[count]
            if kind[i] == CAPSULE:
                axis = np.array((rot[0, 2], rot[1, 2], rot[2, 2])) * size[i, 1]
                d = _capsule_pair(
                    centre - axis,
                    centre + axis,
                    size[i, 0],
                    h0,
                    h1,
                    part_radius[j],
                    centre,
                    point,
                    normal,
                )
            else:
                d = _box_pair(centre, rot, size[i], h0, h1, part_radius[j], point, normal)
            if d > reach[j]:
                continue
            out_distance[count] = d
            out_shape[count] = i
            out_part[count] = j
            count += 1
    return count


@numba.njit(cache=True)
def _column(
    p: FloatArray,
    dof: int,
    dof_kind: IntArray,
    dof_joint: IntArray,
    dof_axis: IntArray,
    joint_body: IntArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    xmat: FloatArray,
    col: FloatArray,
) -> None:
    """Column ``dof`` of the translational Jacobian of the world point ``p``."""
    kind = dof_kind[dof]
    joint = dof_joint[dof]
    k = dof_axis[dof]
    if kind == 2:  # slide
        col[:] = xaxis[joint]
        return
    if kind == 0 and k < 3:  # free joint, translation: world axes
        col[:] = 0.0
        col[k] = 1.0
        return
    if kind == 3:  # hinge
        axis = xaxis[joint]
    else:  # ball, or a free joint's rotation: the body frame's axes
        m = xmat[joint_body[joint]]
        kk = k if kind == 1 else k - 3
        axis = np.array((m[kk], m[3 + kk], m[6 + kk]))
    r = p - xanchor[joint]
    col[0] = axis[1] * r[2] - axis[2] * r[1]
    col[1] = axis[2] * r[0] - axis[0] * r[2]
    col[2] = axis[0] * r[1] - axis[1] * r[0]


@numba.njit(cache=True)
def point_jacobians(
    points: FloatArray,
    bodies: IntArray,
    chain: npt.NDArray[np.bool_],
    dof_kind: IntArray,
    dof_joint: IntArray,
    dof_axis: IntArray,
    joint_body: IntArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    xmat: FloatArray,
    out: FloatArray,
) -> None:
    """Translational Jacobians of world points fixed to bodies, (k, 3, nv) into ``out``.

    Args:
        points: World points [m], (k, 3).
        bodies: Body each point is fixed to, (k,).
        chain: Whether each degree of freedom moves each body, (nbody, nv).
        dof_kind: Joint type of each degree of freedom (MuJoCo's ``mjtJoint``), (nv,).
        dof_joint: Joint of each degree of freedom, (nv,).
        dof_axis: Index of the degree of freedom within its joint, (nv,).
        joint_body: Body of each joint, (njnt,).
        xanchor: ``data.xanchor``, the joints' anchors [m], (njnt, 3).
        xaxis: ``data.xaxis``, the joints' axes, (njnt, 3).
        xmat: ``data.xmat``, (nbody, 9).
        out: Written, (k, 3, nv).
    """
    col = np.empty(3)
    for i in range(points.shape[0]):
        for dof in range(dof_kind.shape[0]):
            if chain[bodies[i], dof]:
                _column(
                    points[i],
                    dof,
                    dof_kind,
                    dof_joint,
                    dof_axis,
                    joint_body,
                    xanchor,
                    xaxis,
                    xmat,
                    col,
                )
                out[i, :, dof] = col
            else:
                out[i, :, dof] = 0.0


@numba.njit(cache=True)
def distance_gradients(
    points: FloatArray,
    normals: FloatArray,
    bodies: IntArray,
    chain: npt.NDArray[np.bool_],
    dof_kind: IntArray,
    dof_joint: IntArray,
    dof_axis: IntArray,
    joint_body: IntArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    xmat: FloatArray,
    out: FloatArray,
) -> None:
    r"""Gradients :math:`\partial d / \partial q = -n^\top J_{p_r}` of pair distances, (k, nv).

    Args:
        points: Robot witness points [m], (k, 3).
        normals: Unit normals from the robot towards the other body, (k, 3).
        bodies: Robot body of each point, (k,).
        chain: See :func:`point_jacobians`.
        dof_kind: See :func:`point_jacobians`.
        dof_joint: See :func:`point_jacobians`.
        dof_axis: See :func:`point_jacobians`.
        joint_body: See :func:`point_jacobians`.
        xanchor: See :func:`point_jacobians`.
        xaxis: See :func:`point_jacobians`.
        xmat: See :func:`point_jacobians`.
        out: Written, (k, nv).
    """
    col = np.empty(3)
    for i in range(points.shape[0]):
        n = normals[i]
        for dof in range(dof_kind.shape[0]):
            if chain[bodies[i], dof]:
                _column(
                    points[i],
                    dof,
                    dof_kind,
                    dof_joint,
                    dof_axis,
                    joint_body,
                    xanchor,
                    xaxis,
                    xmat,
                    col,
                )
                out[i, dof] = -(n[0] * col[0] + n[1] * col[1] + n[2] * col[2])
            else:
                out[i, dof] = 0.0


class JointChains(NamedTuple):
    """What :func:`point_jacobians` needs from the model, computed once."""

    chain: npt.NDArray[np.bool_]
    dof_kind: IntArray
    dof_joint: IntArray
    dof_axis: IntArray
    joint_body: IntArray

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> JointChains:
        """The degrees of freedom moving each body, and each one's joint and axis."""
        nv = model.nv
        dof_joint = np.asarray(model.dof_jntid, dtype=np.intp).copy()
        dof_kind = np.array([int(model.jnt_type[j]) for j in dof_joint], dtype=np.intp)
        dof_axis = np.array(
            [dof - int(model.jnt_dofadr[dof_joint[dof]]) for dof in range(nv)], dtype=np.intp
        )
        chain = np.zeros((model.nbody, nv), dtype=bool)
        for body in range(model.nbody):
            b = body
            while b > 0:
                start, count = int(model.body_dofadr[b]), int(model.body_dofnum[b])
                if count:
                    chain[body, start : start + count] = True
                b = int(model.body_parentid[b])
        joint_body = np.asarray(model.jnt_bodyid, dtype=np.intp).copy()
        return cls(chain, dof_kind, dof_joint, dof_axis, joint_body)


__all__ = [
    "BOX",
    "CAPSULE",
    "JointChains",
    "RobotShapes",
    "distance_gradients",
    "pair_distances",
    "point_jacobians",
]
