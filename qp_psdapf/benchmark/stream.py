"""The benchmark's stream: the hand beside the gripper, its elbow, the goals, other people.

What every timed controller is handed, tick by tick (:mod:`~qp_psdapf.benchmark.run`),
and what ``experiments/tick_floor.py`` replays.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from ..human import FaceState
from ..human.bodies import BodyPart, HumanBodies
from ..qp import Observation, TrackedPoint

FloatArray = npt.NDArray[np.float64]

#: The control period of the stream [s].
DT = 0.01

#: Where the benchmark's elbow is from its hand [m].
_ELBOW = np.array([0.25, 0.0, 0.0])
_ELBOW.setflags(write=False)


def hand_path(x0: FloatArray) -> Callable[[float], FloatArray]:
    """The benchmark's hand: beside and in front of the gripper, 10–25 cm away."""

    def hand_at(t: float) -> FloatArray:
        phase = 2.0 * math.pi * 0.5 * t
        return x0 + np.array(
            [
                0.22 - 0.08 * math.sin(phase),
                0.12 * math.cos(phase),
                0.04 + 0.05 * math.sin(2 * phase),
            ]
        )

    return hand_at


def tracked_observation(
    t: float,
    q: FloatArray,
    goal: FloatArray,
    hand: FloatArray,
    velocity: FloatArray,
    face: FaceState,
    others: HumanBodies | None = None,
    qdot: FloatArray | None = None,
) -> Observation:
    """One controller's observation at ``t`` [s].

    The hand [m] with its velocity [m/s], the elbow 25 cm behind it along +x, ``goal``
    [m], ``face``, ``others`` and the joints' measured velocity ``qdot`` [rad/s, m/s]
    (``None``: not measured).
    """
    return Observation(
        t=t, q=q, goal=goal, hand=TrackedPoint(t, hand, velocity),
        elbow=TrackedPoint(t, hand + _ELBOW), face=face, others=others, qdot=qdot,
    )  # fmt: skip


def goal_at(x0: FloatArray, t: float) -> FloatArray:
    """Goals alternating every 2 s between two points 15 cm apart, so nobody idles."""
    return x0 + (np.array([0.12, 0.08, -0.10]) if int(t // 2.0) % 2 == 0 else np.zeros(3))


def other_parts(hand: FloatArray, velocity: FloatArray, people: int) -> HumanBodies:
    """The other parts of the scaling runs.

    The first person's second hand and forearm; with ``people=2`` also a second person
    beside them: two hands, two forearms and a head.
    """
    parts = []
    offsets = [np.array([0.0, -0.3, 0.0])]
    if people > 1:
        offsets += [np.array([0.1, 0.35, 0.05]), np.array([0.1, 0.6, 0.0])]
    for i, offset in enumerate(offsets):
        centre = hand + offset
        person = 0 if i == 0 else 1
        parts.append(BodyPart.sphere(centre, 0.045, velocity, person=person, name=f"hand{i}"))
        parts.append(
            BodyPart.capsule(
                centre + np.array([0.06, 0.0, 0.0]),
                centre + np.array([0.28, 0.0, 0.0]),
                0.035,
                velocity,
                person=person,
                name=f"forearm{i}",
            )
        )
    if people > 1:
        head = hand + np.array([0.55, 0.45, 0.55])
        parts.append(BodyPart.sphere(head, 0.10, person=1, name="head"))
    return HumanBodies.of(parts)


__all__ = ["DT", "goal_at", "hand_path", "other_parts", "tracked_observation"]
