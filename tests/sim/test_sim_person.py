"""The simulated person: minimum-jerk reaches, head turns, signs, the random sampler."""

from __future__ import annotations

import dataclasses
import itertools
import math
import time

import mujoco
import numpy as np
import pytest

from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.core.rotations import head_quaternion, x_axis_quaternion
from qp_psdapf.human import DEFAULT_HUMAN_FRAME, ArmMotionModel, Expression
from qp_psdapf.sim.person import (
    DEFAULT_ELBOW_OFFSET,
    DEFAULT_HAND,
    DEFAULT_HEAD,
    FACING_QUAT,
    MIN_JERK_PEAK,
    REACH_BOX,
    HeadTurn,
    MinimumJerkReach,
    PersonSample,
    ScriptedPerson,
    min_jerk,
    random_person,
    reach_after_turn,
)

DEG = math.pi / 180.0


def rotate_x(quat: np.ndarray) -> np.ndarray:
    """Where a (w, x, y, z) rotation takes local +x."""
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, np.array([1.0, 0.0, 0.0]), np.asarray(quat, dtype=float))
    return out


# ------------------------------------------------------------------ minimum jerk


def test_min_jerk_profile_ends_and_peak() -> None:
    assert min_jerk(0.0) == (0.0, 0.0, 0.0)
    assert min_jerk(1.0) == (1.0, 0.0, 0.0)
    assert min_jerk(-1.0) == (0.0, 0.0, 0.0) and min_jerk(2.0) == (1.0, 0.0, 0.0)
    s, ds, dds = min_jerk(0.5)
    assert s == pytest.approx(0.5) and ds == pytest.approx(MIN_JERK_PEAK) and dds == 0.0
    tau = np.linspace(0.0, 1.0, 2001)
    values = np.array([min_jerk(float(x)) for x in tau])
    assert np.max(values[:, 1]) == pytest.approx(1.875, abs=1e-6)
    # derivatives agree with finite differences
    h = tau[1] - tau[0]
    assert np.allclose(np.gradient(values[:, 0], h)[5:-5], values[5:-5, 1], atol=1e-4)
    assert np.allclose(np.gradient(values[:, 1], h)[5:-5], values[5:-5, 2], atol=1e-3)
    assert abs(min_jerk(1e-4)[2]) < 1e-2 and abs(min_jerk(1.0 - 1e-4)[2]) < 1e-2


def test_reach_start_end_zero_velocity_acceleration_and_peak_speed() -> None:
    target = (0.90, -0.20, 0.95)
    reach = MinimumJerkReach(start=1.0, duration=0.8, target=target)
    person = ScriptedPerson(reaches=[reach], duration=3.0)
    amplitude = float(np.linalg.norm(np.subtract(target, DEFAULT_HAND)))
    before, start, end, after = (person.sample(t) for t in (0.5, 1.0, 1.8, 2.5))
    assert np.allclose(before.hand, DEFAULT_HAND) and np.allclose(start.hand, DEFAULT_HAND)
    assert np.allclose(end.hand, target) and np.allclose(after.hand, target)
    for s in (start, end):
        assert np.allclose(s.hand_velocity, 0.0, atol=1e-12)
    # acceleration from finite differences vanishes at both ends
    dt = 1e-4
    for t_end in (1.0 + dt, 1.8 - dt):
        p = [person.sample(t_end + k * dt).hand for k in (-1, 0, 1)]
        accel = (p[2] - 2 * p[1] + p[0]) / dt**2
        assert np.linalg.norm(accel) < 0.05
    ts = np.linspace(1.0, 1.8, 4001)
    speeds = [float(np.linalg.norm(person.sample(float(t)).hand_velocity)) for t in ts]
    assert max(speeds) == pytest.approx(1.875 * amplitude / 0.8, rel=1e-6)
    assert ts[int(np.argmax(speeds))] == pytest.approx(1.4, abs=1e-3)
    # the analytic velocity is the derivative of the position
    p0, p1 = person.sample(1.3).hand, person.sample(1.3 + 1e-6).hand
    assert np.allclose((p1 - p0) / 1e-6, person.sample(1.3).hand_velocity, atol=1e-4)


