r"""The paths of the further body parts (``Observation.others``), drawn as the hand's is.

The tracked hand's path capsule (:func:`~qp_psdapf.qp.person_parts.hand_path_end`) lets
the arm step out of a hand's way before the hand's lagging velocity estimate says how
fast it comes. A part handed in through ``others`` (the other hand, a second person's)
is guarded like the hand, so it gets the same path: for a measured part at
:math:`c` (its segment's midpoint) moving at :math:`v`, speed :math:`s` at least
``min_speed``, a capsule from :math:`c` to

.. math::

    e = c + \frac{s T + \tfrac12 a T^2}{s}\, v,

as wide as the part (its radius plus half its segment) and at least ``radius``, with
the part's velocity and uncertainty. It is kept from by the arm proper, as path parts
are. One compiled call draws them (numpy took some 110 µs for five parts).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ..human.bodies import MEASURED, PATH, HumanBodies
from .config import ControllerConfig

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


@numba.njit(cache=True)
def draw_paths(
    start: FloatArray,
    end: FloatArray,
    radius: FloatArray,
    velocity: FloatArray,
    uncertainty: FloatArray,
    kind: IntArray,
    person: IntArray,
    params: FloatArray,
) -> tuple[
    FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, IntArray, IntArray, IntArray, int
]:
    """The parts, then the path of each moving measured one (module docstring).

    Args:
        start: Segment starts [m], (N, 3); ``end``, ``radius`` ... ``person`` the
            other :class:`HumanBodies` arrays.
        end: Segment ends [m], (N, 3).
        radius: Radii [m], (N,).
        velocity: Velocities [m/s], (N, 3).
        uncertainty: Uncertainties [m], (N,).
        kind: Kinds, (N,).
        person: People, (N,).
        params: ``(T [s], a [m/s²], min speed [m/s], least radius [m])``.

    Returns:
        The arrays of the parts and paths, each with ``2 N`` rows of which the first
        ``count`` (the last value) are written: the ``N`` parts, then the paths in
        the parts' order; before ``count``, the part each row comes from.
    """
    n = start.shape[0]
    horizon, acceleration, min_speed, least = params[0], params[1], params[2], params[3]
    o_start, o_end, o_velocity = np.empty((2 * n, 3)), np.empty((2 * n, 3)), np.empty((2 * n, 3))
    o_radius, o_uncertainty = np.empty(2 * n), np.empty(2 * n)
    o_kind, o_person = np.empty(2 * n, dtype=np.intp), np.empty(2 * n, dtype=np.intp)
    source = np.empty(2 * n, dtype=np.intp)
    for i in range(n):
        source[i] = i
    o_start[:n], o_end[:n], o_velocity[:n] = start, end, velocity
    o_radius[:n], o_uncertainty[:n], o_kind[:n], o_person[:n] = radius, uncertainty, kind, person
    r = n
    for i in range(n):
        vx, vy, vz = velocity[i, 0], velocity[i, 1], velocity[i, 2]
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        if horizon <= 0.0 or kind[i] != MEASURED or not speed > 0.0 or speed < min_speed:
            continue
        reach = (speed * horizon + 0.5 * acceleration * horizon * horizon) / speed
        half = 0.0
        for k in range(3):
            c = 0.5 * (start[i, k] + end[i, k])
            d = end[i, k] - start[i, k]
            half += d * d
            o_start[r, k] = c
            o_end[r, k] = c + velocity[i, k] * reach
            o_velocity[r, k] = velocity[i, k]
        o_radius[r] = max(radius[i] + 0.5 * math.sqrt(half), least)
        o_uncertainty[r], o_kind[r], o_person[r] = uncertainty[i], PATH, person[i]
        source[r] = i
        r += 1
    return o_start, o_end, o_radius, o_velocity, o_uncertainty, o_kind, o_person, source, r


def with_paths(bodies: HumanBodies, config: ControllerConfig) -> HumanBodies:
    """``bodies`` and the path of each of its measured parts (module docstring).

    Args:
        bodies: The parts (checked: canonical arrays).
        config: Its ``path_horizon`` is :math:`T` [s] (0: no paths),
            ``path_acceleration`` :math:`a` [m/s²], ``path_min_speed`` the speed below
            which a part has no path [m/s], ``hand_radius`` the least radius of a path
            [m], as for the hand's.

    Returns:
        ``bodies`` itself when no part has a path; the paths are named
        ``"<part>.path"``.
    """
    if config.path_horizon <= 0.0 or not bodies.names:
        return bodies
    params = np.array(
        (config.path_horizon, config.path_acceleration, config.path_min_speed, config.hand_radius)
    )
    start, end, radius, velocity, uncertainty, kind, person, source, count = draw_paths(
        bodies.start, bodies.end, bodies.radius, bodies.velocity, bodies.uncertainty,
        bodies.kind, bodies.person, params,
    )  # fmt: skip
    n = len(bodies.names)
    if count == n:
        return bodies
    names = bodies.names
    drawn = tuple(f"{names[i]}.path" for i in source[n:count].tolist())
    return HumanBodies(
        start[:count], end[:count], radius[:count], velocity[:count], uncertainty[:count],
        kind[:count], person[:count], names + drawn, bodies.extra_delay,
    )  # fmt: skip


__all__ = ["draw_paths", "with_paths"]
