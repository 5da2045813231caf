"""HumanStateEstimator (frames -> FaceState) and the recording summary."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from _human_synth import Synth

from qp_psdapf.human import (
    AU_NAMES,
    AttentionEstimator,
    Expression,
    FaceState,
    HumanStateEstimator,
    OpenFaceFrame,
    attention_events,
    read_openface,
    summarise,
)

DEG = math.pi / 180


def happy_au(level: float) -> np.ndarray:
    v = np.zeros(17)
    for n in ("AU06_r", "AU07_r", "AU12_r"):
        v[AU_NAMES.index(n)] = level
    return v


def test_update_fills_face_state() -> None:
    est = HumanStateEstimator(attention=AttentionEstimator(smoothing_time=0.0))
    state = None
    for k in range(10):
        f = OpenFaceFrame.from_values(
            k / 30,
            au_intensity=happy_au(3.0),
            gaze_angle=[0.0, 0.0],
            head_rotation=[0, -(25 + 3 * k) * DEG, 0],
        )
        state = est.update(f)
    assert isinstance(state, FaceState) and state.valid
    assert state.expression == Expression.HAPPY and state.e_x == 1
    assert state.attention == 1 and state.a_h == pytest.approx(52 * DEG)
    np.testing.assert_allclose(
        state.turn_direction, [1.0, 0.0], atol=1e-9
    )  # turning to the person's left
    assert state.turn_rate == pytest.approx(90 * DEG)
    assert state.abnormal


def test_lost_out_of_order_and_stale_frames() -> None:
    est = HumanStateEstimator()
    ok = OpenFaceFrame.from_values(1.0, au_intensity=np.zeros(17), gaze_angle=[0, 0])
    assert est.update(ok).valid
    lost = est.update(OpenFaceFrame.from_values(1.1, confidence=0.1, au_intensity=np.zeros(17)))
    assert (lost.valid, lost.e_x, lost.attention) == (False, 1, 1)
    assert lost.lost_reason == "low confidence 0.10 < 0.5"
    back = est.update(OpenFaceFrame.from_values(1.05, au_intensity=np.zeros(17)))
    assert not back.valid and back.lost_reason.startswith("stale or out-of-order frame")
    fresh = OpenFaceFrame.from_values(1.2, au_intensity=np.zeros(17))
    old = est.update(fresh, now=1.6)
    assert not old.valid and old.lost_reason.startswith("stale frame: 0.400 s old")
    assert est.update(OpenFaceFrame.from_values(1.3, au_intensity=np.zeros(17)), now=1.35).valid


def test_sources_without_au_or_gaze(tmp_path: Path) -> None:
    est = HumanStateEstimator()
    s = est.update(OpenFaceFrame.from_values(0.0, gaze_angle=[0.5, 0.0]))
    assert (s.valid, s.expression, s.e_x, s.expression_confidence) == (
        True,
        Expression.NEUTRAL,
        0,
        0.0,
    )
    assert s.attention == 1  # 0.5 rad gaze turn
    tr = read_openface(Synth(n=5).write(tmp_path / "a.csv", "au_only"))
    summary = summarise(tr)
    assert summary.expression_available and not summary.attention_available
    assert summary.attention_events == ()


def test_estimate_image_sequence_and_auto_scale(tmp_path: Path) -> None:
    au_arr = np.stack([happy_au(0.6), happy_au(0.0), happy_au(0.6)])  # rescaled 0-1 file
    tr = read_openface(Synth(n=3, au=au_arr, timestamp=np.zeros(3)).write(tmp_path / "s.csv"))
    est = HumanStateEstimator()
    states = est.estimate(tr, au_scale="auto")
    assert est.expression.au_scale == 1.0
    assert [s.expression for s in states] == [
        Expression.HAPPY,
        Expression.NEUTRAL,
        Expression.HAPPY,
    ]
    assert all(s.turn_rate == 0.0 for s in states)
    as_five = HumanStateEstimator().estimate(tr, au_scale=5.0)
    assert {s.expression for s in as_five} == {Expression.NEUTRAL}


def test_attention_events_are_rising_edges() -> None:
    seq = [(0, True), (1, True), (1, True), (0, True), (1, False), (1, True), (0, True), (1, True)]
    states = [
        FaceState(
            t=0.1 * k,
            valid=v,
            attention=h,
            a_h=0.5 if h and v else 0.0,
            turn_angles=np.array([-0.5 if h else 0, 0]),
        )
        for k, (h, v) in enumerate(seq)
    ]
    events = attention_events(states)
    assert [(e.start, e.cause) for e in events] == [
        (0.1, "turn"),
        (pytest.approx(0.4), "face_lost"),
        (pytest.approx(0.7), "turn"),
    ]
    assert events[0].end == pytest.approx(0.2) and events[0].direction == "right"
    assert events[1].peak_angle == 0.5  # the valid frame during the event


def test_summary_of_a_synthetic_recording(tmp_path: Path) -> None:
    n = 90  # 3 s at 30 fps
    au_arr = np.zeros((n, 17))
    au_arr[30:60] = happy_au(3.0)
    pose = np.zeros((n, 3))
    pose[45:75, 1] = -35 * DEG  # turned to the person's left for 1 s
    success = np.ones(n, dtype=int)
    success[80:83] = 0
    s = Synth(n=n, au=au_arr, pose_r=pose, gaze_angle=np.zeros((n, 2)), success=success)
    summary = summarise(read_openface(s.write(tmp_path / "f.csv")))
    d = summary.to_dict()
    assert d["frames"] == 90 and d["valid_frames"] == 87
    assert d["face_lost_fraction"] == pytest.approx(3 / 90)
    assert sum(d["expressions"].values()) == 87
    # happy from frame 34 (median of 3 agrees at 31, + 0.1 s onset) to frame 69 (neutral
    # proposed at 61, + 0.3 s release): 36 frames
    assert d["expressions"]["happy"] == 36
    assert d["attention_events"] == 2
    turn, lost = summary.attention_events
    assert turn.cause == "turn" and turn.direction == "left" and 1.5 <= turn.start <= 1.7
    assert math.degrees(turn.peak_angle) == pytest.approx(35, abs=0.5)
    assert lost.cause == "face_lost" and lost.start == pytest.approx(80 / 30, abs=1e-3)
    assert d["lost_reasons"] == {"face not tracked (success = 0)": 3}


def _good_frame(at: float, **fields: object) -> OpenFaceFrame:
    frame = OpenFaceFrame.from_values(
        at, au_intensity=np.zeros(17), gaze_angle=np.zeros(2), head_rotation=np.zeros(3)
    )
    return dataclasses.replace(frame, **fields)


@pytest.mark.parametrize(
    "fields",
    [
        {"au_intensity": np.full(17, np.nan)},
        {"au_intensity": np.zeros(5)},
        {"au_intensity": "neutral"},
        {"au_intensity": np.full(17, 7.0)},  # OpenFace's intensities are 0 to 5
        {"gaze_angle": np.array([np.nan, 0.0])},
        {"gaze_angle": np.array([4.0, 0.0])},
        {"head_rotation": np.zeros(2)},
        {"head_rotation": np.array([np.inf, 0.0, 0.0])},
        {"head_translation": np.array([0.0, -np.inf, 0.0])},
        {"au_intensity": np.array([9] + [0] * 16)},  # integers, out of range
        {"gaze_angle": np.array([True, False])},  # no numbers
        {"confidence": float("nan")},
        {"confidence": 5.0},
        {"confidence": "high"},
        {"success": None},
        {"valid": "yes"},
        {"t": float("nan")},
        {"t": "soon"},
    ],
    ids=lambda f: f"{f}"[:40],
)
def test_a_frame_built_by_hand_that_is_malformed_is_a_lost_face(fields):
    """Unknown means dangerous: a frame built directly (not by the reader or
    ``from_values``) with a NaN, a wrong shape, a value out of its physical range or a
    flag that is no bool is read as a lost face, never as a calm one, and never
    raises; the next good frame is read as usual (the frames' clock did not move)."""
    estimator = HumanStateEstimator()
    assert estimator.update(_good_frame(0.0), now=0.0).valid
    state = estimator.update(_good_frame(0.1, **fields), now=0.1)
    assert not state.valid and state.lost_reason.startswith("malformed frame")
    assert state.e_x == 1 and state.attention == 1
    assert estimator.update(_good_frame(0.1), now=0.1).valid


@pytest.mark.parametrize("writeable", [True, False])
def test_the_checks_of_a_frame_built_by_hand(writeable: bool) -> None:
    """Integers in range are numbers; the head's position may be any finite value; the
    first problem named is a value not finite, else one out of range."""

    def values(*numbers: float) -> np.ndarray:
        array = np.array(numbers)
        array.flags.writeable = writeable
        return array

    assert _good_frame(0.0, au_intensity=np.arange(17) % 6).check() is None
    strided = np.zeros((17, 2))[:, 0]
    assert _good_frame(0.0, au_intensity=strided).check() is None
    strided[3] = np.nan
    assert _good_frame(0.0, au_intensity=strided).check().startswith("au_intensity must be finite")
    assert _good_frame(0.0, head_translation=values(1e300, -1e300, 1e300)).check() is None
    problem = _good_frame(0.0, gaze_angle=values(9.0, np.nan)).check()
    assert problem is not None and problem.startswith("gaze_angle must be finite")
    problem = _good_frame(0.0, gaze_angle=values(9.0, 0.0)).check()
    assert problem is not None and problem.startswith("gaze_angle must be within [-pi, pi]")
    problem = _good_frame(0.0, au_intensity=values(*([0.0] * 16 + [-0.1]))).check()
    assert problem is not None and problem.startswith("au_intensity must be within [0, 5]")


def test_a_frame_from_after_now_is_a_lost_face():
    estimator = HumanStateEstimator()
    state = estimator.update(_good_frame(5.0), now=1.0)
    assert not state.valid and "after now" in state.lost_reason
    assert estimator.update(_good_frame(1.0), now=1.0).valid
    assert _good_frame(1.0).check() is None
