"""The ``random`` scenario: a random person and a random two-goal task, for Monte Carlo runs."""

from __future__ import annotations

import numpy as np

from ..person import random_person
from ..runner import EpisodeSpec
from .building import episode_spec, face_stream
from .options import ScenarioOptions

#: Where random reaches may end: the person's half of the table and the middle,
#: where the arm works too [m].
_RANDOM_REACH_BOX = ((0.65, 1.15), (-0.45, 0.45), (0.80, 1.05))

#: Candidate gripper goals over the table for random episodes [m].
_RANDOM_GOALS = (
    (0.62, -0.15, 0.90),
    (0.70, 0.00, 0.95),
    (0.78, 0.18, 0.92),
    (0.86, 0.30, 0.92),
    (0.75, -0.25, 0.92),
    (0.82, -0.05, 0.95),
    (0.88, 0.10, 0.98),
    (0.72, 0.25, 0.95),
)


def random(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """A random person and a random two-goal task (Monte Carlo): reach one point, then another."""
    options = options or ScenarioOptions()
    rng = np.random.default_rng([seed, 0])
    duration = options.duration or 8.0
    kwargs: dict[str, object] = {"duration": max(duration, 3.0)}  # the sampler needs 3 s
    if options.hand_speed is not None:
        kwargs["peak_speed_range"] = (options.hand_speed, options.hand_speed)
    kwargs["box"] = _RANDOM_REACH_BOX
    person = random_person(rng, **kwargs)  # type: ignore[arg-type]
    picks = rng.choice(len(_RANDOM_GOALS), size=2, replace=False)
    goals = tuple(_RANDOM_GOALS[i] for i in picks)
    face = face_stream(person, seed, options, dropout_rate=0.1)
    return episode_spec("random", seed, person, face, goals, duration)


__all__ = ["random"]
