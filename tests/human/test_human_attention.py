"""Attention: turning angles, sign conventions, the 22-degree rule, H, turn direction and rate."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from _human_synth import Synth

from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.human import AttentionCalibration, AttentionEstimator, OpenFaceFrame, read_openface

DEG = math.pi / 180.0


def frame(
    t: float,
    *,
    gaze_x: float = 0.0,
    gaze_y: float = 0.0,
    yaw: float = 0.0,
    pitch: float = 0.0,
    **kw: object,
) -> OpenFaceFrame:
    """A live frame from angles in OpenFace's raw conventions [rad]."""
    return OpenFaceFrame.from_values(
        t, gaze_angle=[gaze_x, gaze_y], head_rotation=[pitch, yaw, 0.0], **kw
    )  # type: ignore[arg-type]


def test_turning_angle_and_signs_hand_computed() -> None:
    cal = AttentionCalibration()
    # identity range: raw radians kept; gaze x + (camera right) = person's left, gaze y + = down
    np.testing.assert_allclose(cal.gaze_turn([0.2, 0.1]), [0.2, -0.1])
    # pose_Ry + = face turns to the image's left = person's right; pose_Rx + = down
    np.testing.assert_allclose(cal.head_turn([0.1, 0.3, 0.5]), [-0.3, -0.1])
    cal = AttentionCalibration(gaze_center=(0.1, 0.0), gaze_max=(0.5, math.pi / 2))
    # A = (0.2 - 0.1) / 0.5 * pi/2
    np.testing.assert_allclose(cal.gaze_turn([0.2, 0.0])[0], 0.1 * math.pi)
    mirrored = AttentionCalibration(mirrored=True)
    np.testing.assert_allclose(mirrored.gaze_turn([0.2, 0.1]), [-0.2, -0.1])
    np.testing.assert_allclose(mirrored.head_turn([0.1, 0.3, 0.5]), [0.3, -0.1])


def test_calibration_from_track_and_reference_turn(tmp_path: Path) -> None:
    s = Synth(n=20, fps=10)
    s.gaze_angle[:10] = [0.05, 0.2]
    s.pose_r[:10] = [0.1, -0.02, 0.0]
    tr = read_openface(s.write(tmp_path / "f.csv"))
    cal = AttentionCalibration.from_track(tr, 0.0, 1.0)
    assert cal.gaze_center == pytest.approx((0.05, 0.2))
    assert cal.head_center == pytest.approx((-0.02, 0.1))  # (yaw, pitch)
    with pytest.raises(ConfigError, match="no valid frame"):
        AttentionCalibration.from_track(tr, 50.0, 60.0)
    # reading 0.6 at a true 45 degree turn, centre 0.1: P_max = 0.5 * (pi/2) / (pi/4) = 1.0
    assert AttentionCalibration.p_max_from_reference(0.6, 0.1, math.pi / 4) == pytest.approx(1.0)
    with pytest.raises(ConfigError):
        AttentionCalibration.p_max_from_reference(0.0, 0.1, math.pi / 4)
    with pytest.raises(ConfigError, match="P_max"):
        AttentionCalibration(gaze_max=(0.0, 1.0))


def test_22_degree_rule() -> None:
    est = AttentionEstimator(smoothing_time=0.0)
    # head turned 10 deg to the person's left (pose_Ry = -10 deg), eyes 15 deg further left:
    # below 22 deg the gaze is used and the head set to 0
    r = est.update(frame(0.0, gaze_x=15 * DEG, yaw=-10 * DEG))
    assert not r.head_turned
    np.testing.assert_allclose(r.turn_angles, [15 * DEG, 0.0], atol=1e-12)
    # head turned 30 deg left: the head angle is used (gaze 40 deg ignored)
    r = est.update(frame(0.1, gaze_x=40 * DEG, yaw=-30 * DEG))
    assert r.head_turned
    np.testing.assert_allclose(r.turn_angles, [30 * DEG, 0.0], atol=1e-12)
    # release band: 21 deg keeps the head (>= 20), 19 deg goes back to the gaze
    assert est.update(frame(0.2, gaze_x=5 * DEG, yaw=-21 * DEG)).head_turned
    r = est.update(frame(0.3, gaze_x=5 * DEG, yaw=-19 * DEG))
    assert not r.head_turned and r.turn_angles[0] == pytest.approx(5 * DEG)
    # the rule uses the magnitude of the head's (yaw, pitch) turn: 16 + 16 deg -> 22.6 deg
    est = AttentionEstimator(smoothing_time=0.0)
    assert est.update(frame(0.0, yaw=16 * DEG, pitch=16 * DEG)).head_turned