def test_sequential_and_overlapping_reaches() -> None:
    a = MinimumJerkReach(0.0, 1.0, (1.0, 0.0, 0.9))
    b = MinimumJerkReach(2.0, 1.0, (1.0, 0.3, 0.9))
    person = ScriptedPerson(reaches=[b, a], duration=4.0)  # any order
    assert np.allclose(person.sample(1.5).hand, (1.0, 0.0, 0.9))
    assert np.allclose(person.sample(3.5).hand, (1.0, 0.3, 0.9))
    # overlapping reaches superpose: the hand ends at the latest target, velocity continuous
    c = MinimumJerkReach(0.5, 1.0, (0.8, -0.3, 1.0))
    person = ScriptedPerson(reaches=[a, c], duration=3.0)
    assert np.allclose(person.sample(2.0).hand, (0.8, -0.3, 1.0))
    ts = np.arange(0.0, 2.0, 1e-3)
    v = np.array([person.sample(float(t)).hand_velocity for t in ts])
    assert np.max(np.linalg.norm(np.diff(v, axis=0), axis=1)) < 0.01


def test_relative_reach_and_reach_after_turn() -> None:
    turn = HeadTurn(start=2.0, duration=0.4, hold=1.0, back=0.4, yaw=30 * DEG)
    left = DEFAULT_HUMAN_FRAME.to_world((1.0, 0.0))
    reach = reach_after_turn(turn, lead=0.3, amplitude=0.2, direction_world=2 * left, duration=0.6)
    assert reach.start == pytest.approx(2.3) and reach.duration == 0.6 and reach.relative
    assert np.allclose(reach.target, (0.0, -0.2, 0.0))
    person = ScriptedPerson(turns=[turn], reaches=[reach], duration=5.0)
    assert np.allclose(person.sample(2.3).hand, DEFAULT_HAND)
    assert np.allclose(person.sample(3.0).hand, np.add(DEFAULT_HAND, (0.0, -0.2, 0.0)))
    absolute = reach_after_turn(turn, 0.3, 0.2, left, 0.6, origin=(1.0, 0.0, 0.9))
    assert not absolute.relative and np.allclose(absolute.target, (1.0, -0.2, 0.9))
    with pytest.raises(ConfigError):
        reach_after_turn(turn, -0.1, 0.2, left, 0.6)
    with pytest.raises(ConfigError):
        reach_after_turn(turn, 0.1, 0.2, (0, 0, 0), 0.6)


# ------------------------------------------------------------------ head, signs, attention


def test_head_turn_profile_signs_and_attention() -> None:
    turn = HeadTurn(start=1.0, duration=0.4, hold=1.0, back=0.5, yaw=40 * DEG, pitch=10 * DEG)
    person = ScriptedPerson(turns=[turn], duration=4.0)
    rest, held, back = person.sample(0.5), person.sample(2.0), person.sample(3.5)
    assert turn.fraction(1.0) == 0.0 and turn.fraction(1.4) == 1.0 and turn.fraction(2.9) == 0.0
    assert rest.attentive and back.attentive and not held.attentive
    assert np.allclose(rotate_x(rest.head_quat), (-1.0, 0.0, 0.0))
    assert np.allclose(rest.head_quat, FACING_QUAT)
    h, v = 40 * DEG, 10 * DEG
    face = rotate_x(held.head_quat)
    assert np.allclose(face, (-math.cos(h) * math.cos(v), -math.sin(h) * math.cos(v), math.sin(v)))
    # a turn to the person's left points the face to world -y, their left
    assert float(np.dot(face, DEFAULT_HUMAN_FRAME.left)) > 0.5
    assert held.turn_angle == pytest.approx(h)
    # OpenFace conventions (qp_psdapf.human.attention): gaze x + left, y + down;
    # pose_Ry + = the person's right, pose_Rx + = down
    assert np.allclose(held.gaze_angle, (h, -v))
    assert np.allclose(held.head_rotation, (-v, -h, 0.0))
    assert np.allclose(head_quaternion(h, v), held.head_quat)


