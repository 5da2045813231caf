"""The separation meter against MuJoCo's own pairwise distance, and its compiled parts."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from qp_psdapf.core.exceptions import DataError
from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.qp.limits import human_geoms, robot_collision_geoms
from qp_psdapf.safety.meter import (
    SEPARATION_CAP,
    SeparationMeter,
    closing_speed,
    nearest_contact,
)
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model


@pytest.fixture(scope="module")
def model():
    return scenario_model()


def _scene(model, offset):
    """The strike scenario's arm, the hand at ``offset`` from the gripper [m]."""
    data = mujoco.MjData(model)
    data.qpos[:8] = build_scenario("strike", 0, ScenarioOptions()).q0
    mujoco.mj_forward(model, data)
    hand = model.body_mocapid[model.body("human_hand").id]
    data.mocap_pos[hand] = data.site_xpos[model.site(GRIPPER_SITE).id] + offset
    mujoco.mj_forward(model, data)
    return data


def _brute_force(model, data):
    """The smallest robot-human distance over every pair (``mj_geomDistance``)."""
    best, normal = np.inf, None
    fromto = np.zeros(6)
    for r in robot_collision_geoms(model):
        for h in human_geoms(model):
            d = mujoco.mj_geomDistance(model, data, r, h, SEPARATION_CAP, fromto)
            if d < best:
                best, normal = d, fromto[3:] - fromto[:3]
    return best, normal


@pytest.mark.parametrize(
    "offset", [(0.12, 0.0, 0.0), (0.0, 0.15, 0.05), (0.05, -0.1, -0.08), (0.3, 0.2, 0.1)]
)
def test_the_meter_finds_the_closest_pair_mujoco_measures(model, offset):
    data = _scene(model, np.array(offset))
    pair = SeparationMeter(model).closest(data.qpos, data.mocap_pos, data.mocap_quat, data.qvel)
    distance, direction = _brute_force(model, data)
    assert distance < SEPARATION_CAP
    assert pair.distance == pytest.approx(distance, abs=1e-6)
    # The normal runs from the robot's witness point to the person's.
    assert np.linalg.norm(pair.normal) == pytest.approx(1.0)
    assert float(pair.normal @ direction) > 0.0


def test_nothing_within_the_cap_reads_as_the_cap(model):
    data = _scene(model, np.array([0.0, 0.0, 3.0]))
    pair = SeparationMeter(model).closest(data.qpos, data.mocap_pos, data.mocap_quat, data.qvel)
    assert pair.distance == SEPARATION_CAP
    assert pair.closing_speed == 0.0 and not pair.normal.any()


def test_the_closing_speed_is_the_witness_points_velocity_along_the_normal(model):
    data = _scene(model, np.array([0.15, 0.0, 0.0]))
    meter = SeparationMeter(model)
    qvel = np.random.default_rng(0).normal(size=model.nv)
    pair = meter.closest(data.qpos, data.mocap_pos, data.mocap_quat, qvel)
    # The finite-difference velocity of the robot's witness point, held in its body.
    _, _, point, robot = meter._closest_contact(data.qpos, data.mocap_pos, data.mocap_quat)
    body = int(model.geom_bodyid[robot])
    local = data.xmat[body].reshape(3, 3).T @ (point - data.xpos[body])
    h = 1e-7
    moved = mujoco.MjData(model)
    moved.qpos[:] = data.qpos + h * qvel
    mujoco.mj_kinematics(model, moved)
    later = moved.xpos[body] + moved.xmat[body].reshape(3, 3) @ local
    assert pair.closing_speed == pytest.approx(float(pair.normal @ (later - point) / h), rel=1e-5)


def test_nearest_contact_takes_the_first_closest_and_points_from_the_robot():
    is_robot = np.array([False, True, False])
    dist = np.array([0.3, 0.1, 0.1])
    geom = np.array([[1, 0], [2, 1], [1, 2]], dtype=np.int32)
    frame = np.zeros((3, 9))
    frame[:, :3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    pos = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    pair = np.zeros(7)
    # Contact 1 (the first of the two at 0.1 m): the robot is its second geom, so the
    # normal (from geom 1 to geom 2) flips, and the robot's witness point lies half
    # the distance behind the midpoint along it.
    robot = nearest_contact(dist, geom, frame, pos, is_robot, pair)
    assert robot == 1
    np.testing.assert_array_equal(pair, [0.1, 0.0, -1.0, 0.0, 1.0, 2.05, 3.0])


def test_closing_speed_is_n_dot_j_qdot():
    rng = np.random.default_rng(3)
    jac, qvel, normal = rng.normal(size=(3, 8)), rng.normal(size=8), rng.normal(size=3)
    assert closing_speed(normal, jac, qvel) == pytest.approx(float(normal @ (jac @ qvel)))


def test_joint_velocities_of_the_wrong_length_are_refused(model):
    data = _scene(model, np.array([0.12, 0.0, 0.0]))
    with pytest.raises(DataError, match="qvel"):
        SeparationMeter(model).closest(data.qpos, data.mocap_pos, data.mocap_quat, np.zeros(3))
