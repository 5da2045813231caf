"""Task-space planners (qp_psdapf.planners) on a point end effector that follows their waypoints."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from qp_psdapf import planners
from qp_psdapf.core.exceptions import ConfigError, ObservationError
from qp_psdapf.human import FaceState, HandState
from qp_psdapf.planners import (
    PlainApf,
    PlainApfConfig,
    PlannerStep,
    Psdapf,
    PsdapfConfig,
    Sdapf,
    SdapfConfig,
    TaskSpacePlanner,
)
from qp_psdapf.planners.base import Move, Tick

DT = 0.01  # 100 Hz
START = np.array([0.0, 0.0, 0.0])
GOAL = np.array([0.8, 0.0, 0.0])  # across the table
ALL = [PlainApf, Sdapf, Psdapf]
NORMAL = FaceState(t=0.0)
SAD = FaceState(t=0.0, e_x=1)


class Run:
    """Result of one closed loop: the path and what the planner reported."""

    def __init__(self) -> None:
        self.path: list[np.ndarray] = []
        self.steps: list[PlannerStep] = []
        self.hands: list[np.ndarray] = []

    @property
    def reached(self) -> bool:
        return bool(self.steps) and self.steps[-1].reached

    def min_distance(self, point: np.ndarray | None = None) -> float:
        if point is not None:
            return min(float(np.linalg.norm(x - point)) for x in self.path)
        return min(
            float(np.linalg.norm(x - h)) for x, h in zip(self.path[1:], self.hands, strict=True)
        )


def run(
    planner: TaskSpacePlanner,
    hand: Callable[[float], HandState | None] = lambda t: None,
    face: Callable[[float], FaceState | None] = lambda t: None,
    ticks: int = 1000,
    start: np.ndarray = START,
    goal: np.ndarray = GOAL,
) -> Run:
    out = Run()
    x = start.copy()
    planner.reset(x)
    out.path.append(x)
    for k in range(ticks):
        t = k * DT
        h = hand(t)
        step = planner.plan(x, goal, h, face(t), dt=DT)
        x = step.waypoint
        out.path.append(x)
        out.steps.append(step)
        out.hands.append(h.position if h is not None else np.full(3, np.inf))
        if step.reached:
            break
    return out


def static_hand(position: list[float]) -> Callable[[float], HandState]:
    state = HandState(t=0.0, position=np.array(position), velocity=np.zeros(3))
    return lambda t: state


# --- reaching ----------------------------------------------------------------------------


@pytest.mark.parametrize("cls", ALL)
def test_reaches_goal_without_hand(cls: type[TaskSpacePlanner]) -> None:
    # 0.8 m at 0.2 m/s is 400 ticks; allow the arrival of SDAPF's toGoal step.
    result = run(cls(), ticks=600)
    assert result.reached
    assert np.linalg.norm(result.path[-1] - GOAL) < 0.01
    assert len(result.steps) <= 600
    speeds = np.array([s.speed for s in result.steps])
    assert speeds.max() <= 0.2 + 1e-12  # never above the speed setpoint
    if cls is Psdapf:  # the psychological step bounds the step, even on arrival
        cfg = PsdapfConfig()
        assert all(cfg.step_min <= s.step_size <= cfg.step_max for s in result.steps)


@pytest.mark.parametrize("cls", ALL)
def test_reaches_goal_with_far_hand(cls: type[TaskSpacePlanner]) -> None:
    result = run(cls(), hand=static_hand([0.4, 0.6, 0.0]), ticks=600)
    assert result.reached
    assert np.linalg.norm(result.path[-1] - GOAL) < 0.01


@pytest.mark.parametrize("cls", ALL)
def test_step_is_consistent(cls: type[TaskSpacePlanner]) -> None:
    planner = cls()
    planner.reset(START)
    step = planner.plan(START, GOAL, static_hand([0.4, 0.02, 0.0])(0.0), NORMAL, dt=DT)
    for name in ("waypoint", "velocity", "f_att", "f_rep", "f_rev"):
        assert getattr(step, name).shape == (3,)
    assert_allclose(step.velocity * DT, step.waypoint - START)
    assert step.speed == pytest.approx(float(np.linalg.norm(step.velocity)))
    assert step.hand_distance == pytest.approx(math.hypot(0.4, 0.02))
    assert not step.reached


def test_sdapf_step_follows_eq_s() -> None:
    cfg = SdapfConfig()
    # No hand: toGoal, the step is the distance to the goal.
    free = run(Sdapf(), ticks=50)
    assert free.steps[10].step_size == pytest.approx(float(np.linalg.norm(GOAL - free.path[10])))
    # Hand ahead beyond p_d and the arm closing on it: v_r t_m.
    ahead = run(Sdapf(), hand=static_hand([0.6, 0.3, 0.0]), ticks=50)
    assert ahead.steps[10].hand_distance > cfg.p_d
    assert ahead.steps[10].step_size == pytest.approx(cfg.speed * cfg.t_m)
    # Hand behind beyond p_d, receding: toGoal again.
    behind = run(Sdapf(), hand=static_hand([-0.35, 0.0, 0.0]), ticks=50)
    assert behind.steps[10].hand_distance > cfg.p_d
    assert behind.steps[10].step_size == pytest.approx(
        float(np.linalg.norm(GOAL - behind.path[10]))
    )
    # Within p_d: d0, which caps the speed at d0 / t_m.
    close = run(Sdapf(), hand=static_hand([0.2, 0.1, 0.0]), ticks=50)
    assert close.steps[10].hand_distance <= cfg.p_d
    assert close.steps[10].step_size == cfg.d0
    assert close.steps[10].speed == pytest.approx(cfg.d0 / cfg.t_m)


# --- avoiding a static hand on the path --------------------------------------------------

# Hand centre 2 cm off the straight line: a 5 cm hand sphere blocks the straight path.
HAND_ON_PATH = [0.4, 0.02, 0.0]
HAND_RADIUS = 0.05
# Stated bound: at least 15 cm between end effector and hand centres, i.e. 10 cm of
# clearance from a 5 cm hand (the defaults keep about 19 cm).
SEPARATION_BOUND = 0.15


@pytest.mark.parametrize("cls", [Sdapf, Psdapf])
def test_static_hand_on_path_is_avoided(cls: type[TaskSpacePlanner]) -> None:
    assert abs(HAND_ON_PATH[1]) < HAND_RADIUS  # the straight line would hit the hand
    result = run(cls(), hand=static_hand(HAND_ON_PATH), ticks=1000)
    assert result.min_distance() > SEPARATION_BOUND
    assert result.reached
    assert np.linalg.norm(result.path[-1] - GOAL) < 0.01
    # It went round on the side away from the hand.
    assert min(x[1] for x in result.path) < -SEPARATION_BOUND


def test_plain_apf_also_goes_round_a_static_hand() -> None:
    result = run(PlainApf(), hand=static_hand(HAND_ON_PATH), ticks=1000)
    assert result.min_distance() > 0.12
    assert result.reached


@pytest.mark.parametrize("cls", ALL)
def test_exactly_collinear_hand_is_a_local_minimum_without_collision(
    cls: type[TaskSpacePlanner],
) -> None:
    # Known limit of every APF (no escape in the paper): attraction and repulsion
    # cancel on the line. The arm stops short of the hand, it does not hit it.
    result = run(cls(), hand=static_hand([0.4, 0.0, 0.0]), ticks=500)
    assert not result.reached
    assert result.min_distance() > SEPARATION_BOUND
    assert np.all(np.isfinite(np.array(result.path)))


def test_safe_velocity_repulsion_never_points_at_the_hand() -> None:
    hand = static_hand(HAND_ON_PATH)
    for form, sign in (("safe", -1.0), ("literal", 1.0)):
        result = run(Sdapf(SdapfConfig(rev_form=form)), hand=hand, ticks=300)
        towards = [
            float(s.f_rev @ (np.array(HAND_ON_PATH) - x))
            for s, x in zip(result.steps, result.path[:-1], strict=True)
        ]
        if form == "safe":
            assert max(towards) <= 0.0
            assert min(towards) < 0.0  # and it did act
        else:
            assert max(towards) * sign > 0.0  # the printed sign pulls towards the hand


def test_moving_hand_crossing_the_path_keeps_separation() -> None:
    def hand(t: float) -> HandState:
        return HandState(
            t=t, position=np.array([0.4, 0.4 - 0.2 * t, 0.0]), velocity=np.array([0, -0.2, 0])
        )

    for cls in (Sdapf, Psdapf):
        result = run(cls(), hand=hand, ticks=1500)
        assert result.reached
        assert result.min_distance() > 0.12


# --- P-SDAPF: prediction -----------------------------------------------------------------


def test_psdapf_avoids_the_predicted_hand_that_sdapf_ignores() -> None:
    # The hand is now well off the path (35 cm > p0) but predicted to move onto it.
    now, predicted = np.array([0.4, 0.35, 0.0]), np.array([0.4, 0.02, 0.0])
    state = HandState(
        t=0.0,
        position=now,
        velocity=np.zeros(3),
        predicted_position=predicted,
        predicted_velocity=(predicted - now) / 0.5,
    )
    sdapf = run(Sdapf(), hand=lambda t: state)
    psdapf = run(Psdapf(), hand=lambda t: state)
    assert sdapf.reached and psdapf.reached
    assert sdapf.min_distance(predicted) < HAND_RADIUS  # straight through
    assert psdapf.min_distance(predicted) > SEPARATION_BOUND
    assert psdapf.min_distance(now) > SEPARATION_BOUND


def test_psdapf_without_prediction_sees_the_same_hand_as_sdapf() -> None:
    hand = static_hand(HAND_ON_PATH)
    a = run(Sdapf(), hand=hand, ticks=200)
    b = run(Psdapf(), hand=hand, face=lambda t: NORMAL, ticks=200)
    for sa, sb in zip(a.steps, b.steps, strict=True):
        assert_allclose(sa.f_rep, sb.f_rep)
        assert_allclose(sa.f_rev, sb.f_rev)


def test_psdapf_literal_substitution_ignores_the_current_hand() -> None:
    now, predicted = np.array([0.4, 0.02, 0.0]), np.array([0.4, 0.6, 0.0])
    state = HandState(
        t=0.0,
        position=now,
        velocity=np.zeros(3),
        predicted_position=predicted,
        predicted_velocity=np.zeros(3),
    )
    planner = Psdapf(PsdapfConfig(use_current_hand=False))
    step = planner.plan(np.array([0.3, 0.0, 0.0]), GOAL, state, NORMAL, dt=DT)
    assert_allclose(step.f_rep, 0.0)  # the prediction is far; the hand now is ignored
    both = Psdapf().plan(np.array([0.3, 0.0, 0.0]), GOAL, state, NORMAL, dt=DT)
    assert np.linalg.norm(both.f_rep) > 0.0


# --- P-SDAPF: expression and attention ---------------------------------------------------


def test_abnormal_face_slows_psdapf_and_step_goes_to_the_floor() -> None:
    cfg = PsdapfConfig()
    normal = run(Psdapf(cfg), face=lambda t: NORMAL, ticks=300)
    sad = run(Psdapf(cfg), face=lambda t: SAD, ticks=300)
    mean_normal = np.mean([s.speed for s in normal.steps])
    mean_sad = np.mean([s.speed for s in sad.steps])
    assert mean_sad < 0.5 * mean_normal
    steps = [s.step_size for s in sad.steps]
    # From step_max, 0.1 m/s of shrink reaches the 0.02 m floor within 0.3 s and stays.
    assert steps[0] < cfg.step_max
    assert all(s == cfg.step_min for s in steps[31:])
    assert min(steps) == cfg.step_min
    assert sad.steps[-1].speed == pytest.approx(cfg.speed_min)


def test_turned_head_slows_and_lost_face_is_cautious() -> None:
    turned = FaceState(t=0.0, attention=1, a_h=math.pi / 4)
    lost = FaceState(t=0.0, valid=False, e_x=1, attention=1, lost_reason="success=0")
    for face in (turned, lost):
        result = run(Psdapf(), face=lambda t, f=face: f, ticks=100)
        assert result.steps[-1].speed == pytest.approx(PsdapfConfig().speed_min)
        assert result.steps[-1].step_size == PsdapfConfig().step_min


def test_speed_and_step_recover_when_the_face_is_normal_again() -> None:
    cfg = PsdapfConfig()
    result = run(Psdapf(cfg), face=lambda t: SAD if t < 1.0 else NORMAL, ticks=300)
    at_1s = result.steps[99]
    assert at_1s.speed == pytest.approx(cfg.speed_min)
    assert at_1s.step_size == cfg.step_min
    late = result.steps[250]  # 1.5 s later: back to nominal
    assert late.speed == pytest.approx(cfg.speed)
    assert late.step_size > 2 * cfg.step_min


def test_sdapf_ignores_the_face() -> None:
    a = run(Sdapf(), face=lambda t: SAD, ticks=100)
    b = run(Sdapf(), face=lambda t: NORMAL, ticks=100)
    assert_allclose(np.array(a.path), np.array(b.path))


def test_reset_restores_nominal_speed_and_maximum_step() -> None:
    planner = Psdapf()
    run(planner, face=lambda t: SAD, ticks=100)
    planner.reset(START)
    step = planner.plan(START, GOAL, None, NORMAL, dt=DT)
    assert step.speed == pytest.approx(PsdapfConfig().speed)
    assert step.step_size == pytest.approx(PsdapfConfig().step_max)


# --- configuration and input validation --------------------------------------------------


@pytest.mark.parametrize(
    ("cls", "changes", "match"),
    [
        (PlainApfConfig, {"speed": 0.0}, "speed"),
        (PlainApfConfig, {"k_rep": -1.0}, "k_rep"),
        (PlainApfConfig, {"p0": math.nan}, "p0"),
        (SdapfConfig, {"p_min": 0.3, "p_max": 0.3}, "p_min < p_max"),
        (SdapfConfig, {"p_d": 0.2}, "p_d"),
        (SdapfConfig, {"p0": 0.5}, "p_d"),
        (SdapfConfig, {"n": 0.0}, "n"),
        (SdapfConfig, {"gamma": -1.0}, "gamma"),
        (SdapfConfig, {"rev_form": "other"}, "rev_form"),
        (SdapfConfig, {"t_m": math.inf}, "t_m"),
        (PsdapfConfig, {"speed_min": 0.3}, "speed_min"),
        (PsdapfConfig, {"step_min": 0.06}, "step_min"),
        (PsdapfConfig, {"step_min": 0.0}, "step_min"),
        (PsdapfConfig, {"v_b": -0.1}, "v_b"),
        (PsdapfConfig, {"p_max": 0.05}, "p_min < p_max"),
    ],
)
def test_bad_config_raises(cls: type, changes: dict[str, object], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        cls(**changes)


def test_configs_are_frozen() -> None:
    cfg = PsdapfConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.speed = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("cls", ALL)
def test_bad_observations_raise(cls: type[TaskSpacePlanner]) -> None:
    planner = cls()
    with pytest.raises(ObservationError):
        planner.plan([math.nan, 0, 0], GOAL, dt=DT)
    with pytest.raises(ObservationError):
        planner.plan(START, [0, 0], dt=DT)
    with pytest.raises(ObservationError):
        planner.plan(START, GOAL, dt=0.0)
    bad_hand = HandState(t=0.0, position=np.array([math.inf, 0, 0]))
    with pytest.raises(ObservationError):
        planner.plan(START, GOAL, bad_hand, dt=DT)


def test_unusable_prediction_falls_back_to_the_measured_hand() -> None:
    state = HandState(
        t=0.0,
        position=np.array(HAND_ON_PATH),
        velocity=np.zeros(3),
        predicted_position=np.array([math.nan, 0, 0]),
        predicted_velocity=np.zeros(3),
    )
    step = Psdapf().plan(np.array([0.3, 0.0, 0.0]), GOAL, state, NORMAL, dt=DT)
    reference = Sdapf().plan(np.array([0.3, 0.0, 0.0]), GOAL, static_hand(HAND_ON_PATH)(0), dt=DT)
    assert_allclose(step.f_rep, reference.f_rep)


# --- never NaN ---------------------------------------------------------------------------

coord = st.floats(-1.0, 1.0, allow_nan=False)
point = st.tuples(coord, coord, coord).map(np.array)
near = st.tuples(*(st.floats(-1e-7, 1e-7, allow_nan=False),) * 3).map(np.array)
velocity = st.tuples(*(st.floats(-3.0, 3.0, allow_nan=False),) * 3).map(np.array)
faces = st.builds(
    FaceState,
    t=st.just(0.0),
    e_x=st.integers(0, 1),
    attention=st.integers(0, 1),
    a_h=st.floats(0.0, math.pi, allow_nan=False),
)


@settings(max_examples=40, deadline=None)
@given(
    st.sampled_from(ALL),
    point,
    point,
    st.one_of(point, near),
    velocity,
    st.one_of(st.none(), point),
    st.one_of(st.none(), velocity),
    st.one_of(st.none(), faces),
    st.booleans(),
    st.booleans(),
)
def test_never_nan(cls, x, goal, hand_offset, v_o, pre_x, pre_v, face, on_goal, literal) -> None:
    if on_goal:
        goal = x.copy()
    config = {Sdapf: SdapfConfig, Psdapf: PsdapfConfig}.get(cls)
    planner = cls(config(rev_form="literal")) if (config and literal) else cls()
    hand = HandState(
        t=0.0,
        position=x + hand_offset,  # includes the hand exactly on, or a micron from, the arm
        velocity=v_o,
        predicted_position=pre_x,
        predicted_velocity=pre_v,
    )
    planner.reset(x)
    for _ in range(5):
        step = planner.plan(x, goal, hand, face, dt=DT)
        values = np.concatenate(
            [
                step.waypoint,
                step.velocity,
                step.f_att,
                step.f_rep,
                step.f_rev,
                [step.speed, step.step_size],
            ]
        )
        assert np.all(np.isfinite(values))
        assert step.speed <= 0.2 + 1e-9
        x = step.waypoint


# --- the package -------------------------------------------------------------------------


def test_planners_keeps_its_public_names() -> None:
    assert set(planners.__all__) == {
        "PlainApf",
        "PlainApfConfig",
        "PlannerStep",
        "Psdapf",
        "PsdapfConfig",
        "Sdapf",
        "SdapfConfig",
        "TaskSpacePlanner",
    }
    assert all(hasattr(planners, name) for name in [*planners.__all__, "FloatArray"])
    assert issubclass(Psdapf, Sdapf) and issubclass(PsdapfConfig, SdapfConfig)
    assert {cls.name for cls in ALL} == {"apf", "sdapf", "psdapf"}


def test_a_planner_only_decides_the_move() -> None:
    """The base class checks, measures and advances; a subclass gives the Move alone."""

    class Straight(TaskSpacePlanner):
        name = "straight"

        def __init__(self) -> None:
            super().__init__()
            self.config = PlainApfConfig()
            self.ticks: list[Tick] = []

        def _move(self, tick: Tick) -> Move:
            self.ticks.append(tick)
            zero = np.zeros(3)
            heading = (tick.goal - tick.x) / np.linalg.norm(tick.goal - tick.x)
            return Move(heading, 0.1, 1.0, (zero, zero, zero), math.inf)

    planner = Straight()
    planner.reset(START)
    first = planner.plan(START, GOAL, dt=DT)
    second = planner.plan(first.waypoint, GOAL, dt=DT)
    assert_allclose(first.waypoint, [0.001, 0.0, 0.0])  # min(0.1, 1.0 / 0.2) * dt along +x
    assert_allclose(planner.ticks[1].v_r, [0.1, 0.0, 0.0])  # measured from the last tick
    assert second.step_size == 1.0 and not second.reached
    with pytest.raises(ObservationError):
        planner.plan(START, GOAL, dt=0.0)