def test_gaze_only_turn_keeps_head_still() -> None:
    turn = HeadTurn(1.0, 0.3, 1.0, 0.3, yaw=-15 * DEG, gaze_only=True)
    held = ScriptedPerson(turns=[turn], duration=3.0).sample(1.8)
    assert held.attentive
    assert held.turn_angle == pytest.approx(-15 * DEG)
    assert np.allclose(held.gaze_angle, (-15 * DEG, 0.0))
    assert np.allclose(held.head_rotation, 0.0) and np.allclose(held.head_quat, FACING_QUAT)
    # a gaze-only turn past the threshold still makes the person inattentive
    wide = HeadTurn(1.0, 0.3, 1.0, 0.3, yaw=25 * DEG, gaze_only=True)
    assert not ScriptedPerson(turns=[wide], duration=3.0).sample(1.8).attentive


def test_expressions_elbow_and_hand_orientation() -> None:
    person = ScriptedPerson(
        expressions=[(2.0, Expression.HAPPY), (1.0, Expression.SAD), (3.0, Expression.NEUTRAL)],
        duration=4.0,
    )
    assert [person.sample(t).expression for t in (0.5, 1.5, 2.5, 3.5)] == [
        Expression.NEUTRAL,
        Expression.SAD,
        Expression.HAPPY,
        Expression.NEUTRAL,
    ]
    s = person.sample(0.0)
    assert isinstance(s, PersonSample)
    assert np.allclose(s.elbow - s.hand, DEFAULT_ELBOW_OFFSET)
    assert np.linalg.norm(DEFAULT_ELBOW_OFFSET) == pytest.approx(0.26)
    assert np.allclose(s.head, DEFAULT_HEAD)
    assert np.allclose(rotate_x(s.hand_quat), (1.0, 0.0, 0.0))
    tilted = ScriptedPerson(elbow_offset=(0.2, 0.1, 0.1)).sample(0.0)
    d = tilted.elbow - tilted.hand
    assert np.allclose(rotate_x(tilted.hand_quat), d / np.linalg.norm(d))
    for direction in ((-1, 0, 0), (0, 0, 1), (0.3, -0.2, 0.5)):
        q = x_axis_quaternion(direction)
        assert np.linalg.norm(q) == pytest.approx(1.0)
        assert np.allclose(rotate_x(q), np.asarray(direction) / np.linalg.norm(direction))


def test_assigning_a_field_recompiles_the_script() -> None:
    person = ScriptedPerson(duration=3.0)
    assert np.allclose(person.sample(2.0).hand, DEFAULT_HAND)
    person.reaches = [MinimumJerkReach(0.0, 1.0, (1.0, 0.2, 0.9))]
    assert np.allclose(person.sample(2.0).hand, (1.0, 0.2, 0.9))
    copy = dataclasses.replace(person, hand=(1.1, 0.0, 0.85), reaches=())
    assert np.allclose(copy.sample(2.0).hand, (1.1, 0.0, 0.85))


def test_bad_scripts_raise_config_error() -> None:
    with pytest.raises(ConfigError):
        MinimumJerkReach(0.0, 0.0, (1, 0, 1))
    with pytest.raises(ConfigError):
        MinimumJerkReach(0.0, 1.0, (1, 0))
    with pytest.raises(ConfigError):
        HeadTurn(0.0, 0.3, -1.0, 0.3, 0.2)
    with pytest.raises(ConfigError):
        HeadTurn(0.0, 0.3, 1.0, 0.3, 2.0)
    with pytest.raises(ConfigError):
        ScriptedPerson(duration=-1.0)
    with pytest.raises(ConfigError):
        ScriptedPerson(hand=(1.0, math.nan, 0.9))
    with pytest.raises(ConfigError):
        random_person(0, hand_speed=0.0)


