"""PsdapfController's separation guarantee: moving hands, a second hand, the hand's placing."""

from __future__ import annotations

import math

import mink
import mujoco
import numpy as np
import pytest
from _qp_helpers import GOAL, gripper, observation, run, sphere_distance

from qp_psdapf.qp import (
    ControllerConfig,
    Observation,
    PsdapfController,
    TrackedPoint,
    human_geoms,
    robot_collision_geoms,
)


def test_a_sphere_at_half_a_metre_per_second_passes_stock_mink_but_not_us(scene, ready):
    """The anchor: stock mink's CollisionAvoidanceLimit ignores the obstacle's motion."""
    x0 = gripper(scene, ready)
    start = x0 + np.array([0.45, 0.0, 0.0])

    def hand_at(t: float) -> np.ndarray:
        # 0.5 m/s straight at the gripper, stopping 5 cm past where the gripper started
        # (short of the robot's own body, which cannot get out of the way).
        return start + np.array([-0.5 * min(t, 0.8), 0.0, 0.0])

    hand_geom = scene.geom("human_hand_geom").id
    robot = robot_collision_geoms(scene)
    d_min = 0.05

    def clearance(data) -> float:
        return min(
            mujoco.mj_geomDistance(scene, data, g, hand_geom, 10.0, np.zeros(6)) for g in robot
        )

    # Stock mink: differential IK holding the gripper at its start pose.
    configuration = mink.Configuration(scene)
    configuration.update(ready)
    task = mink.FrameTask("gripper", "site", position_cost=1.0, orientation_cost=0.0)
    task.set_target_from_configuration(configuration)
    names = [scene.geom(g).name for g in robot]
    avoid = mink.CollisionAvoidanceLimit(
        scene,
        [(names, [scene.geom(g).name for g in human_geoms(scene)])],
        minimum_distance_from_collisions=d_min,
        collision_detection_distance=0.3,
    )
    limits = [mink.ConfigurationLimit(scene), avoid]
    stock = []
    mocap = scene.body_mocapid[scene.body("human_hand").id]
    for k in range(150):
        configuration.data.mocap_pos[mocap] = hand_at(k * 0.01)
        configuration.update(configuration.q)
        stock.append(clearance(configuration.data))
        velocity = mink.solve_ik(configuration, [task], 0.01, "daqp", limits=limits)
        configuration.integrate_inplace(velocity, 0.01)
    assert min(stock) < d_min  # the hand goes through

    controller = PsdapfController(scene)
    controller.reset(ready)
    data = mujoco.MjData(scene)
    ours = []
    for _t, q, _command in run(controller, ready, hand_at, 150, goal=x0):
        data.qpos[:] = q
        data.mocap_pos[mocap] = hand_at(_t + 0.01)
        mujoco.mj_kinematics(scene, data)
        ours.append(clearance(data))
    assert min(ours) >= d_min
    assert controller.fallbacks == 0


@pytest.mark.parametrize("extrapolate", [True, False])
def test_without_tracker_the_given_hand_is_moved_forward_to_the_tick(scene, ready, extrapolate):
    config = ControllerConfig(extrapolate_hand=extrapolate, tracker=None)
    controller = PsdapfController(scene, config)
    controller.reset(ready)
    p, v = GOAL + np.array([0.4, 0.0, 0.0]), np.array([-0.5, 0.2, 0.0])
    age = 0.05  # a 30 Hz tracker with latency: the measurement is 50 ms old
    observation_ = Observation(
        t=1.0,
        q=ready,
        goal=GOAL,
        hand=TrackedPoint(1.0 - age, p, v),
        elbow=TrackedPoint(1.0 - age, p + np.array([0.25, 0.0, 0.0])),
    )
    controller.step(observation_)
    placed = _handed(controller, "hand").start
    expected = p + v * age if extrapolate else p
    assert np.allclose(placed, expected, atol=1e-12)


def test_the_tracked_hand_is_extrapolated_to_the_tick(scene, ready):
    """With the tracker, the hand is where the filter says it is *now*, not at capture."""
    controller = PsdapfController(scene)
    controller.reset(ready)
    p0, v = GOAL + np.array([0.45, 0.0, 0.1]), np.array([-0.5, 0.2, 0.0])
    age = 0.05
    for k in range(60):  # a 30 Hz tracker, 50 ms late, a hand moving at constant speed
        t = k * 0.01
        capture = math.floor((t - age) * 30.0) / 30.0
        hand = TrackedPoint(capture, p0 + v * capture)
        controller.step(Observation(t=t, q=ready, goal=GOAL, hand=hand))
    placed = _handed(controller, "hand").start
    assert np.allclose(placed, p0 + v * t, atol=2e-3)  # where the hand is at the tick


def _handed(controller, name):
    """The part called ``name`` in what the controller handed its separation limit."""
    return next(p for p in controller.separation_limit.bodies.parts if p.name == name)


def test_a_second_hand_is_guarded_like_the_first(scene, ready):
    """The tracked hand far away; the other hand (``others``) comes at the gripper at
    0.5 m/s and stops past where it was: the arm gives way to it and keeps d_min."""
    from qp_psdapf.human.bodies import BodyPart, HumanBodies
    from qp_psdapf.qp.limits import robot_collision_geoms

    x0 = gripper(scene, ready)
    start = x0 + np.array([0.0, 0.45, 0.0])
    controller = PsdapfController(scene)
    controller.reset(ready)
    far = x0 + np.array([1.0, 0.0, 0.3])
    geoms = robot_collision_geoms(scene)
    data = mujoco.MjData(scene)
    q = ready.copy()
    closest = np.inf
    for k in range(150):
        t = k * 0.01
        other = start + np.array([0.0, -0.5 * min(t, 0.8), 0.0])
        velocity = (0.0, -0.5 if t < 0.8 else 0.0, 0.0)
        others = HumanBodies.of([BodyPart.sphere(other, 0.045, velocity, name="left_hand")])
        obs = observation(t, q, far, goal=x0)._replace(others=others)
        command = controller.step(obs)
        assert command.fallback is None
        q = command.q_target
        closest = min(closest, sphere_distance(scene, data, geoms, q, other))
    assert closest >= 0.05
    assert "left_hand" in controller.separation_limit.bodies.names


@pytest.mark.parametrize("given", [None, (np.nan, 0.0, 0.0), (0.0, np.inf, 0.0)])
def test_without_tracker_a_hand_velocity_not_given_is_the_positions(scene, ready, given):
    # A velocity that is no number is no "still": the positions say how fast it comes.
    controller = PsdapfController(scene, ControllerConfig(tracker=None))
    controller.reset(ready)
    p0, v = GOAL + np.array([0.4, 0.0, 0.0]), np.array([-0.5, 0.2, 0.0])
    for k in range(5):
        t = k * 0.01
        velocity = None if given is None or k == 0 else np.array(given)
        hand = TrackedPoint(t, p0 + v * t, velocity)
        controller.step(Observation(t=t, q=ready, goal=GOAL, hand=hand))
    assert np.allclose(_handed(controller, "hand").velocity, v, atol=1e-9)
