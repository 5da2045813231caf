r"""The separation rows of a tick in one compiled call: pairs, choice, gradients, rows.

What :class:`~qp_psdapf.qp.limits.HumanSeparationLimit` and
:class:`~qp_psdapf.qp.limits.EnvironmentClearanceLimit` compute, without the Python
between the steps: :func:`~qp_psdapf.qp.geometry.pair_distances`, then the
``max_rows`` pairs of smallest key (distance less the part's uncertainty; the first
found on ties, as a stable sort), then
:func:`~qp_psdapf.qp.gradients.distance_gradients` and the rows.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ...human.bodies import MEASURED
from ..bounding_capsules import capsule_segments
from ..geometry import pair_distances
from ..gradients import distance_gradients
from .base import NO_BOUND
from .separation_rows import separation_rows

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]

#: The farthest a part's uncertainty takes its reach [m] (a finite number for any).
_FARTHEST = 1e300
#: A measured part less uncertain than this is tracked: with more than one hand its
#: nearest pair always has a row (:func:`choose_rows_per_part`) [m].
TRACKED_UNCERTAINTY = 0.05


@numba.njit(cache=True, inline="always")
def relax(G: FloatArray, h: FloatArray, first: int) -> None:
    """Rows from ``first`` on relaxed: :math:`G = 0`, :math:`h =` ``NO_BOUND``."""
    for r in range(first, G.shape[0]):
        h[r] = NO_BOUND
        for dof in range(G.shape[1]):
            G[r, dof] = 0.0


@numba.njit(cache=True)
def fastest_speed(velocity: FloatArray) -> float:
    """The largest row norm of ``velocity`` (n, 3) [m/s] (0 for none; NaN propagates)."""
    fastest = 0.0
    for i in range(velocity.shape[0]):
        v = velocity[i, 0] * velocity[i, 0] + velocity[i, 1] * velocity[i, 1]
        v += velocity[i, 2] * velocity[i, 2]
        if math.isnan(v):  # NaN propagates, as numpy's max does
            return math.nan
        fastest = max(fastest, v)
    return math.sqrt(fastest)


@numba.njit(cache=True, inline="always")
def choose_rows(key: FloatArray, count: int, chosen: IntArray) -> int:
    """The indices of the ``len(chosen)`` smallest of ``key[:count]`` into ``chosen``.

    Ascending, the first index first on ties (a stable sort's order).

    Returns:
        How many were chosen.
    """
    return _fill_by_key(key, count, np.zeros(count, dtype=np.bool_), chosen, 0)


@numba.njit(cache=True, inline="always")
def _fill_by_key(key: FloatArray, count: int, used: BoolArray, chosen: IntArray, k: int) -> int:
    """``chosen[k:]`` from the smallest keys not ``used`` yet, ascending; the count chosen.

    The first index first on ties (a stable sort's order); ``used`` is marked.
    """
    while k < min(count, chosen.shape[0]):
        best = -1
        for i in range(count):
            if not used[i] and (best < 0 or key[i] < key[best]):
                best = i
        used[best] = True
        chosen[k] = best
        k += 1
    return k


@numba.njit(cache=True, inline="always")
def choose_rows_per_part(
    key: FloatArray,
    part: IntArray,
    part_kind: IntArray,
    uncertainty: FloatArray,
    count: int,
    chosen: IntArray,
) -> int:
    """:func:`choose_rows`, but every tracked part found first gets its nearest pair's row.

    A tracked part is a measured one whose ``uncertainty`` [m] is below
    :data:`TRACKED_UNCERTAINTY`. Their nearest pairs come first (ascending key, while
    rows remain), then the other pairs by key: one part's many pairs (a long path
    through the arm) never leave a tracked hand or forearm, met by the arm at the same
    time, without a row. A lost track's wide set needs no such place: its pairs' keys
    are the lowest there are.

    Returns:
        How many were chosen.
    """
    budget, n_parts = chosen.shape[0], part_kind.shape[0]
    nearest = np.full(n_parts, -1, dtype=np.intp)
    for i in range(count):
        j = part[i]
        tracked = part_kind[j] == MEASURED and uncertainty[j] < TRACKED_UNCERTAINTY
        if tracked and (nearest[j] < 0 or key[i] < key[nearest[j]]):
            nearest[j] = i
    used = np.zeros(count, dtype=np.bool_)
    k = 0
    while k < budget:  # the parts' nearest pairs, ascending
        best = -1
        for j in range(n_parts):
            i = nearest[j]
            if i >= 0 and not used[i] and (best < 0 or key[i] < key[best]):
                best = i
        if best < 0:
            break
        used[best] = True
        chosen[k] = best
        k += 1
    return _fill_by_key(key, count, used, chosen, k)  # then the rest, ascending


@numba.njit(cache=True)
def human_rows(
    shape_geoms: IntArray,
    shape_kind: IntArray,
    shape_size: FloatArray,
    shape_offset: FloatArray,
    shape_rbound: FloatArray,
    shape_bodies: IntArray,
    geom_pos: FloatArray,
    geom_mat: FloatArray,
    part_start: FloatArray,
    part_end: FloatArray,
    part_radius: FloatArray,
    part_velocity: FloatArray,
    part_uncertainty: FloatArray,
    part_kind: IntArray,
    allowed: BoolArray,
    detection: float,
    max_uncertainty: float,
    every_part: bool,
    chain: BoolArray,
    dof_kind: IntArray,
    dof_joint: IntArray,
    dof_axis: IntArray,
    joint_body: IntArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    xmat: FloatArray,
    acceleration: FloatArray,
    robot_velocity: FloatArray,
    params: FloatArray,
    pair_distance: FloatArray,
    pair_point: FloatArray,
    pair_normal: FloatArray,
    pair_shape: IntArray,
    pair_part: IntArray,
    chosen: IntArray,
    G: FloatArray,
    h: FloatArray,
    bound: FloatArray,
    kinds: IntArray,
    closest_measured: FloatArray,
) -> int:
    """The human-separation rows (see the module docstring) into ``G``, ``h``, ``bound``.

    Arguments are those of :func:`~qp_psdapf.qp.geometry.pair_distances`,
    :func:`~qp_psdapf.qp.gradients.distance_gradients` and
    :func:`~qp_psdapf.qp.limits.separation_rows.separation_rows`, but for the part
    uncertainty, capped here at ``max_uncertainty`` [m] past the part's nearest pair
    distance, and each part's reach, the ``detection`` distance [m] plus its
    uncertainty; with ``every_part`` (more than one hand) each tracked part's nearest
    pair has a row before the other pairs take theirs (:func:`choose_rows_per_part`);
    ``chosen`` receives the
    chosen pairs' indices in the pair buffers (its length is the most rows), ``kinds``
    each row's part kind, ``closest_measured[0]`` the smallest distance among the rows
    of measured parts (``inf``: none). Their tuples come spread (``shape_*``: the
    :class:`~qp_psdapf.qp.shapes.ShapeArrays`; ``dof_kind`` ... ``xmat``: the
    :data:`~qp_psdapf.qp.gradients.Joints`; ``pair_*``: the
    :data:`~qp_psdapf.qp.geometry.PairBuffers`): numba's dispatcher types an array
    argument at once but a tuple element by element, some 3 µs a call here.

    Rows past those written are relaxed (:math:`G = 0`, :math:`h =` ``NO_BOUND``).

    Returns:
        The number of rows written.
    """
    shapes = (shape_geoms, shape_kind, shape_size, shape_offset, shape_rbound)
    joints = (dof_kind, dof_joint, dof_axis, joint_body, xanchor, xaxis, xmat)
    buffers = (pair_distance, pair_point, pair_normal, pair_shape, pair_part)
    distance, point, normal, shape, part = buffers
    closest_measured[0] = np.inf
    relax(G, h, 0)
    # Every pair a part's set may reach is in reach, however far its centre is.
    reach = detection + np.minimum(part_uncertainty, _FARTHEST)
    found = pair_distances(
        shapes, geom_pos, geom_mat, part_start, part_end, part_radius, allowed, reach, buffers
    )
    if found == 0:
        return 0
    # A set reaching more than max_uncertainty past the robot counts as reaching just
    # that far past its nearest point: the rows are as violated, in numbers that the
    # solvers take.
    nearest = np.full(part_uncertainty.shape[0], np.inf)
    for i in range(found):
        nearest[part[i]] = min(nearest[part[i]], max(distance[i], 0.0))
    uncertainty = np.minimum(part_uncertainty, nearest + max_uncertainty)
    key = np.empty(found)
    for i in range(found):
        key[i] = distance[i] - uncertainty[part[i]]
    if every_part:
        k = choose_rows_per_part(key, part, part_kind, uncertainty, found, chosen)
    else:
        k = choose_rows(key, found, chosen)
    rows = chosen[:k]
    gradient = np.empty((k, G.shape[1]))
    bodies = shape_bodies[shape[rows]]
    distance_gradients(point[rows], normal[rows], bodies, chain, joints, gradient)
    separation_rows(
        distance[rows], normal[rows], part[rows], gradient, part_velocity, part_kind,
        uncertainty, acceleration, robot_velocity, params, G[:k], h[:k], bound[:k],
    )  # fmt: skip
    relax(G, h, k)
    for r in range(k):
        i = rows[r]
        kinds[r] = part_kind[part[i]]
        if kinds[r] == MEASURED and distance[i] < closest_measured[0]:
            closest_measured[0] = distance[i]
    return k


@numba.njit(cache=True)
def environment_rows(
    shape_geoms: IntArray,
    shape_kind: IntArray,
    shape_size: FloatArray,
    shape_offset: FloatArray,
    shape_rbound: FloatArray,
    capsule_geoms: IntArray,
    capsule_bodies: IntArray,
    local_start: FloatArray,
    local_end: FloatArray,
    capsule_radius: FloatArray,
    geom_pos: FloatArray,
    geom_mat: FloatArray,
    allowed: BoolArray,
    reach: FloatArray,
    chain: BoolArray,
    dof_kind: IntArray,
    dof_joint: IntArray,
    dof_axis: IntArray,
    joint_body: IntArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    xmat: FloatArray,
    clearance: float,
    gain: float,
    start: FloatArray,
    end: FloatArray,
    pair_distance: FloatArray,
    pair_point: FloatArray,
    pair_normal: FloatArray,
    pair_shape: IntArray,
    pair_part: IntArray,
    chosen: IntArray,
    G: FloatArray,
    h: FloatArray,
    row_distance: FloatArray,
) -> int:
    r"""The environment's rows (:class:`~qp_psdapf.qp.limits.EnvironmentClearanceLimit`).

    The robot's bounding capsules against the environment's shapes, the closest
    pairs, :math:`G = -\nabla d`, :math:`h = \max(\xi_e (d - c), 0)`; rows past
    those written are relaxed. The tuples are spread as in :func:`human_rows`;
    ``start`` and ``end`` receive the capsules' world segments.

    Returns:
        The number of rows written.
    """
    shapes = (shape_geoms, shape_kind, shape_size, shape_offset, shape_rbound)
    joints = (dof_kind, dof_joint, dof_axis, joint_body, xanchor, xaxis, xmat)
    buffers = (pair_distance, pair_point, pair_normal, pair_shape, pair_part)
    relax(G, h, 0)
    capsule_segments(capsule_geoms, local_start, local_end, geom_pos, geom_mat, start, end)
    distance, point, normal, _, part = buffers
    found = pair_distances(
        shapes, geom_pos, geom_mat, start, end, capsule_radius, allowed, reach, buffers
    )
    if found == 0:
        return 0
    k = choose_rows(distance, found, chosen)
    rows = chosen[:k]
    # The robot's witness point is on its capsule, across the gap; the distance grows as
    # it moves along the normal (from the environment towards the robot).
    witness = np.empty((k, 3))
    away = np.empty((k, 3))
    for r in range(k):
        i = rows[r]
        for c in range(3):
            witness[r, c] = point[i, c] + normal[i, c] * distance[i]
            away[r, c] = -normal[i, c]
    gradient = np.empty((k, G.shape[1]))
    distance_gradients(witness, away, capsule_bodies[part[rows]], chain, joints, gradient)
    relax(G, h, k)
    for r in range(k):
        d = distance[rows[r]]
        row_distance[r] = d
        h[r] = max(gain * (d - clearance), 0.0)
        for dof in range(G.shape[1]):
            G[r, dof] = -gradient[r, dof]
    return k


__all__ = [
    "choose_rows",
    "choose_rows_per_part",
    "environment_rows",
    "fastest_speed",
    "human_rows",
    "relax",
]
