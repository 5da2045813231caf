"""The ``strike`` scenario (:mod:`~qp_psdapf.sim.strike`), and random strikes for Monte Carlo."""

from __future__ import annotations

import dataclasses
import functools
import math

import mujoco
import numpy as np
import numpy.typing as npt

from ...core.names import HAND_BODY, HEAD_BODY, SECOND_HAND_BODY
from ...safety.escapes import gripper_ik
from ...safety.meter import SeparationMeter
from ..person import Person, TwoHandedPerson
from ..runner import EpisodeSpec
from ..strike import (
    JITTER_ANGLE,
    START_CLEARANCE,
    STRIKE_AIMS,
    STRIKE_DIRECTIONS,
    plan_strike,
    strike_goals,
    strike_person,
)
from .building import episode_spec, face_stream
from .options import DEFAULT_STRIKE_SPEED, ScenarioOptions
from .scene import scenario_model

FloatArray = npt.NDArray[np.float64]


def strike(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """The adversarial strike: the hand comes straight at the arm (:mod:`~qp_psdapf.sim.strike`)."""
    options = options or ScenarioOptions()
    speed = options.hand_speed or DEFAULT_STRIKE_SPEED
    model = scenario_model()
    tilt = JITTER_ANGLE if options.strike_tilt is None else math.radians(options.strike_tilt)
    # Seed 0 is the canonical strike; every other seed perturbs it (direction, aim, start).
    # The hand starts clear of the arm: farther back along its line if need be.
    for extra in np.arange(0.0, 0.45, 0.05):
        jitter = np.random.default_rng([seed, 5]) if seed else None
        plan = plan_strike(
            options.direction, options.aim, speed, options.strike_start, jitter, float(extra),
            tilt,
        )  # fmt: skip
        goals = strike_goals(plan)
        duration = options.duration or max(plan.end + 1.5, 4.0 if plan.aim == "path" else 3.0)
        person: Person = strike_person(plan, duration)
        if options.second_hand is not None:
            second = plan_strike(
                options.second_hand, "gripper", speed, plan.start, jitter, tilt=tilt
            )
            person = TwoHandedPerson(person, strike_person(second, duration))
        q0 = np.array(gripper_ik(model, goals[0]))
        if _clearance(model, q0, person) >= START_CLEARANCE or plan.direction == "below":
            break
    spec = episode_spec(
        "strike",
        seed,
        person,
        face_stream(person, seed, options),
        goals,
        duration,
        meta={
            "strike": {
                "direction": plan.direction,
                "aim": plan.aim,
                "speed": plan.speed,
                "start": plan.start,
                "aim_point": list(plan.aim_point),
                "second_hand": options.second_hand,
            }
        },
    )
    return EpisodeSpec(**{**spec.__dict__, "q0": q0, "hazard_start": plan.start})


def _clearance(model: mujoco.MjModel, q0: FloatArray, person: Person) -> float:
    """Separation between the arm at ``q0`` and the person at ``t = 0`` [m]."""
    sample = person.sample(0.0)
    mocap_pos = np.zeros((model.nmocap, 3))
    mocap_pos[:] = (0.0, 0.0, -100.0)
    mocap_quat = np.tile([1.0, 0.0, 0.0, 0.0], (model.nmocap, 1))
    hand = int(model.body_mocapid[model.body(HAND_BODY).id])
    head = int(model.body_mocapid[model.body(HEAD_BODY).id])
    mocap_pos[hand] = sample.hand
    mocap_quat[hand] = sample.hand_quat
    mocap_pos[head] = sample.head
    if sample.second_hand is not None:
        mocap_pos[int(model.body_mocapid[model.body(SECOND_HAND_BODY).id])] = sample.second_hand
    qpos = np.zeros(model.nq)
    qpos[: len(q0)] = q0
    return _meter(model)(qpos, mocap_pos, mocap_quat)


@functools.lru_cache(maxsize=2)
def _meter(model: mujoco.MjModel) -> SeparationMeter:
    return SeparationMeter(model)


#: Range of the peak hand speed of a random strike [m/s] (ISO 13855's 2.0 m/s at the top).
RANDOM_STRIKE_SPEEDS = (0.5, 2.0)


def random_strike_options(seed: int, options: ScenarioOptions | None = None) -> ScenarioOptions:
    """A random strike for Monte Carlo runs: direction, aim and peak speed drawn from ``seed``.

    Direction uniform over :data:`~qp_psdapf.sim.strike.STRIKE_DIRECTIONS`, aim
    uniform over gripper and path, peak speed uniform in :data:`RANDOM_STRIKE_SPEEDS`
    (unless ``options.hand_speed`` fixes it). Other fields come from ``options``.
    """
    options = options or ScenarioOptions()
    rng = np.random.default_rng([seed, 4])
    direction = STRIKE_DIRECTIONS[int(rng.integers(len(STRIKE_DIRECTIONS)))]
    aim = STRIKE_AIMS[int(rng.integers(len(STRIKE_AIMS)))]
    speed = float(rng.uniform(*RANDOM_STRIKE_SPEEDS))
    return dataclasses.replace(
        options, direction=direction, aim=aim, hand_speed=options.hand_speed or speed
    )


__all__ = ["RANDOM_STRIKE_SPEEDS", "random_strike_options", "strike"]