def test_literal_rule_without_release_band() -> None:
    est = AttentionEstimator(smoothing_time=0.0, head_release=22 * DEG)
    assert est.update(frame(0.0, yaw=23 * DEG)).head_turned
    assert not est.update(frame(0.1, yaw=21.9 * DEG)).head_turned


def test_attention_flag_with_hysteresis() -> None:
    est = AttentionEstimator(smoothing_time=0.0)
    gaze = [10, 21, 23, 19, 17.5, 16.9, 21, 22.5]
    flags = [est.update(frame(0.1 * k, gaze_x=g * DEG)).attention for k, g in enumerate(gaze)]
    assert flags == [0, 0, 1, 1, 1, 0, 0, 1]


def test_turn_direction_and_rate_hand_computed() -> None:
    est = AttentionEstimator(smoothing_time=0.0)
    # head turning to the person's right (pose_Ry increasing), 2 deg a frame at 30 fps, head mode
    results = [est.update(frame(k / 30, yaw=(25 + 2 * k) * DEG)) for k in range(4)]
    assert results[0].turn_rate == 0.0 and not results[0].turn_direction.any()
    for r in results[1:]:
        assert r.head_turned
        assert r.turn_rate == pytest.approx(60 * DEG)
        np.testing.assert_allclose(r.turn_direction, [-1.0, 0.0], atol=1e-9)
        assert r.a_h == pytest.approx(abs(r.turn_angles[0]))
    # below the deadband (30 deg/s) the head counts as still
    est = AttentionEstimator(smoothing_time=0.0)
    r = [est.update(frame(k / 30, gaze_x=(0.5 * k) * DEG)) for k in range(3)][-1]
    assert r.turn_rate == pytest.approx(15 * DEG) and not r.turn_direction.any()


def test_smoothing_filters_the_angle() -> None:
    est = AttentionEstimator(smoothing_time=0.1)
    est.update(frame(0.0, gaze_x=0.0))
    r = est.update(frame(0.1, gaze_x=0.3))
    # alpha = 1 - exp(-dt/tau) = 1 - e^-1
    assert r.turn_angles[0] == pytest.approx(0.3 * (1 - math.exp(-1)))


def test_a_switch_of_the_rule_is_not_a_turn() -> None:
    est = AttentionEstimator(smoothing_time=0.0)
    est.update(frame(0.0, gaze_x=-10 * DEG, yaw=-21.9 * DEG))
    r = est.update(frame(1 / 30, gaze_x=-10 * DEG, yaw=-22.1 * DEG))
    assert r.head_turned
    assert r.turn_rate == pytest.approx(0.2 * DEG * 30)  # the head's own change, not 32 deg


def test_lost_stale_and_missing_data() -> None:
    est = AttentionEstimator(smoothing_time=0.0)
    est.update(frame(0.0, gaze_x=0.1))
    lost = est.update(frame(0.1, gaze_x=0.1, success=0))
    assert (lost.attention, lost.valid) == (1, False)
    again = est.update(frame(0.2, gaze_x=0.5))
    assert again.valid and again.turn_rate == 0.0  # the filter restarted after the loss
    stale = est.update(frame(0.1, gaze_x=0.1))
    assert (stale.attention, stale.valid) == (1, False)
    none = AttentionEstimator().update(OpenFaceFrame.from_values(0.0, au_intensity=np.zeros(17)))
    assert (none.attention, none.valid, none.available) == (0, True, False)
    head_only = AttentionEstimator(smoothing_time=0.0).update(
        OpenFaceFrame.from_values(0.0, head_rotation=[0, 0.1, 0])
    )
    assert head_only.head_turned and head_only.turn_angles[0] == pytest.approx(-0.1)


def test_bad_settings() -> None:
    with pytest.raises(ConfigError):
        AttentionEstimator(head_release=30 * DEG)
    with pytest.raises(ConfigError):
        AttentionEstimator(attention_off=30 * DEG)
    with pytest.raises(ConfigError):
        AttentionEstimator(max_gap=0.0)
