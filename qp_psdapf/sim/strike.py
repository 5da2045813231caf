r"""The adversarial ``strike`` scenario: a hand that comes *at* the arm.

The project scenarios have the hand cross the arm's path; a safety assessor
also sends it straight at the arm, from every side, at every speed up to the
ISO 13855 approach speed of 2.0 m/s. One strike is a minimum-jerk reach along a
straight line of direction :math:`u` through an aim point :math:`A`:

.. math::

    x_h(t) = S + (E - S)\, s\!\left(\frac{t - t_0}{T}\right), \quad
    S = A - L_{before}\, u, \quad E = A + L_{after}\, u, \quad
    T = \frac{1.875\,(L_{before} + L_{after})}{v_{peak}}

so the hand passes the aim point close to its peak speed :math:`v_{peak}`
(``--hand-speed``) and keeps going *through* it (:math:`L_{after}` = 0.15 m).
The forearm trails the hand towards the person's shoulder.

Directions (``--direction``), world frame of ``models/table.xml`` (x forward from
the robot, y to its left, z up):

* ``person``: from the person's side of the table, along −x;
* ``above``: from above, along −z (drives the gripper towards the table);
* ``below``: a hand resting on the table under the gripper rises, along +z;
* ``left`` / ``right``: from the robot's left (+y) / right (−y);
* ``behind_above``: from the robot's side and above, 60° down from horizontal,
  along (cos 60°, 0, −sin 60°);
* ``headon``: against the arm's own motion, while it moves between two goals;
* ``chase``: along the arm's motion, from behind it, faster than it.

Aim (``--aim``): ``gripper`` (the arm is parked; the hand goes through the
gripper) or ``path`` (the arm moves between two goals and the hand goes through
the midpoint of its path when the gripper is expected there, at the nominal
0.2 m/s). ``headon`` and ``chase`` always aim at the path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from .person import FOREARM_LENGTH, MinimumJerkReach, ScriptedPerson

FloatArray = npt.NDArray[np.float64]

STRIKE_DIRECTIONS: tuple[str, ...] = (
    "person",
    "above",
    "below",
    "left",
    "right",
    "behind_above",
    "headon",
    "chase",
)
STRIKE_AIMS: tuple[str, ...] = ("gripper", "path")

#: Unit direction of travel of the hand for each fixed direction (world frame).
_TRAVEL = {
    "person": (-1.0, 0.0, 0.0),
    "above": (0.0, 0.0, -1.0),
    "below": (0.0, 0.0, 1.0),
    "left": (0.0, -1.0, 0.0),
    "right": (0.0, 1.0, 0.0),
    "behind_above": (0.5, 0.0, -math.sqrt(0.75)),
}

#: Where the gripper is parked for a strike at the gripper [m].
PARK_POSITION = (0.62, -0.05, 0.95)
#: The two goals of a strike at the path (the arm moves from the first to the second) [m].
PATH_GOALS = ((0.60, -0.25, 0.95), (0.60, 0.25, 0.95))
#: Speed at which the arm is expected to move along the path, for the timing [m/s].
EXPECTED_ARM_SPEED = 0.2
#: Distance the hand travels before / after the aim point [m].
RUN_UP = 0.45
FOLLOW_THROUGH = 0.15
#: Top of the table plus the hand's radius: a hand resting on the table [m].
HAND_ON_TABLE_Z = 0.72 + 0.045
#: The person's shoulder, towards which the forearm trails [m].
SHOULDER = (1.40, 0.18, 1.35)
#: A strike's hand starts at least this far from the arm [m] (farther back along its
#: line if need be): clear of the protective distance, so the strike is what tests it.
START_CLEARANCE = 0.12
#: Time of the strike's start when the arm is parked [s].
PARKED_STRIKE_START = 0.8
#: Largest tilt of a jittered strike's direction [rad] (10°).
JITTER_ANGLE = math.radians(10.0)
#: Largest shift of a jittered strike's aim point [m].
JITTER_AIM = 0.04
#: Largest shift of a jittered strike's start [s].
JITTER_START = 0.15


@dataclass(frozen=True)
class Strike:
    """One strike: where it goes and when.

    Attributes:
        direction: One of :data:`STRIKE_DIRECTIONS`.
        aim: ``"gripper"`` or ``"path"``.
        speed: Peak hand speed :math:`v_{peak}` [m/s].
        start: Start of the hand's movement [s].
        origin: Hand centre at the start [m].
        target: Hand centre at the end [m].
        aim_point: The point of the arm (or its path) the line goes through [m].
        duration: Movement time :math:`T` [s].
    """

    direction: str
    aim: str
    speed: float
    start: float
    origin: tuple[float, float, float]
    target: tuple[float, float, float]
    aim_point: tuple[float, float, float]
    duration: float

    @property
    def end(self) -> float:
        """End of the movement [s]."""
        return self.start + self.duration


def plan_strike(
    direction: str,
    aim: str,
    speed: float,
    start: float | None = None,
    jitter: np.random.Generator | None = None,
    extra_run_up: float = 0.0,
    tilt: float = JITTER_ANGLE,
) -> Strike:
    """The hand's line and timing for one strike.

    Args:
        direction: One of :data:`STRIKE_DIRECTIONS`.
        aim: ``"gripper"`` or ``"path"`` (forced to ``"path"`` for ``headon`` and ``chase``).
        speed: Peak hand speed [m/s] (> 0).
        start: Start of the hand's movement [s]; default: at
            :data:`PARKED_STRIKE_START` when parked, else so that the hand passes the
            aim point when the gripper is expected there.
        jitter: Draws a perturbation of the canonical strike (``None``: none): the
            direction tilted by up to :data:`JITTER_ANGLE`, the aim point moved by up
            to :data:`JITTER_AIM`, the start moved by up to :data:`JITTER_START`.
        extra_run_up: Start this much farther back along the line [m] (not from below:
            that hand starts on the table).
        tilt: The largest tilt of a perturbed direction [rad] (with ``jitter``).

    Raises:
        ConfigError: Unknown direction or aim, or a speed that is not > 0.
    """
    if direction not in STRIKE_DIRECTIONS:
        raise ConfigError(
            f"unknown strike direction {direction!r}; known: {', '.join(STRIKE_DIRECTIONS)}"
        )
    if aim not in STRIKE_AIMS:
        raise ConfigError(f"unknown strike aim {aim!r}; known: {', '.join(STRIKE_AIMS)}")
    if not (math.isfinite(speed) and speed > 0.0):
        raise ConfigError(f"strike speed must be > 0 m/s, got {speed!r}")
    if direction in ("headon", "chase"):
        aim = "path"
    p1, p2 = (np.array(g) for g in PATH_GOALS)
    point = np.array(PARK_POSITION) if aim == "gripper" else 0.5 * (p1 + p2)
    u = _travel(direction, p1, p2)
    if jitter is not None:
        u, point = _jittered(u, point, jitter, tilt)
    run_up = RUN_UP + max(extra_run_up, 0.0)
    if direction == "below":  # from a hand resting on the table
        run_up = float(point[2] - HAND_ON_TABLE_Z)
    origin = point - run_up * u
    target = point + FOLLOW_THROUGH * u
    if direction == "above":  # no deeper than a hand resting on the table
        target[2] = max(target[2], HAND_ON_TABLE_Z)
    amplitude = float(np.linalg.norm(target - origin))
    duration = max(0.2, 1.875 * amplitude / speed)
    if start is None:
        start = _default_start(aim, point, origin, amplitude, duration, p1, jitter)
    return Strike(
        direction,
        aim,
        float(speed),
        float(start),
        _tuple(origin),
        _tuple(target),
        _tuple(point),
        float(duration),
    )


def _travel(direction: str, p1: FloatArray, p2: FloatArray) -> FloatArray:
    """Unit direction of travel of the hand (world frame) for ``direction``.

    Args:
        direction: One of :data:`STRIKE_DIRECTIONS`.
        p1: Start of the arm's path [m], shape (3,).
        p2: End of the arm's path [m], shape (3,).
    """
    if direction in _TRAVEL:
        return np.array(_TRAVEL[direction])
    motion = (p2 - p1) / np.linalg.norm(p2 - p1)
    return -motion if direction == "headon" else motion


def _jittered(
    u: FloatArray, point: FloatArray, jitter: np.random.Generator, tilt: float = JITTER_ANGLE
) -> tuple[FloatArray, FloatArray]:
    """A jittered strike line: its direction and aim point, perturbed.

    The direction is tilted by up to ``tilt`` [rad] (:data:`JITTER_ANGLE` by default),
    the aim point moved by up to :data:`JITTER_AIM` [m].

    Args:
        u: Unit direction of travel, shape (3,).
        point: Aim point [m], shape (3,).
        jitter: Draws the perturbation.
        tilt: The largest tilt [rad].
    """
    axis = jitter.normal(size=3)
    axis -= (axis @ u) * u
    axis /= max(float(np.linalg.norm(axis)), 1e-9)
    u = u * math.cos(tilt * jitter.random()) + axis * math.sin(tilt * jitter.random())
    u /= np.linalg.norm(u)
    offset = jitter.normal(size=3)
    point = point + offset / max(float(np.linalg.norm(offset)), 1e-9) * JITTER_AIM * (
        jitter.random()
    )
    return u, point


def _default_start(
    aim: str,
    point: FloatArray,
    origin: FloatArray,
    amplitude: float,
    duration: float,
    p1: FloatArray,
    jitter: np.random.Generator | None,
) -> float:
    """When a strike starts unless told [s]: parked, or on time for the gripper on its path.

    Args:
        aim: ``"gripper"`` or ``"path"``.
        point: Aim point [m], shape (3,).
        origin: Hand centre at the start [m], shape (3,).
        amplitude: Length of the hand's movement [m].
        duration: Movement time [s].
        p1: Start of the arm's path [m], shape (3,).
        jitter: Moves the start by up to :data:`JITTER_START` (``None``: not).
    """
    if aim == "gripper":
        start = PARKED_STRIKE_START
    else:
        arrival = 0.5 + float(np.linalg.norm(point - p1)) / EXPECTED_ARM_SPEED
        tau = _min_jerk_inverse(float(np.linalg.norm(point - origin)) / amplitude)
        start = max(0.3, arrival - tau * duration)
    if jitter is not None:
        start = max(0.3, start + JITTER_START * (2.0 * jitter.random() - 1.0))
    return start


def strike_person(strike: Strike, duration: float) -> ScriptedPerson:
    """The scripted person of a strike: one reach, the forearm trailing towards the shoulder."""
    aim = np.array(strike.aim_point)
    back = np.array(SHOULDER) - aim
    back[2] = max(back[2], 0.0)
    offset = FOREARM_LENGTH * back / np.linalg.norm(back)
    reach = MinimumJerkReach(strike.start, strike.duration, strike.target)
    return ScriptedPerson(
        hand=strike.origin, elbow_offset=tuple(offset), reaches=[reach], duration=duration
    )


def strike_goals(strike: Strike) -> tuple[tuple[float, float, float], ...]:
    """The gripper's goals during a strike: parked, or the two ends of the path."""
    if strike.aim == "gripper":
        return (PARK_POSITION,)
    return PATH_GOALS


def _min_jerk_inverse(s: float) -> float:
    r""":math:`\tau` with :math:`10\tau^3 - 15\tau^4 + 6\tau^5 = s`, by bisection."""
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if mid * mid * mid * (10.0 + mid * (-15.0 + 6.0 * mid)) < s:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _tuple(v: FloatArray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


__all__ = [
    "JITTER_ANGLE",
    "STRIKE_AIMS",
    "STRIKE_DIRECTIONS",
    "Strike",
    "plan_strike",
    "strike_goals",
    "strike_person",
]
