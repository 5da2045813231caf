"""The synthetic and replayed face streams, checked with the real estimators."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from _sim_synth import write_openface

from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.human import (
    AU_NAMES,
    Expression,
    ExpressionClassifier,
    HumanStateEstimator,
    OpenFaceFrame,
    read_openface,
)
from qp_psdapf.sim.face import (
    AU_PROFILES,
    DEFAULT_CAMERA_POSITION,
    LOST_REASON,
    ReplayedFace,
    SyntheticFace,
    face_truth,
)
from qp_psdapf.sim.person import DEFAULT_HEAD, HeadTurn, ScriptedPerson

DEG = math.pi / 180.0


def scripted() -> ScriptedPerson:
    """Expressions, a 40° head turn to the left and a 15° gaze-only turn to the right."""
    return ScriptedPerson(
        turns=[
            HeadTurn(2.0, 0.4, 1.6, 0.4, yaw=40 * DEG),
            HeadTurn(6.0, 0.3, 1.6, 0.3, yaw=-15 * DEG, gaze_only=True),
        ],
        expressions=[
            (1.0, Expression.HAPPY),
            (3.0, Expression.NEUTRAL),
            (4.0, Expression.SAD),
            (5.0, Expression.SURPRISE),
            (7.0, Expression.NEUTRAL),
        ],
        duration=9.0,
    )


def test_au_profiles_are_recognised_by_the_default_classifier() -> None:
    classifier = ExpressionClassifier()
    for expression, profile in AU_PROFILES.items():
        result = classifier.classify(np.array([profile]))
        assert Expression(int(result.expression[0])) == expression
    # and with noise, frame by frame (unsmoothed)
    person = scripted()
    face = SyntheticFace(person, rng=3, au_noise=0.3)
    frames = face.frames(-math.inf, 9.0)
    au = np.array([f.au_intensity for f in frames])
    truth = [person.sample(f.t).expression for f in frames]
    got = classifier.classify(au).expression
    assert np.mean(got == np.array(truth)) > 0.97


def test_estimator_recovers_expression_turn_and_attention() -> None:
    person = scripted()
    face = SyntheticFace(person, rng=1)
    estimator = HumanStateEstimator()
    changes = [1.0, 3.0, 4.0, 5.0, 7.0]
    for frame in face.frames(-math.inf, 9.0):
        state = estimator.update(frame)
        true = person.sample(frame.t)
        assert state.valid
        settled = all(not (c <= frame.t < c + 0.5) for c in changes)
        if settled:
            assert state.expression == true.expression, frame.t
        if 2.6 <= frame.t <= 3.9:  # the 40° turn, held: H set, angle recovered
            assert state.attention == 1
            assert state.turn_angles[0] == pytest.approx(40 * DEG, abs=3 * DEG)
        if 6.5 <= frame.t <= 7.8:  # 15° to the right, eyes only: no H, angle recovered
            assert state.turn_angles[0] == pytest.approx(-15 * DEG, abs=3 * DEG)
        if not (2.0 <= frame.t <= 4.6):
            assert state.attention == 0, frame.t
        assert np.allclose(frame.head_translation, face.head_translation(DEFAULT_HEAD), atol=30)


def test_head_turn_to_the_right_reads_negative() -> None:
    person = ScriptedPerson(turns=[HeadTurn(0.5, 0.4, 1.0, 0.4, yaw=-35 * DEG, pitch=5 * DEG)])
    estimator = HumanStateEstimator()
    states = [estimator.update(f) for f in SyntheticFace(person, rng=2).frames(-math.inf, 1.8)]
    assert states[-1].attention == 1
    assert states[-1].turn_angles[0] == pytest.approx(-35 * DEG, abs=3 * DEG)
    assert states[-1].turn_angles[1] == pytest.approx(5 * DEG, abs=3 * DEG)


def test_dropouts_give_invalid_frames() -> None:
    person = ScriptedPerson(duration=60.0)
    face = SyntheticFace(person, rng=5, dropout_rate=0.5, dropout_duration=0.5)
    frames = face.frames(-math.inf, 60.0)
    lost = [f for f in frames if not f.valid]
    # Poisson episodes: expected lost fraction 1 - exp(-rate * duration) ~ 0.22
    assert 0.1 < len(lost) / len(frames) < 0.35
    assert all(not f.success and f.invalid_reason == LOST_REASON for f in lost)
    assert all(f.confidence < 0.5 for f in lost)
    assert all(f.valid == (not face.lost(f.t)) for f in frames)
    estimator = HumanStateEstimator()
    states = [estimator.update(f) for f in frames]
    assert all(s.valid == f.valid for s, f in zip(states, frames, strict=True))
    assert all(s.e_x == 1 and s.attention == 1 for s in states if not s.valid)
    clean = SyntheticFace(person, rng=5).frames(-math.inf, 60.0)
    assert all(f.valid for f in clean)


def test_frames_latency_order_and_determinism() -> None:
    person = scripted()
    face = SyntheticFace(person, rng=9, rate=30.0, latency=0.05)
    edges = [-math.inf, *np.arange(0.0, 5.0, 0.01).tolist(), 5.0]
    pieces = [face.frames(a, b) for a, b in itertools.pairwise(edges)]
    for (a, b), frames in zip(itertools.pairwise(edges), pieces, strict=True):
        for f in frames:
            assert a < f.t + 0.05 <= b + 1e-12
    joined = [f for piece in pieces for f in piece]
    numbers = [f.frame_number for f in joined]
    assert numbers == list(range(1, len(joined) + 1))  # every frame once, in order
    assert [f.t for f in joined] == pytest.approx([k / 30.0 for k in range(len(joined))])
    assert joined[-1].t + 0.05 <= 5.0 < joined[-1].t + 0.05 + 1 / 30.0
    assert face.frames(-math.inf, 0.049) == [] and len(face.frames(-math.inf, 0.05)) == 1
    assert face.frames(2.0, 1.0) == []
    # same seed, different query pattern: identical frames; another seed differs
    again = SyntheticFace(person, rng=9, rate=30.0, latency=0.05).frames(-math.inf, 5.0)
    assert len(again) == len(joined)
    for x, y in zip(again, joined, strict=True):
        assert x.t == y.t and np.array_equal(x.au_intensity, y.au_intensity)
        assert np.array_equal(x.gaze_angle, y.gaze_angle)
    other = SyntheticFace(person, rng=10, rate=30.0, latency=0.05).frames(-math.inf, 5.0)
    assert not np.array_equal(other[3].au_intensity, joined[3].au_intensity)
    with pytest.raises(ConfigError):
        face.frames(0.0, math.inf)


def test_chained_queries_equal_fresh_ones_after_a_timing_change() -> None:
    person = scripted()
    chained = SyntheticFace(person, rng=4, rate=30.0, latency=0.09)
    edges = np.arange(0.0, 3.0, 0.01).tolist()
    for k, (a, b) in enumerate(itertools.pairwise(edges)):
        if k == 120:
            chained.latency = 0.05  # the next query starts where the last ended
        fresh = SyntheticFace(person, rng=4, rate=30.0, latency=chained.latency)
        got, want = chained.frames(a, b), fresh.frames(a, b)
        assert [f.frame_number for f in got] == [f.frame_number for f in want]


def test_fast_frames_equal_from_values() -> None:
    person = scripted()
    kwargs = {"rng": 4, "dropout_rate": 0.4, "dropout_duration": 0.4}
    fast = SyntheticFace(person, **kwargs).frames(-math.inf, 9.0)
    slow = SyntheticFace(person, check=True, **kwargs).frames(-math.inf, 9.0)
    assert any(not f.valid for f in fast)
    for a, b in zip(fast, slow, strict=True):
        assert (a.t, a.valid, a.invalid_reason, a.success, a.confidence, a.frame_number) == (
            b.t,
            b.valid,
            b.invalid_reason,
            b.success,
            b.confidence,
            b.frame_number,
        )
        for name in ("au_intensity", "gaze_angle", "head_rotation", "head_translation"):
            assert np.array_equal(getattr(a, name), getattr(b, name))
            assert not getattr(a, name).flags.writeable


def test_head_translation_in_the_level_camera_frame() -> None:
    face = SyntheticFace(ScriptedPerson(), rng=0)
    cx, cy, cz = DEFAULT_CAMERA_POSITION
    tx, ty, tz = face.head_translation((1.48, 0.0, 1.58))
    assert tx == pytest.approx(1000 * cy)  # image x = world -y
    assert ty == pytest.approx(-1000 * (1.58 - cz))  # image y = down: the face is above
    assert tz == pytest.approx(1000 * (1.48 - cx))  # depth along world +x
    with pytest.raises(ConfigError):
        SyntheticFace(ScriptedPerson(), rate=0.0)


# ------------------------------------------------------------------ replayed OpenFace


def test_replayed_face_timing_offset_and_loop(tmp_path: Path) -> None:
    ts = [0.5 + 0.1 * k for k in range(10)]  # the file starts at 0.5 s
    track = read_openface(
        write_openface(tmp_path / "face.csv", ts, success=[1] * 4 + [0] + [1] * 5)
    )
    face = ReplayedFace(track, offset=2.0, latency=0.03)
    assert face.frames(-math.inf, 2.029) == []
    first = face.frames(-math.inf, 2.03)
    assert len(first) == 1 and first[0].t == pytest.approx(2.0) and first[0].frame_number == 1
    everything = face.frames(-math.inf, 100.0)
    assert [f.t for f in everything] == pytest.approx([2.0 + 0.1 * k for k in range(10)])
    assert [f.valid for f in everything] == [True] * 4 + [False] + [True] * 5
    assert everything[4].line == track[4].line
    pieces = [face.frames(a, a + 0.07) for a in np.arange(1.9, 3.2, 0.07)]
    assert [f.frame_number for p in pieces for f in p] == list(range(1, 11))
    assert face.frames(3.0, 50.0) == []
    looped = ReplayedFace(track, offset=2.0, loop=True, latency=0.03)
    assert looped.period == pytest.approx(1.0)  # duration 0.9 s + one frame
    frames = looped.frames(-math.inf, 2.0 + 3.0)
    assert len(frames) == 30
    assert np.all(np.diff([f.t for f in frames]) > 0)
    assert frames[10].t == pytest.approx(3.0) and frames[10].frame_number == 1
    later = looped.frames(102.0, 102.5)
    assert [f.frame_number for f in later] == [1, 2, 3, 4, 5]
    assert later[0].t == pytest.approx(102.0)


def test_replayed_face_rejects_image_sequences(tmp_path: Path) -> None:
    track = read_openface(write_openface(tmp_path / "stills.csv", [0.0, 0.0, 0.0]))
    with pytest.raises(ConfigError, match="image sequence"):
        ReplayedFace(track)
    with pytest.raises(ConfigError):
        face_truth(track)


def test_face_truth_from_the_estimate(tmp_path: Path) -> None:
    n = 60
    ts = [k / 30.0 for k in range(n)]
    au = np.full((n, len(AU_NAMES)), 0.1)
    happy = [AU_NAMES.index(a) for a in ("AU06_r", "AU07_r", "AU12_r")]
    au[30:, happy] = 2.5
    yaw = np.zeros(n)
    yaw[40:] = -0.6  # pose_Ry < 0: turned ~34° to the person's left
    success = [1] * n
    success[50] = 0
    track = read_openface(write_openface(tmp_path / "f.csv", ts, au=au, yaw=yaw, success=success))
    truth = ReplayedFace(track, offset=1.0).truth()
    early, mid, late = truth.at(0.5), truth.at(1.0 + 0.5), truth.at(1.0 + 1.9)
    assert not early.valid and early.expression == Expression.NEUTRAL and early.attentive
    assert mid.valid and mid.expression == Expression.NEUTRAL and mid.attentive
    assert late.expression == Expression.HAPPY and not late.attentive
    assert late.turn_angle == pytest.approx(0.6, abs=0.05)
    assert late.head_rotation == pytest.approx((0.0, -0.6, 0.0))
    # a lost frame carries the last valid frame's state
    assert truth.at(1.0 + 50 / 30.0 + 0.01) == truth.at(1.0 + 49 / 30.0 + 0.01)
    looped = face_truth(track, offset=1.0, loop=True)
    assert looped.at(1.0 + 2.0 + 0.5) == truth.at(1.0 + 0.5)
    states = HumanStateEstimator().estimate(track)
    assert [s.expression for s in states][35] == Expression.HAPPY


def test_face_frames_are_openface_frames() -> None:
    frame = SyntheticFace(ScriptedPerson(), rng=0).frame(0)
    assert isinstance(frame, OpenFaceFrame) and frame.valid and frame.frame_number == 1
    with pytest.raises(ConfigError):
        SyntheticFace(ScriptedPerson(), rng=0).frame(-1)
