"""Head (or eyes-only) turns, and the reach that follows a turn.

A turn goes out over ``duration``, is held for ``hold`` and comes back over
``back``, each leg with the minimum-jerk profile
(:func:`~qp_psdapf.sim.person.min_jerk`). ``gaze_only`` turns move the eyes and
leave the head still (the paper's sub-22° turns). Angles are the person's, as in
:mod:`qp_psdapf.human.attention`: yaw positive to the person's left, pitch
positive up [rad].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...core.exceptions import ConfigError
from ...core.vectors import Vec3Like, vec3
from .reaches import MinimumJerkReach, min_jerk


@dataclass(frozen=True)
class HeadTurn:
    """One head (or eyes-only) turn: out, hold, back.

    Attributes:
        start: Time the turn starts [s].
        duration: Time to turn out [s] (> 0).
        hold: Time held at the full turn [s] (>= 0; ``math.inf`` never turns back).
        back: Time to turn back to facing the robot [s] (> 0).
        yaw: Horizontal turn [rad], + = the person's left (world -y); |yaw| < 90°.
        pitch: Vertical turn [rad], + = up; |pitch| < 90°.
        gaze_only: Only the eyes turn, the head stays facing the robot (the
            paper's turns below 22°).
    """

    start: float
    duration: float
    hold: float
    back: float
    yaw: float
    pitch: float = 0.0
    gaze_only: bool = False

    def __post_init__(self) -> None:
        if not math.isfinite(self.start):
            raise ConfigError(f"HeadTurn: start must be finite, got {self.start!r}")
        for name in ("duration", "back"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"HeadTurn: {name} must be > 0 s, got {value!r}")
        if not self.hold >= 0.0:
            raise ConfigError(f"HeadTurn: hold must be >= 0 s, got {self.hold!r}")
        for name in ("yaw", "pitch"):
            value = getattr(self, name)
            if not (math.isfinite(value) and abs(value) < 0.5 * math.pi):
                raise ConfigError(f"HeadTurn: {name} must be finite and within ±90°")

    @property
    def magnitude(self) -> float:
        r"""Combined turn :math:`\sqrt{yaw^2 + pitch^2}` [rad]."""
        return math.hypot(self.yaw, self.pitch)

    @property
    def end(self) -> float:
        """Time the head faces the robot again [s] (``inf`` when held forever)."""
        return self.start + self.duration + self.hold + self.back

    def fraction(self, t: float) -> float:
        """Fraction of the full turn reached at ``t`` [s], in [0, 1] [-]."""
        return turn_fraction(
            t, self.start, self.duration, self.start + self.duration + self.hold, self.back
        )


def turn_fraction(t: float, t0: float, out: float, t_back: float, back: float) -> float:
    """Fraction of a turn reached at ``t``, from its timing in plain floats.

    Args:
        t: Time [s].
        t0: Start of the turn [s].
        out: Time to turn out [s] (> 0).
        t_back: Start of the turn back [s].
        back: Time to turn back [s] (> 0).

    Returns:
        The fraction of the full turn, in [0, 1] [-].
    """
    if t <= t0:
        return 0.0
    if t < t0 + out:
        return min_jerk((t - t0) / out)[0]
    if t <= t_back:
        return 1.0
    if t < t_back + back:
        return 1.0 - min_jerk((t - t_back) / back)[0]
    return 0.0


def reach_after_turn(
    turn: HeadTurn,
    lead: float,
    amplitude: float,
    direction_world: Vec3Like,
    duration: float,
    *,
    origin: Vec3Like | None = None,
) -> MinimumJerkReach:
    """A reach that follows a head turn: people look before they reach.

    Args:
        turn: The head turn.
        lead: Delay from the turn's start to the reach's start [s] (>= 0).
        amplitude: Reach length [m] (>= 0).
        direction_world: Direction of the reach in the world frame (non-zero;
            normalised here), e.g. ``DEFAULT_HUMAN_FRAME.to_world((1, 0))`` for a
            reach to the person's left.
        duration: Movement time [s] (> 0).
        origin: Hand centre at the reach's start [m]; given, the reach's target is
            absolute (``origin + amplitude * direction``); otherwise it is a
            ``relative`` displacement from wherever the hand is then.

    Returns:
        The reach, starting at ``turn.start + lead``.
    """
    if not (math.isfinite(lead) and lead >= 0.0):
        raise ConfigError(f"reach_after_turn: lead must be >= 0 s, got {lead!r}")
    if not (math.isfinite(amplitude) and amplitude >= 0.0):
        raise ConfigError(f"reach_after_turn: amplitude must be >= 0 m, got {amplitude!r}")
    d = np.asarray(vec3("reach_after_turn: direction_world", direction_world))
    n = float(np.linalg.norm(d))
    if n < 1e-12:
        raise ConfigError("reach_after_turn: direction_world must be non-zero")
    step = d * (amplitude / n)
    if origin is None:
        return MinimumJerkReach(turn.start + lead, duration, tuple(step), relative=True)
    target = np.asarray(vec3("reach_after_turn: origin", origin)) + step
    return MinimumJerkReach(turn.start + lead, duration, tuple(target))


__all__ = ["HeadTurn", "reach_after_turn", "turn_fraction"]
