"""Hand-motion prediction: P_pre, V_pre, human frame, calibration protocol, files, baseline."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from qp_psdapf.core.exceptions import ConfigError, InputFileError
from qp_psdapf.human import (
    DEFAULT_HUMAN_FRAME,
    ArmMotionModel,
    ConstantVelocityPredictor,
    FaceState,
    HandState,
    HumanFrame,
    backward_velocity,
    ordinary_least_squares,
)

P_MAX = 0.05 + 0.30 * math.pi / 2  # the default model's quarter-turn displacement


def turning_face(
    direction: tuple[float, float], a_h: float, attention: int = 1, valid: bool = True
) -> FaceState:
    return FaceState(
        t=1.0,
        valid=valid,
        attention=attention,
        a_h=a_h,
        turn_angles=np.array(direction) * a_h,
        turn_direction=np.array(direction, dtype=float),
        turn_rate=1.0,
    )


def test_default_human_frame_left_is_minus_y() -> None:
    f = DEFAULT_HUMAN_FRAME
    np.testing.assert_allclose(f.left, [0, -1, 0])
    np.testing.assert_allclose(f.up, [0, 0, 1])
    np.testing.assert_allclose(f.forward, [-1, 0, 0])  # faces the robot at the origin
    np.testing.assert_allclose(f.to_world([1.0, 0.0]), [0, -1, 0])
    np.testing.assert_allclose(f.to_world([[0.6, 0.8]]), [[0, -0.6, 0.8]])
    side = HumanFrame.facing([0, 1, 0])  # standing on the robot's right, looking along +y
    np.testing.assert_allclose(side.left, [-1, 0, 0])
    with pytest.raises(ConfigError, match="orthogonal"):
        HumanFrame(left=(1, 0, 0), up=(1, 0, 0.1))
    with pytest.raises(ConfigError, match="non-zero"):
        HumanFrame(left=(0, 0, 0))
    np.testing.assert_allclose(HumanFrame(left=(0, -2, 0)).left, [0, -1, 0])


def test_p_pre_and_v_pre_hand_computed() -> None:
    model = ArmMotionModel()
    assert model.p_max == pytest.approx(P_MAX)
    hand = HandState(t=1.0, position=np.array([0.5, 0.0, 0.8]))
    out = model.predict(hand, turning_face((1.0, 0.0), math.pi / 4))
    # literal: P_pre = P_ot + d * P_max * (pi/4) / (pi/2) with d = left = -y
    np.testing.assert_allclose(out.predicted_position, [0.5, -P_MAX / 2, 0.8])
    # V_pre = (P_pre - P_ot) / move_duration (0.5 s)
    np.testing.assert_allclose(out.predicted_velocity, [0.0, -P_MAX, 0.0])
    np.testing.assert_allclose(out.position, hand.position)
    fitted = ArmMotionModel(form="fitted").predict(
        hand, turning_face((0.0, 1.0), math.pi / 4), dt=0.1
    )
    d = 0.05 + 0.30 * math.pi / 4
    np.testing.assert_allclose(fitted.predicted_position, [0.5, 0.0, 0.8 + d])
    np.testing.assert_allclose(fitted.predicted_velocity, [0.0, 0.0, d / 0.1])


def test_vectorised_prediction_and_displacement() -> None:
    model = ArmMotionModel(alpha=-0.1, beta=0.4)
    np.testing.assert_allclose(model.displacement([0.0, 0.1, -1.0]), [0.0, 0.0, 0.3])
    p = np.zeros((2, 3))
    dirs = np.array([[1.0, 0, 0], [0, 1.0, 0]])
    got = model.predicted_hand_position(p, dirs, np.array([math.pi / 2, math.pi / 4]))
    np.testing.assert_allclose(got, [[model.p_max, 0, 0], [0, model.p_max / 2, 0]])


def test_no_prediction_without_attention_direction_or_face() -> None:
    model = ArmMotionModel()
    hand = HandState(t=0.0, position=np.ones(3), predicted_position=np.zeros(3))
    for face in (
        turning_face((1.0, 0.0), 0.5, attention=0),
        turning_face((1.0, 0.0), 0.5, valid=False),
        turning_face((0.0, 0.0), 0.5),
    ):
        out = model.predict(hand, face)
        assert out.predicted_position is None and out.predicted_velocity is None
    eager = ArmMotionModel(require_attention=False)
    assert (
        eager.predict(hand, turning_face((1.0, 0.0), 0.5, attention=0)).predicted_position
        is not None
    )
    # direction from the side the head is turned to, although it is not moving
    still = FaceState(t=0.0, attention=1, a_h=0.5, turn_angles=np.array([-0.5, 0.0]))
    assert model.predict(hand, still).predicted_position is None
    side = ArmMotionModel(direction_source="angle").predict(hand, still)
    assert side.predicted_position[1] > 1.0  # person's right = world +y


def test_ordinary_least_squares_hand_computed() -> None:
    assert ordinary_least_squares([0, 1, 2], [1, 3, 5]) == pytest.approx((2.0, 1.0))
    with pytest.raises(ConfigError):
        ordinary_least_squares([1, 1], [0, 1])


def test_calibration_protocol_hand_computed() -> None:
    rad = np.radians
    people = [
        (rad([5, 7, 14, 31, 33, 39]), [0.10, 0.14, 0.20, 0.30, 0.50, 0.40]),
        (-rad([3, 16, 18, 90]), [0.08, 0.22, 0.26, 0.90]),  # left turns pool with right ones
    ]
    model = ArmMotionModel.calibrate(people)
    cal = model.calibration
    assert cal is not None and cal.people == 2 and cal.turns == 10
    # per person medians: [0.12, 0.20, -, 0.40] and [0.08, 0.24, -, 0.90 (90 deg -> last bin)]
    expected = {5.0: 0.10, 15.0: 0.22, 35.0: 0.40, 85.0: 0.90}
    for c, v in zip(cal.bin_centers_deg, cal.bin_displacement, strict=True):
        assert v == (pytest.approx(expected[c]) if c in expected else None)
    beta, alpha = np.polyfit(np.radians(list(expected)), list(expected.values()), 1)
    assert model.alpha == pytest.approx(alpha) and model.beta == pytest.approx(beta)
    # bins are half-open: 30 deg (given in radians) belongs to [30, 40)
    m = ArmMotionModel.calibrate([(rad([30.0, 5.0]), [0.5, 0.1])])
    assert m.calibration.bin_displacement[3] == pytest.approx(0.5)


def test_calibration_errors() -> None:
    with pytest.raises(ConfigError, match="outside every bin"):
        ArmMotionModel.calibrate([(np.radians([5, 95]), [0.1, 0.2])])
    with pytest.raises(ConfigError, match="fewer than two bins"):
        ArmMotionModel.calibrate([(np.radians([5, 6]), [0.1, 0.2])])
    with pytest.raises(ConfigError, match="equally long"):
        ArmMotionModel.calibrate([(np.radians([5, 16]), [0.1])])
    with pytest.raises(ConfigError, match=">= 0 m"):
        ArmMotionModel.calibrate([(np.radians([5, 16]), [0.1, -0.2])])
    with pytest.raises(ConfigError, match="P_max"):
        ArmMotionModel(alpha=0.0, beta=-1.0)
    with pytest.raises(ConfigError, match="move_duration"):
        ArmMotionModel(move_duration=0.0)


def test_json_round_trip(tmp_path: Path) -> None:
    model = ArmMotionModel.calibrate([(np.radians([5, 16, 44]), [0.1, 0.2, 0.4])], form="fitted")
    path = tmp_path / "arm.json"
    model.save(path)
    assert ArmMotionModel.load(path) == model
    assert json.loads(path.read_text())["format"] == "qp-psdapf/arm-motion-model"
    assert [p.name for p in tmp_path.iterdir()] == ["arm.json"]  # no temporary left behind
    assert ArmMotionModel.from_dict(ArmMotionModel().to_dict()) == ArmMotionModel()


HEAD = '{"format": "qp-psdapf/arm-motion-model", "version": 1,\n'
AB = '"alpha_m": 0.1, "beta_m_per_rad": 0.2'


@pytest.mark.parametrize(
    ("text", "line", "match"),
    [
        (HEAD + '"alpha_m": 0.1,,}', 2, "invalid JSON"),
        ("[1, 2]", None, "expected a JSON object"),
        ('{"format": "other", "version": 1}', 1, "'format' must be"),
        ('{"format": "qp-psdapf/arm-motion-model",\n"version": 2}', 2, "unsupported 'version'"),
        (HEAD + AB + ',\n"alpa": 3}', 3, "unknown key 'alpa'"),
        (HEAD + '"beta_m_per_rad": 0.2}', None, "missing key 'alpha_m'"),
        (HEAD + '"alpha_m": "0.1", "beta_m_per_rad": 0.2}', 2, "'alpha_m' must be a finite"),
        (HEAD + AB + ', "move_duration_s": -1}', None, "move_duration must be > 0"),
        (HEAD + AB + ', "form": "curvy"}', None, "form must be"),
        (HEAD + AB + ', "calibration": {"people": 1}}', 2, "malformed 'calibration'"),
    ],
)
def test_load_rejects_bad_files(tmp_path: Path, text: str, line: int | None, match: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(InputFileError, match=match) as info:
        ArmMotionModel.load(path)
    assert info.value.line == line
    assert str(info.value).startswith(str(path))


def test_load_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match="no such file"):
        ArmMotionModel.load(tmp_path / "none.json")


def test_constant_velocity_baseline() -> None:
    cv = ConstantVelocityPredictor(horizon=0.5)
    np.testing.assert_allclose(cv.predicted_hand_position([0, 0, 0], [1, 2, 0]), [0.5, 1.0, 0.0])
    hand = cv.predict(
        HandState(t=0.0, position=np.array([1.0, 0, 0]), velocity=np.array([0, 0, -2.0]))
    )
    np.testing.assert_allclose(hand.predicted_position, [1.0, 0, -1.0])
    np.testing.assert_allclose(hand.predicted_velocity, [0, 0, -2.0])
    x = np.array([[0.0, 0, 0], [1, 0, 0], [3, 0, 0], [6, 0, 0]])
    t = np.arange(4.0)
    np.testing.assert_allclose(backward_velocity(x, t, 1)[:, 0], [np.nan, 1, 2, 3])
    np.testing.assert_allclose(backward_velocity(x, t, 2)[:, 0], [np.nan, np.nan, 1.5, 2.5])
    np.testing.assert_allclose(cv.extrapolate(x, t, 1)[3], [7.5, 0, 0])
    with pytest.raises(ConfigError):
        ConstantVelocityPredictor(horizon=0.0)
