"""Fuzz PsdapfController.step: joints out of range, NaN and inf, time going backwards,
a teleporting hand, no face. Counts what it raised, NaNs and velocity-limit excesses.

    python experiments/fuzz_controller.py --ticks 10000 [--seed 0]
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import math
import time

import numpy as np

from qp_psdapf import ObservationError, load_scene
from qp_psdapf.human import FaceState
from qp_psdapf.qp import Observation, PsdapfController, TrackedPoint
from qp_psdapf.robot import READY_QPOS, TiagoOptions, tiago_limits


@dataclasses.dataclass
class Tally:
    """What the fuzzing counted."""

    raised: collections.Counter[str] = dataclasses.field(default_factory=collections.Counter)
    nan: int = 0
    excess: int = 0
    commands: int = 0
    worst: float = 0.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    model = load_scene("table", TiagoOptions(visual_meshes=False))
    limits = tiago_limits()
    controller = PsdapfController(model)
    ready = np.array(READY_QPOS)
    controller.reset(ready)
    tally = Tally()
    started = time.perf_counter()
    fuzz(args.ticks, rng, controller, ready, limits.velocity, tally)
    elapsed = time.perf_counter() - started
    raised, nan, excess = tally.raised, tally.nan, tally.excess
    print(
        f"{args.ticks} ticks in {elapsed:.0f} s: {tally.commands} commands, raised {dict(raised)}"
    )
    print(
        f"non-finite commands: {nan}; velocity-limit excesses: {excess}; "
        f"largest |qdot| / limit: {tally.worst:.3f}; fallbacks: {controller.fallbacks}"
    )
    return 0 if nan == 0 and excess == 0 and set(raised) <= {"ObservationError"} else 1


def fuzz(
    ticks: int,
    rng: np.random.Generator,
    controller: PsdapfController,
    ready: np.ndarray,
    velocity_limit: np.ndarray,
    tally: Tally,
) -> None:
    """``ticks`` fuzzed control ticks; what came back counted in ``tally``."""
    q = ready.copy()
    t = 0.0
    hand = np.array([0.8, -0.1, 1.0])
    for _ in range(ticks):
        event = rng.random()
        t += 0.01 if event > 0.03 else float(rng.uniform(-0.05, 0.0))  # time going backwards
        if rng.random() < 0.02:
            controller.reset(ready)
            q = ready.copy()
        if rng.random() < 0.05:  # joints read out of range, by up to half a radian
            q = q + rng.uniform(-0.5, 0.5, 8) * (rng.random(8) < 0.3)
        if rng.random() < 0.05:  # the hand teleports
            hand = rng.uniform([0.2, -0.8, 0.6], [1.4, 0.8, 1.6])
        else:
            hand = hand + rng.normal(0.0, 0.01, 3)
        q = step(controller, observation(rng, t, q, hand), velocity_limit, tally, q)


def observation(rng: np.random.Generator, t: float, q: np.ndarray, hand: np.ndarray) -> Observation:
    """The robot's view at ``t``: sometimes non-finite, stale or without a face."""
    measured = hand.copy()
    if rng.random() < 0.03:
        measured[rng.integers(3)] = rng.choice([math.nan, math.inf, -math.inf])
    capture = t - 0.033 if rng.random() > 0.05 else t - float(rng.uniform(0.0, 2.0))
    face = FaceState(t=t) if rng.random() < 0.5 else None
    q_obs = q.copy()
    if rng.random() < 0.01:
        q_obs[rng.integers(8)] = math.nan
    return Observation(
        t=t,
        q=q_obs,
        goal=rng.uniform([0.4, -0.4, 0.8], [0.9, 0.4, 1.2]),
        hand=TrackedPoint(capture, measured),
        face=face,
    )


def step(
    controller: PsdapfController,
    obs: Observation,
    velocity_limit: np.ndarray,
    tally: Tally,
    q: np.ndarray,
) -> np.ndarray:
    """One tick; the joints it leads to (``q`` when it raised or was not finite)."""
    try:
        command = controller.step(obs)
    except ObservationError:
        tally.raised["ObservationError"] += 1
        return q
    except Exception as error:
        tally.raised[type(error).__name__] += 1
        return q
    tally.commands += 1
    if not (np.all(np.isfinite(command.dq)) and np.all(np.isfinite(command.q_target))):
        tally.nan += 1
        return q
    ratio = float(np.max(np.abs(command.qdot) / velocity_limit))
    tally.worst = max(tally.worst, ratio)
    if ratio > 1.0 + 1e-9:
        tally.excess += 1
    return command.q_target


if __name__ == "__main__":
    raise SystemExit(main())
