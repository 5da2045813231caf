r"""The experiments of the paper (Sec. V), and their random and replayed variants.

Each builder returns an :class:`~qp_psdapf.sim.runner.EpisodeSpec`: the person,
the face stream, the gripper's successive goals and the duration. World frame as
in ``models/table.xml`` (x forward from TIAGo, y to its left, z up); the person
stands across the table facing the robot, so their left is world −y.

* ``facial`` (paper Fig. 3): TIAGo picks the box and carries it across the
  table; the face turns happy at t = 2 s and sad at t = 13 s (4 s each); the
  person's hand moves slowly on their side of the table.
* ``head_turn`` (Fig. 4): TIAGo goes to the box, then across the table; at
  t = 2.5 s the person turns their head 40° to their left and 0.4 s later sweeps
  their hand across the arm's path.
* ``pick_place`` (Figs. 5–6): TIAGo picks the stapler and places it at the
  person's right while the person looks left and moves the cup to their left,
  through the same part of the table; a happy expression at 7–9 s.
* ``replay``: the ``head_turn`` task with a real OpenFace recording as the face
  (``--face-csv``) and a real hand trajectory (``--hand-data``) as the hand.
* ``random``: a random person (:func:`~qp_psdapf.sim.person.random_person`) and a
  random task of two goals over the table (8 s), for Monte Carlo runs.
* ``strike``: the adversarial case (:mod:`~qp_psdapf.sim.strike`): the hand comes
  straight at the parked gripper, or at the arm's path, from ``--direction``, at a
  peak speed of ``--hand-speed`` (default 1.0 m/s).

``--hand-speed`` [m/s] sets the peak speed of every scripted reach (movement time
:math:`T = 1.875\,A / v_{peak}` for amplitude :math:`A`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.names import GRIPPER_SITE, HAND_BODY, HEAD_BODY, SECOND_HAND_BODY
from ..human import Expression, read_openface
from ..robot import READY_QPOS, TiagoOptions
from ..robot.scenes import load_scene
from ..safety.escapes import gripper_ik
from ..safety.meter import SeparationMeter
from .face import ReplayedFace, SyntheticFace, face_truth
from .hand_data import ReplayedPerson, read_hand_data, to_table_frame
from .person import (
    HeadTurn,
    MinimumJerkReach,
    Person,
    ScriptedPerson,
    TwoHandedPerson,
    random_person,
)
from .runner import EpisodeSpec
from .strike import (
    START_CLEARANCE,
    STRIKE_AIMS,
    STRIKE_DIRECTIONS,
    plan_strike,
    strike_goals,
    strike_person,
)

FloatArray = npt.NDArray[np.float64]

SCENARIO_NAMES: tuple[str, ...] = (
    "facial",
    "head_turn",
    "pick_place",
    "replay",
    "random",
    "strike",
)

#: Peak speed of the scripted reaches unless ``--hand-speed`` says otherwise [m/s].
DEFAULT_HAND_SPEED = 0.6
#: Peak speed of a strike unless ``--hand-speed`` says otherwise [m/s].
DEFAULT_STRIKE_SPEED = 1.0
#: The fastest hand a scenario accepts [m/s]: beyond the ISO 13855 approach speed
#: (2.0 m/s), with room for the fastest recorded human reaches.
MAX_HAND_SPEED = 5.0


@functools.lru_cache(maxsize=1)
def scenario_model() -> mujoco.MjModel:
    """The table scene the scenarios run in (collision geoms only, cached per process)."""
    return load_scene("table", TiagoOptions(visual_meshes=False))


def _shared_data() -> Path:
    import os

    override = os.environ.get("QP_PSDAPF_DATA")
    if override:
        return Path(override)
    return Path(__file__).resolve().parents[2].parent / "shared" / "data"


@dataclass(frozen=True)
class ScenarioOptions:
    """Command-line choices that shape a scenario.

    Attributes:
        face_csv: An OpenFace CSV to replay as the face (``replay``; any scenario).
        hand_data: A real hand trajectory to replay as the hand (``replay``).
        hand_data_index: Which trajectory in a file that holds several.
        hand_speed: Peak speed of the scripted reaches [m/s] (> 0, at most
            :data:`MAX_HAND_SPEED`).
        duration: Episode length [s] (> 0), overriding the scenario's.
        direction: Where a ``strike`` comes from (:data:`~qp_psdapf.sim.strike.STRIKE_DIRECTIONS`).
        aim: What a ``strike`` goes through: ``"gripper"`` or ``"path"``.
        strike_start: When a ``strike`` starts [s] (default: the scenario's timing).
        second_hand: A second hand that strikes at the same time, at the gripper, from
            this direction (``strike``; ``None``: one hand).
    """

    face_csv: Path | None = None
    hand_data: Path | None = None
    hand_data_index: int = 0
    hand_speed: float | None = None
    duration: float | None = None
    direction: str = "person"
    aim: str = "gripper"
    strike_start: float | None = None
    second_hand: str | None = None

    def __post_init__(self) -> None:
        if self.hand_speed is not None and not (
            math.isfinite(self.hand_speed) and self.hand_speed > 0
        ):
            raise ConfigError(f"--hand-speed must be > 0 m/s, got {self.hand_speed!r}")
        if self.hand_speed is not None and self.hand_speed > MAX_HAND_SPEED:
            raise ConfigError(
                f"--hand-speed {self.hand_speed!r} m/s is beyond what a human hand does "
                f"(at most {MAX_HAND_SPEED} m/s)"
            )
        if self.direction not in STRIKE_DIRECTIONS:
            raise ConfigError(
                f"--direction must be one of {', '.join(STRIKE_DIRECTIONS)}, got {self.direction!r}"
            )
        if self.second_hand is not None and self.second_hand not in STRIKE_DIRECTIONS:
            raise ConfigError(
                f"--second-hand must be one of {', '.join(STRIKE_DIRECTIONS)}, "
                f"got {self.second_hand!r}"
            )
        if self.aim not in STRIKE_AIMS:
            raise ConfigError(f"--aim must be one of {', '.join(STRIKE_AIMS)}, got {self.aim!r}")
        if self.strike_start is not None and not (
            math.isfinite(self.strike_start) and self.strike_start >= 0
        ):
            raise ConfigError(f"strike_start must be >= 0 s, got {self.strike_start!r}")
        if self.duration is not None and not (math.isfinite(self.duration) and self.duration > 0):
            raise ConfigError(f"--duration must be > 0 s, got {self.duration!r}")
        for name in ("face_csv", "hand_data"):
            path = getattr(self, name)
            if path is not None and not Path(path).exists():
                raise ConfigError(f"--{name.replace('_', '-')} {path}: no such file")

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form."""
        return {
            "face_csv": None if self.face_csv is None else str(self.face_csv),
            "hand_data": None if self.hand_data is None else str(self.hand_data),
            "hand_data_index": self.hand_data_index,
            "hand_speed": self.hand_speed,
            "duration": self.duration,
            "direction": self.direction,
            "aim": self.aim,
            "strike_start": self.strike_start,
            "second_hand": self.second_hand,
        }


def _reach(start: float, origin: FloatArray, target: FloatArray, speed: float) -> MinimumJerkReach:
    amplitude = float(np.linalg.norm(np.asarray(target) - np.asarray(origin)))
    duration = max(0.25, 1.875 * amplitude / speed)
    return MinimumJerkReach(start, duration, tuple(float(v) for v in target))


def _face(person: object, seed: int, options: ScenarioOptions, dropout_rate: float = 0.0) -> object:
    if options.face_csv is not None:
        return ReplayedFace(read_openface(options.face_csv))
    return SyntheticFace(person, rng=np.random.default_rng([seed, 2]), dropout_rate=dropout_rate)  # type: ignore[arg-type]


def _follow(
    body: str,
    model: mujoco.MjModel,
    source: Callable[[mujoco.MjData], FloatArray | None],
    offset: FloatArray,
) -> Callable[..., None]:
    mocap = int(model.body_mocapid[model.body(body).id])

    def attach(t: float, data: mujoco.MjData, goal_index: int, reached: bool) -> None:
        del t, goal_index, reached
        position = source(data)
        if position is not None:
            data.mocap_pos[mocap] = position + offset

    return attach


def facial(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """Paper Fig. 3: expression changes at t = 2 s and 13 s while the arm works."""
    options = options or ScenarioOptions()
    speed = options.hand_speed or 0.3  # the hand pottering about on the person's side
    rest = np.array([1.10, 0.25, 0.84])
    other = np.array([1.05, -0.15, 0.86])
    person = ScriptedPerson(
        hand=tuple(rest),
        reaches=[_reach(6.0, rest, other, speed), _reach(16.0, other, rest, speed)],
        expressions=[
            (2.0, Expression.HAPPY),
            (6.0, Expression.NEUTRAL),
            (13.0, Expression.SAD),
            (17.0, Expression.NEUTRAL),
        ],
        duration=options.duration or 24.0,
    )
    goals = (
        (0.62, -0.15, 0.92),
        (0.62, -0.15, 0.84),
        (0.62, -0.15, 1.00),
        (0.78, 0.18, 0.98),
        (0.78, 0.18, 0.88),
        (0.60, 0.08, 1.02),
        (0.62, -0.15, 0.92),
        (0.78, 0.18, 0.98),
        (0.55, -0.05, 1.00),
    )
    return _spec("facial", seed, person, _face(person, seed, options), goals, person.duration)


def head_turn(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """Paper Fig. 4: a head turn at t = 2.5 s, then the hand crosses the arm's path."""
    options = options or ScenarioOptions()
    speed = options.hand_speed or DEFAULT_HAND_SPEED
    start = np.array([1.05, 0.25, 0.90])
    across = np.array([0.72, -0.08, 0.93])
    turn = HeadTurn(start=2.5, duration=0.35, hold=1.8, back=0.5, yaw=math.radians(40.0))
    sweep = _reach(2.9, start, across, speed)
    back = _reach(sweep.end + 1.5, across, start, speed)
    person = ScriptedPerson(
        hand=tuple(start), turns=[turn], reaches=[sweep, back], duration=options.duration or 10.0
    )
    goals = ((0.62, -0.15, 0.92), (0.80, 0.22, 0.92), (0.60, 0.00, 1.00))
    return _spec("head_turn", seed, person, _face(person, seed, options), goals, person.duration)


def pick_place(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """Paper Figs. 5–6: stapler to the person's right while they move the cup to their left."""
    options = options or ScenarioOptions()
    speed = options.hand_speed or DEFAULT_HAND_SPEED
    model = scenario_model()
    rest = np.array([1.12, 0.10, 0.84])
    cup = np.array([0.82, 0.20, 0.86])
    cup_left = np.array([0.80, -0.25, 0.88])
    # The person looks left at 4.6 s and carries the cup across while TIAGo carries
    # the stapler the other way over the same part of the table.
    turn = HeadTurn(start=4.6, duration=0.35, hold=1.5, back=0.5, yaw=math.radians(35.0))
    to_cup = _reach(2.5, rest, cup, speed * 0.6)
    carry = _reach(5.0, cup, cup_left, speed)
    home = _reach(carry.end + 1.5, cup_left, rest, speed * 0.6)
    person = ScriptedPerson(
        hand=tuple(rest),
        turns=[turn],
        reaches=[to_cup, carry, home],
        expressions=[(7.0, Expression.HAPPY), (9.0, Expression.NEUTRAL)],
        duration=options.duration or 16.0,
    )
    goals = (
        (0.60, -0.22, 0.88),
        (0.60, -0.22, 0.80),
        (0.60, -0.22, 0.98),
        (0.86, 0.30, 0.95),
        (0.86, 0.30, 0.85),
        (0.62, 0.05, 1.02),
    )
    site = model.site(GRIPPER_SITE).id
    stapler = _follow(
        "stapler", model, lambda d: d.site_xpos[site].copy(), np.array([0.0, 0.0, -0.06])
    )
    cup_mocap = int(model.body_mocapid[model.body("cup").id])

    def attach(t: float, data: mujoco.MjData, goal_index: int, reached: bool) -> None:
        if 2 <= goal_index <= 4 or (goal_index == 1 and reached):
            stapler(t, data, goal_index, reached)
        if to_cup.end <= t <= carry.end:
            data.mocap_pos[cup_mocap] = data.mocap_pos[
                int(model.body_mocapid[model.body(HAND_BODY).id])
            ] + [0.0, 0.0, -0.03]

    spec = _spec("pick_place", seed, person, _face(person, seed, options), goals, person.duration)
    return EpisodeSpec(**{**spec.__dict__, "attach": attach})


def replay(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """A real face recording and a real hand trajectory, with the ``head_turn`` task."""
    options = options or ScenarioOptions()
    data = _shared_data()
    face_csv = options.face_csv or data / "openface" / "facsvatar" / "head_test_openface2_full.csv"
    hand_file = options.hand_data or data / "hand_motion" / "kth_handovers"
    for path, flag in ((face_csv, "--face-csv"), (hand_file, "--hand-data")):
        if not Path(path).exists():
            raise ConfigError(f"the replay scenario needs {flag} (default {path} is absent)")
    track = read_openface(face_csv)
    trajectory = to_table_frame(read_hand_data(hand_file, index=options.hand_data_index))
    truth = face_truth(track)
    person = ReplayedPerson(trajectory, truth=truth)
    # As long as the longer recording (the face's head turns may come after the hand's
    # move), at least 5 s, at most 20 s.
    face_length = float(track.timestamp[-1] - track.timestamp[0]) if len(track) else 0.0
    duration = options.duration or min(20.0, max(person.duration, face_length, 5.0))
    face = ReplayedFace(track)
    goals = ((0.62, -0.15, 0.92), (0.80, 0.22, 0.92), (0.60, 0.00, 1.00))
    return _spec(
        "replay",
        seed,
        person,
        face,
        goals,
        duration,
        meta={"face_csv": str(face_csv), "hand_data": str(hand_file)},
    )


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
    face = _face(person, seed, options, dropout_rate=0.1)
    return _spec("random", seed, person, face, goals, duration)


def strike(seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """The adversarial strike: the hand comes straight at the arm (:mod:`~qp_psdapf.sim.strike`)."""
    options = options or ScenarioOptions()
    speed = options.hand_speed or DEFAULT_STRIKE_SPEED
    model = scenario_model()
    # Seed 0 is the canonical strike; every other seed perturbs it (direction, aim, start).
    # The hand starts clear of the arm: farther back along its line if need be.
    for extra in np.arange(0.0, 0.45, 0.05):
        jitter = np.random.default_rng([seed, 5]) if seed else None
        plan = plan_strike(
            options.direction, options.aim, speed, options.strike_start, jitter, float(extra)
        )
        goals = strike_goals(plan)
        duration = options.duration or max(plan.end + 1.5, 4.0 if plan.aim == "path" else 3.0)
        person: Person = strike_person(plan, duration)
        if options.second_hand is not None:
            second = plan_strike(options.second_hand, "gripper", speed, plan.start, jitter)
            person = TwoHandedPerson(person, strike_person(second, duration))
        q0 = np.array(gripper_ik(model, goals[0]))
        if _clearance(model, q0, person) >= START_CLEARANCE or plan.direction == "below":
            break
    spec = _spec(
        "strike",
        seed,
        person,
        _face(person, seed, options),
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


def _spec(
    name: str,
    seed: int,
    person: object,
    face: object,
    goals: tuple[tuple[float, ...], ...],
    duration: float,
    meta: dict[str, object] | None = None,
) -> EpisodeSpec:
    return EpisodeSpec(
        scenario=name,
        seed=int(seed),
        person=person,
        face=face,
        goals=tuple(np.array(g, dtype=float) for g in goals),
        duration=float(duration),
        q0=np.array(READY_QPOS),
        meta=meta,
    )


BUILDERS: dict[str, Callable[[int, ScenarioOptions | None], EpisodeSpec]] = {
    "facial": facial,
    "head_turn": head_turn,
    "pick_place": pick_place,
    "replay": replay,
    "random": random,
    "strike": strike,
}


def build_scenario(name: str, seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """The episode of scenario ``name`` for ``seed``.

    Raises:
        ConfigError: Unknown scenario, or a replay without its data.
    """
    if name not in BUILDERS:
        raise ConfigError(f"unknown scenario {name!r}; known: {', '.join(SCENARIO_NAMES)}")
    return BUILDERS[name](seed, options)
