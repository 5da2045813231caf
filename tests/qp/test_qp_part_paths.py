"""The paths of the further parts (qp/part_paths.py): drawn as the hand's is."""

from __future__ import annotations

import numpy as np
import pytest
from _qp_helpers import GOAL, gripper, observation

from qp_psdapf.human.bodies import PART_KINDS, BodyPart, HumanBodies
from qp_psdapf.qp import ControllerConfig, PsdapfController
from qp_psdapf.qp.part_paths import with_paths


def test_a_moving_part_gets_the_hands_path_and_a_still_or_predicted_one_none():
    config = ControllerConfig()
    v = np.array([0.0, -1.0, 0.5])
    parts = HumanBodies.of(
        [
            BodyPart.sphere((0.5, 0.2, 0.9), 0.045, v, uncertainty=0.03, name="left_hand"),
            BodyPart.capsule((0.4, 0.0, 1.0), (0.4, 0.2, 1.0), 0.04, v, name="forearm2"),
            BodyPart.sphere((0.9, 0.0, 1.5), 0.1, (0.0, 0.0, 0.1), name="slow_head"),
            BodyPart.sphere((0.6, 0.0, 0.9), 0.06, v, kind="predicted", name="guess"),
        ]
    ).checked()
    out = with_paths(parts, config)
    assert out.names == (*parts.names, "left_hand.path", "forearm2.path")
    T, a, s = config.path_horizon, config.path_acceleration, float(np.linalg.norm(v))
    reach = (s * T + 0.5 * a * T * T) / s
    path = {p.name: p for p in out.parts}
    hand = path["left_hand.path"]
    assert hand.kind == "path"
    assert np.allclose(hand.start, (0.5, 0.2, 0.9)) and np.allclose(
        hand.end, hand.start + v * reach
    )
    assert hand.radius == pytest.approx(config.hand_radius) and hand.uncertainty == 0.03
    assert np.allclose(hand.velocity, v)
    arm = path["forearm2.path"]
    assert np.allclose(arm.start, (0.4, 0.1, 1.0)) and arm.radius == pytest.approx(0.14)
    assert with_paths(parts, ControllerConfig(path_horizon=0.0)) is parts
    still = HumanBodies.of([BodyPart.sphere((0.5, 0.2, 0.9), 0.045, name="still")]).checked()
    assert with_paths(still, config) is still
    assert out.kind[-2:].tolist() == [PART_KINDS.index("path")] * 2


def test_the_controller_keeps_the_arm_from_the_path_of_a_moving_other_part(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    far = x0 + np.array([1.0, 0.0, 0.3])
    other = HumanBodies.of(
        [BodyPart.sphere(x0 + np.array([0.0, 0.0, -0.35]), 0.045, (0.0, 0.0, 0.5), name="h2")]
    )
    controller.step(observation(0.0, ready, far, goal=GOAL)._replace(others=other))
    limit = controller.separation_limit
    assert "h2.path" in limit.bodies.names
    assert any(name.endswith("/h2.path") for name in limit.row_names)