# ------------------------------------------------------------------ random episodes


def _samples(person: ScriptedPerson, times: np.ndarray) -> np.ndarray:
    return np.array(
        [
            np.concatenate(
                [s.hand, s.head_quat, s.gaze_angle, [s.expression, s.attentive, s.turn_angle]]
            )
            for s in (person.sample(float(t)) for t in times)
        ]
    )


def test_random_person_is_deterministic_per_seed() -> None:
    times = np.linspace(0.0, 12.0, 241)
    a = random_person(np.random.default_rng(7))
    b = random_person(np.random.default_rng(7))
    c = random_person(np.random.default_rng(8))
    assert a == b
    assert np.array_equal(_samples(a, times), _samples(b, times))
    assert not np.array_equal(_samples(a, times), _samples(c, times))
    assert random_person(7) == a  # a seed works as well as a generator


def test_random_person_ranges() -> None:
    model = ArmMotionModel()
    box = np.array(REACH_BOX)
    times = np.linspace(0.0, 12.0, 601)
    peak_speeds = []
    for seed in range(40):
        person = random_person(seed)
        assert 1 <= len(person.turns) <= 3
        starts = [r.start for r in sorted(person.reaches, key=lambda r: r.start)]
        assert all(b > a for a, b in itertools.pairwise(starts))
        for turn in person.turns:
            assert 10 * DEG - 1e-9 <= abs(turn.yaw) <= 45 * DEG + 1e-9
            assert turn.gaze_only == (turn.magnitude < 22 * DEG)
            assert turn.start >= 0.5 and turn.end <= person.duration
            leads = [r.start - turn.start for r in person.reaches if r.start >= turn.start]
            if leads:
                assert min(leads) >= 0.2 - 1e-9
        first = person.turns[0]
        after = [r for r in person.reaches if r.start >= first.start]
        if after and after[0].start - first.start <= 0.6 + 1e-9:
            amp = np.linalg.norm(np.subtract(after[0].target, person.hand))
            # the first reach's amplitude: D_arm(turn) +-30 %, less when clipped to the box
            assert amp <= 1.3 * float(model.displacement(first.magnitude)) + 1e-9
        hands = _samples(person, times)[:, 0:3]
        assert np.all(hands >= box[:, 0] - 0.01) and np.all(hands <= box[:, 1] + 0.01)
        previous = person.hand
        for r in sorted(person.reaches, key=lambda r: r.start):
            amp = float(np.linalg.norm(np.subtract(r.target, previous)))
            peak_speeds.append(MIN_JERK_PEAK * amp / r.duration)
            previous = r.target
        script = list(person.expressions)
        assert len(script) % 2 == 0 and len(script) <= 4
        for (t0, e0), (t1, e1) in zip(script[::2], script[1::2], strict=True):
            assert e0 != Expression.NEUTRAL and e1 == Expression.NEUTRAL
            assert 1.0 - 1e-9 <= t1 - t0 <= 4.0 + 1e-9 or t1 - t0 < 1.0  # shortened slot
    # natural reaching: peak speeds up to 1 m/s (the MIN_MOVE_TIME floor only lowers them)
    assert max(peak_speeds) <= 1.0 + 1e-9
    assert np.median(peak_speeds) > 0.2


def test_hand_speed_scales_reach_durations() -> None:
    slow = random_person(3, hand_speed=1.0)
    fast = random_person(3, hand_speed=2.0)
    assert slow.turns == fast.turns and slow.expressions == fast.expressions
    a, b = slow.reaches[0], fast.reaches[0]
    assert a.start == b.start and a.target == b.target
    assert b.duration == pytest.approx(a.duration / 2.0)


def test_sample_is_cheap() -> None:
    person = random_person(11)
    times = np.linspace(0.0, person.duration, 10_000).tolist()
    start = time.perf_counter()
    for t in times:
        person.sample(t)
    assert time.perf_counter() - start < 1.0  # smoke bound, not a benchmark
