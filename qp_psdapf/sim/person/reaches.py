r"""Minimum-jerk hand movements: the profile and one reach.

The hand follows the minimum-jerk profile
:math:`s(\tau) = 10\tau^3 - 15\tau^4 + 6\tau^5`, :math:`\tau = (t - t_0)/T`,
whose peak speed is :math:`1.875\,A/T` at :math:`\tau = 1/2`. Reaches that
overlap in time *superpose* (Flash and Henis, 1991): each adds its displacement
from the previous reach's target, so the hand always ends at the latest target
and its velocity stays continuous (:class:`~qp_psdapf.sim.person.ScriptedPerson`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.exceptions import ConfigError
from ...core.vectors import Vec3Like, vec3

MIN_JERK_PEAK = 1.875
"""Peak of :math:`ds/d\\tau` of the minimum-jerk profile (at :math:`\\tau = 1/2`) [-]."""


def min_jerk(tau: float) -> tuple[float, float, float]:
    r"""The minimum-jerk profile and its first two derivatives with respect to :math:`\tau`.

    .. math::

        s = 10\tau^3 - 15\tau^4 + 6\tau^5, \quad
        s' = 30\tau^2 (1 - \tau)^2, \quad
        s'' = 60\tau (1 - \tau)(1 - 2\tau)

    Args:
        tau: Normalised time :math:`(t - t_0)/T` [-]; clamped to [0, 1].

    Returns:
        ``(s, ds/dtau, d2s/dtau2)`` [-].
    """
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    t2 = tau * tau
    u = 1.0 - tau
    return (
        t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau)),
        30.0 * t2 * u * u,
        60.0 * tau * u * (1.0 - 2.0 * tau),
    )


@dataclass(frozen=True)
class MinimumJerkReach:
    """One minimum-jerk hand movement.

    Attributes:
        start: Start time [s].
        duration: Movement time :math:`T` [s] (> 0).
        target: Hand centre at the end [m], world frame; or, when ``relative``, the
            displacement from where the hand is at ``start`` [m]. Stored as a tuple.
        relative: ``target`` is a displacement rather than a position.
    """

    start: float
    duration: float
    target: Vec3Like
    relative: bool = False

    def __post_init__(self) -> None:
        if not math.isfinite(self.start):
            raise ConfigError(f"MinimumJerkReach: start must be finite, got {self.start!r}")
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ConfigError(f"MinimumJerkReach: duration must be > 0 s, got {self.duration!r}")
        object.__setattr__(self, "target", vec3("MinimumJerkReach: target", self.target))

    @property
    def end(self) -> float:
        """Time the movement ends [s]."""
        return self.start + self.duration


__all__ = ["MIN_JERK_PEAK", "MinimumJerkReach", "min_jerk"]
