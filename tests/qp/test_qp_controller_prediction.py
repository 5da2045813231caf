"""PsdapfController and the face: the lost face, the predicted hand, its hold and its yield."""

from __future__ import annotations

import numpy as np
from _qp_helpers import GOAL, gripper, observation

from qp_psdapf.human import FaceState
from qp_psdapf.qp import ControllerConfig, Observation, PsdapfController, TrackedPoint


def test_lost_face_is_the_cautious_mode(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    lost = FaceState(t=0.0, valid=False, e_x=1, attention=1, lost_reason="success = 0")
    command = controller.step(observation(0.0, ready, GOAL + np.array([0.2, 0.0, 0.0]), face=lost))
    f = controller.config.psdapf
    assert command.speed == f.speed_min and command.step_size == f.step_min
    assert command.predicted_hand is not None  # the hand itself, widened
    handed = controller.separation_limit.bodies.parts
    predicted = [p for p in handed if p.kind == "predicted"]
    assert [p.radius for p in predicted] == [controller.config.lost_face_radius]
    # and no face frame at all for longer than max_face_age counts as lost too
    controller.reset(ready)
    command = controller.step(
        observation(0.0, ready, GOAL + np.array([0.2, 0, 0]), face=FaceState(t=0.0))
    )
    assert command.face.valid
    late = Observation(
        t=1.0, q=ready, goal=GOAL, hand=TrackedPoint(1.0, GOAL + np.array([0.2, 0, 0]))
    )
    assert not controller.step(late).face.valid


def test_no_prediction_ablation_has_no_predicted_rows(scene, ready):
    turned = FaceState(
        t=0.0,
        attention=1,
        a_h=0.8,
        turn_direction=np.array([1.0, 0.0]),
        turn_angles=np.array([0.8, 0.0]),
    )
    for method, expect in (("qp_psdapf", True), ("qp_no_prediction", False)):
        controller = PsdapfController(scene, ControllerConfig(method=method))
        controller.reset(ready)
        controller.step(observation(0.0, ready, GOAL + np.array([0.3, 0, 0]), face=turned))
        command = controller.step(
            observation(0.01, ready, GOAL + np.array([0.3, 0, 0]), face=turned)
        )
        assert (command.predicted_hand is not None) == expect


def _turned(t: float) -> FaceState:
    """A face turned hard to one side: the paper's H = 1 with a turn direction."""
    return FaceState(
        t=t,
        attention=1,
        a_h=1.5,
        turn_direction=np.array([1.0, 0.0]),
        turn_angles=np.array([1.5, 0.0]),
    )


def test_a_prediction_is_held_after_the_turn_then_dropped(scene, ready):
    hold = 0.05
    controller = PsdapfController(scene, ControllerConfig(prediction_hold=hold))
    controller.reset(ready)
    hand = GOAL + np.array([0.5, 0.0, 0.0])
    controller.step(observation(0.0, ready, hand, face=_turned(0.0)))
    made = controller.step(observation(0.01, ready, hand, face=_turned(0.01))).predicted_hand
    assert made is not None
    held = dropped = 0
    for k in range(2, 12):  # the head is still again: no fresh prediction
        t = k * 0.01
        predicted = controller.step(observation(t, ready, hand, face=FaceState(t=t))).predicted_hand
        if t - 0.01 <= hold + 1e-9:
            assert predicted is not None and np.allclose(predicted, made)
            held += 1
        else:
            assert predicted is None
            dropped += 1
    assert held >= 4 and dropped >= 4


def test_a_prediction_on_the_arm_yields_without_lifting_the_psychological_limits(scene, ready):
    far = GOAL + np.array([0.5, 0.0, 0.0])
    probe = PsdapfController(scene)
    probe.reset(ready)
    probe.step(observation(0.0, ready, far, face=_turned(0.0)))
    predicted = probe.step(observation(0.01, ready, far, face=_turned(0.01))).predicted_hand
    assert predicted is not None
    # Place the hand so that its prediction lands on the gripper.
    hand = gripper(scene, ready) - (predicted - far)
    controller = PsdapfController(scene)
    controller.reset(ready)
    controller.step(observation(0.0, ready, hand, face=_turned(0.0)))
    command = controller.step(observation(0.01, ready, hand, face=_turned(0.01)))
    limit = controller.separation_limit
    measured = [i for i, kind in enumerate(limit.row_kind) if kind != "predicted"]
    assert all(limit.h[i] >= 0.0 for i in measured)  # the real hand is outside its bound
    assert command.elastic and not controller.qp.limits_lifted
    assert command.fallback is None
    bound = controller.velocity_limit.bound(controller.config.dt)
    assert np.all(np.abs(command.dq) <= bound + 1e-6)  # the scaled joint speeds still hold
    # The same robot with the measured hand itself on the gripper: safety first.
    lifted = PsdapfController(scene)
    lifted.reset(ready)
    inside = gripper(scene, ready) + np.array([0.0, 0.0, 0.05])
    lifted.step(observation(0.0, ready, inside))
    assert lifted.step(observation(0.01, ready, inside)).elastic
    assert lifted.qp.limits_lifted
