"""hand_prediction: the compiled P_pre and V_pre are the arm model's, bit for bit; the hold."""

from __future__ import annotations

import numpy as np
import pytest

from qp_psdapf.human import FaceState, HandState
from qp_psdapf.human.frame import HumanFrame
from qp_psdapf.human.prediction import ArmMotionModel
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.qp.hand_prediction import (
    CURRENT,
    FRESH,
    HELD_SIZE,
    KEPT,
    NO_PREDICTION,
    predict_hand,
    prediction_constants,
)


def _predict(config, face, hand, velocity, now, held):
    model = config.arm_motion
    source = face.turn_direction if model.direction_source == "turn" else face.turn_angles
    h, v = source.tolist()
    out = np.full((2, 3), np.nan)
    kind = predict_hand(
        hand, velocity, now, face.valid, bool(face.attention), h, v, face.a_h,
        prediction_constants(config), held, out,
    )  # fmt: skip
    return kind, out


@pytest.mark.parametrize("form", ["literal", "fitted"])
@pytest.mark.parametrize("source", ["turn", "angle"])
@pytest.mark.parametrize("require_attention", [True, False])
def test_a_fresh_prediction_is_the_models_bit_for_bit(form, source, require_attention):
    rng = np.random.default_rng(3)
    frame = HumanFrame(left=(0.6, -0.8, 0.0), up=(0.0, 0.0, 1.0))
    for _ in range(200):
        alpha, beta = rng.uniform(-0.3, 0.1), rng.uniform(0.05, 0.5)  # fitted D < 0 too
        if alpha + beta * np.pi / 2 <= 0.0:
            continue
        model = ArmMotionModel(
            alpha=alpha, beta=beta, form=form, direction_source=source,
            require_attention=require_attention, move_duration=rng.uniform(0.2, 1.0),
        )  # fmt: skip
        config = ControllerConfig(arm_motion=model, human_frame=frame)
        turn = rng.normal(size=2) * (rng.uniform() < 0.9)  # sometimes no turn
        face = FaceState(
            t=0.5, attention=int(rng.uniform() < 0.6), a_h=rng.uniform(0.0, 1.6),
            turn_direction=turn, turn_angles=rng.normal(size=2) * 0.3,
        )  # fmt: skip
        hand, velocity = rng.normal(size=3), rng.normal(size=3)
        expected = model.predict(HandState(t=0.5, position=hand, velocity=velocity), face, frame)
        kind, out = _predict(config, face, hand, velocity, 0.5, np.zeros(HELD_SIZE))
        if expected.predicted_position is None:
            assert kind == NO_PREDICTION
        else:
            assert kind == FRESH
            np.testing.assert_array_equal(out[0], expected.predicted_position)
            np.testing.assert_array_equal(out[1], expected.predicted_velocity)


def test_a_prediction_is_held_for_its_time_then_dropped_and_a_lost_face_is_the_hand():
    config = ControllerConfig(prediction_hold=0.3)
    hand, velocity, held = np.array([0.5, 0.0, 1.0]), np.array([0.1, 0.0, 0.0]), np.zeros(8)
    turning = FaceState(t=0.0, attention=1, a_h=0.8, turn_direction=np.array([1.0, 0.0]))
    kind, fresh = _predict(config, turning, hand, velocity, 0.0, held)
    assert kind == FRESH and not np.array_equal(fresh[0], hand)
    still = FaceState(t=0.2, attention=1, a_h=0.8)  # no turn direction: nothing fresh
    kind, kept = _predict(config, still, hand + 0.1, velocity, 0.2, held)
    assert kind == KEPT
    np.testing.assert_array_equal(kept, fresh)  # still in the world, as it was
    kind, _ = _predict(config, still, hand, velocity, 0.31, held)
    assert kind == NO_PREDICTION and held[0] == 0.0
    assert _predict(config, still, hand, velocity, 0.32, held)[0] == NO_PREDICTION
    lost = FaceState(t=0.4, valid=False, e_x=1, attention=1, lost_reason="lost")
    kind, current = _predict(config, lost, hand, velocity, 0.4, held)
    assert kind == CURRENT
    np.testing.assert_array_equal(current, [hand, velocity])
