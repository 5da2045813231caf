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
are.
"""

from __future__ import annotations

import numpy as np

from ..human.bodies import MEASURED, PATH, HumanBodies
from .config import ControllerConfig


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
    horizon, acceleration = config.path_horizon, config.path_acceleration
    min_speed, radius = config.path_min_speed, config.hand_radius
    if horizon <= 0.0 or not bodies.names:
        return bodies
    speed = np.sqrt(np.einsum("ij,ij->i", bodies.velocity, bodies.velocity))
    moving = (bodies.kind == MEASURED) & (speed > 0.0) & (speed >= min_speed)
    if not moving.any():
        return bodies
    start, end, velocity = bodies.start[moving], bodies.end[moving], bodies.velocity[moving]
    centre = 0.5 * (start + end)
    s = speed[moving]
    reach = (s * horizon + 0.5 * acceleration * horizon * horizon) / s
    half = 0.5 * np.linalg.norm(end - start, axis=1)
    count = int(moving.sum())
    paths = HumanBodies(
        centre,
        centre + velocity * reach[:, None],
        np.maximum(bodies.radius[moving] + half, radius),
        velocity.copy(),
        bodies.uncertainty[moving].copy(),
        np.full(count, PATH, dtype=np.intp),
        bodies.person[moving].copy(),
        tuple(f"{name}.path" for name, m in zip(bodies.names, moving, strict=True) if m),
        bodies.extra_delay,
    )
    return bodies.merged(paths)


__all__ = ["with_paths"]
