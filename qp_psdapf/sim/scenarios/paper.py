"""The experiments of the paper (Sec. V): ``facial``, ``head_turn`` and ``pick_place``.

World frame as in ``models/table.xml`` (x forward from TIAGo, y to its left, z
up); the person stands across the table facing the robot, so their left is
world −y. Goals are gripper positions [m].
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ...core.names import CUP_BODY, GRIPPER_SITE, HAND_BODY, STAPLER_BODY
from ...human import Expression
from ..person import HeadTurn, ScriptedPerson
from ..runner import EpisodeSpec
from .building import episode_spec, face_stream, reach_at_speed
from .options import DEFAULT_HAND_SPEED, ScenarioOptions
from .scene import follow, scenario_model

#: ``facial``: the box picked, carried across the table and back.
FACIAL_GOALS = (
    # to the box: above it, down, up
    (0.62, -0.15, 0.92),
    (0.62, -0.15, 0.84),
    (0.62, -0.15, 1.00),
    # across the table: above, down, clear
    (0.78, 0.18, 0.98),
    (0.78, 0.18, 0.88),
    (0.60, 0.08, 1.02),
    # back to the box, across again, away
    (0.62, -0.15, 0.92),
    (0.78, 0.18, 0.98),
    (0.55, -0.05, 1.00),
)
#: ``head_turn`` (and ``replay``): to the box, then across the table.
HEAD_TURN_GOALS = ((0.62, -0.15, 0.92), (0.80, 0.22, 0.92), (0.60, 0.00, 1.00))
#: ``pick_place``: the stapler picked and placed at the person's right.
PICK_PLACE_GOALS = (
    # to the stapler: above it, down, up
    (0.60, -0.22, 0.88),
    (0.60, -0.22, 0.80),
    (0.60, -0.22, 0.98),
    # to the person's right: above, down
    (0.86, 0.30, 0.95),
    (0.86, 0.30, 0.85),
    # away
    (0.62, 0.05, 1.02),
)


def facial(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """Paper Fig. 3: expression changes at t = 2 s and 13 s while the arm works."""
    options = options or ScenarioOptions()
    speed = options.hand_speed or 0.3  # the hand pottering about on the person's side
    rest = np.array([1.10, 0.25, 0.84])
    other = np.array([1.05, -0.15, 0.86])
    person = ScriptedPerson(
        hand=tuple(rest),
        reaches=[reach_at_speed(6.0, rest, other, speed), reach_at_speed(16.0, other, rest, speed)],
        expressions=[
            (2.0, Expression.HAPPY),
            (6.0, Expression.NEUTRAL),
            (13.0, Expression.SAD),
            (17.0, Expression.NEUTRAL),
        ],
        duration=options.duration or 24.0,
    )
    face = face_stream(person, seed, options)
    return episode_spec("facial", seed, person, face, FACIAL_GOALS, person.duration)


def head_turn(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """Paper Fig. 4: a head turn at t = 2.5 s, then the hand crosses the arm's path."""
    options = options or ScenarioOptions()
    speed = options.hand_speed or DEFAULT_HAND_SPEED
    start = np.array([1.05, 0.25, 0.90])
    across = np.array([0.72, -0.08, 0.93])
    turn = HeadTurn(start=2.5, duration=0.35, hold=1.8, back=0.5, yaw=math.radians(40.0))
    sweep = reach_at_speed(2.9, start, across, speed)
    back = reach_at_speed(sweep.end + 1.5, across, start, speed)
    person = ScriptedPerson(
        hand=tuple(start), turns=[turn], reaches=[sweep, back], duration=options.duration or 10.0
    )
    face = face_stream(person, seed, options)
    return episode_spec("head_turn", seed, person, face, HEAD_TURN_GOALS, person.duration)


def pick_place(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """Paper Figs. 5–6: stapler to the person's right while they move the cup to their left.

    Seed 0 is the scripted run of the paper's figures. Every other seed draws the
    person around it: when they look left (±0.4 s), how far (25–45°), how long
    after the look they carry the cup (0.2–0.6 s) and where the cup starts and ends
    (±3 cm), so that their workspace crosses the robot's at different instants.
    """
    options = options or ScenarioOptions()
    speed = options.hand_speed or DEFAULT_HAND_SPEED
    model = scenario_model()
    rest = np.array([1.12, 0.10, 0.84])
    cup = np.array([0.82, 0.20, 0.86])
    cup_left = np.array([0.80, -0.25, 0.88])
    look, yaw, lead = 4.6, 35.0, 0.4
    if seed:
        rng = np.random.default_rng([seed, 7])
        look += rng.uniform(-0.4, 0.4)
        yaw = rng.uniform(25.0, 45.0)
        lead = rng.uniform(0.2, 0.6)
        cup = cup + rng.uniform(-0.03, 0.03, 3) * (1.0, 1.0, 0.0)
        cup_left = cup_left + rng.uniform(-0.03, 0.03, 3) * (1.0, 1.0, 0.0)
    # The person looks left and carries the cup across while TIAGo carries the
    # stapler the other way over the same part of the table.
    turn = HeadTurn(start=look, duration=0.35, hold=1.5, back=0.5, yaw=math.radians(yaw))
    to_cup = reach_at_speed(2.5, rest, cup, speed * 0.6)
    carry = reach_at_speed(look + lead, cup, cup_left, speed)
    home = reach_at_speed(carry.end + 1.5, cup_left, rest, speed * 0.6)
    person = ScriptedPerson(
        hand=tuple(rest),
        turns=[turn],
        reaches=[to_cup, carry, home],
        expressions=[(7.0, Expression.HAPPY), (9.0, Expression.NEUTRAL)],
        duration=options.duration or 16.0,
    )
    site = model.site(GRIPPER_SITE).id
    stapler = follow(
        STAPLER_BODY, model, lambda d: d.site_xpos[site].copy(), np.array([0.0, 0.0, -0.06])
    )
    cup_mocap = int(model.body_mocapid[model.body(CUP_BODY).id])

    def attach(t: float, data: mujoco.MjData, goal_index: int, reached: bool) -> None:
        if 2 <= goal_index <= 4 or (goal_index == 1 and reached):
            stapler(t, data, goal_index, reached)
        if to_cup.end <= t <= carry.end:
            data.mocap_pos[cup_mocap] = data.mocap_pos[
                int(model.body_mocapid[model.body(HAND_BODY).id])
            ] + [0.0, 0.0, -0.03]

    face = face_stream(person, seed, options)
    spec = episode_spec("pick_place", seed, person, face, PICK_PLACE_GOALS, person.duration)
    return EpisodeSpec(**{**spec.__dict__, "attach": attach})


__all__ = [
    "FACIAL_GOALS",
    "HEAD_TURN_GOALS",
    "PICK_PLACE_GOALS",
    "facial",
    "head_turn",
    "pick_place",
]
