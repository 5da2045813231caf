"""Limits: separation rows (finite differences, signs, narrow phases), velocity and EE bounds."""

from __future__ import annotations

import math

import mink
import mujoco
import numpy as np
import pytest
from _qp_helpers import gripper, place_hand
from scipy.optimize import linprog

from qp_psdapf import ConfigError
from qp_psdapf.human.bodies import HumanBodies
from qp_psdapf.qp import (
    EndEffectorMotionLimit,
    EnvironmentClearanceLimit,
    HumanSeparationLimit,
    ProtectiveSeparation,
    ScaledVelocityLimit,
    polytope_directions,
    robot_collision_geoms,
)
from qp_psdapf.robot import tiago_limits

DT = 0.01


def _near_forearm_hand(scene, q) -> np.ndarray:
    """A hand position 12 cm beside the arm's forearm (arm_4) for configuration q."""
    data = mujoco.MjData(scene)
    data.qpos[:] = q
    mujoco.mj_kinematics(scene, data)
    return data.body("arm_4_link").xpos + np.array([0.0, 0.0, 0.18])


def _pair_distance(scene, data, g1, g2):
    return float(mujoco.mj_geomDistance(scene, data, g1, g2, 10.0, np.zeros(6)))


def _hand_rows(scene, q, hand, velocity=None, **options):
    """A HumanSeparationLimit's rows for one hand (the scene's hand geom put there too)."""
    limit = HumanSeparationLimit(scene, **options)
    configuration = mink.Configuration(scene)
    place_hand(configuration, hand, q)
    limit.update(HumanBodies.hand(hand, velocity))
    limit.compute_rows(configuration, DT)
    return limit, configuration


def test_separation_gradient_matches_finite_differences(scene, ready):
    hand = _near_forearm_hand(scene, ready)
    limit, configuration = _hand_rows(scene, ready, hand)
    assert limit.n_active >= 2
    hand_geom = scene.geom("human_hand_geom").id
    coefficient = 1.0 + limit.gain * limit.separation.robot_speed_coefficient / DT
    for i, row in enumerate(limit.rows):
        d = _pair_distance(scene, configuration.data, row.robot_geom, hand_geom)
        if scene.geom_type[row.robot_geom] != mujoco.mjtGeom.mjGEOM_CYLINDER:
            assert row.distance == pytest.approx(d, abs=1e-6)
        # Only the robot's closing speed enlarges the bound: the ISO coefficient applies
        # to rows with h >= 0 (closing is what they limit), 1 to the others.
        gradient = -limit.G[i] / (coefficient if limit.h[i] >= 0.0 else 1.0)
        eps = 1e-6
        for j in range(scene.nv):
            dq = np.zeros(scene.nv)
            dq[j] = eps
            moved, _ = _hand_rows(scene, ready + dq, hand)
            after = {r.robot_geom: r.distance for r in moved.rows}
            assert (after[row.robot_geom] - row.distance) / eps == pytest.approx(
                gradient[j], abs=2e-5
            )


def test_rows_are_satisfied_inside_the_safe_set_and_violated_outside(scene, ready):
    x = gripper(scene, ready)
    bound = ProtectiveSeparation().static_part(0.0)
    for offset, inside in ((bound + 0.08, True), (bound * 0.5, False)):
        hand = x + np.array([0.0, 0.0, 0.045 + 0.045 + offset])  # above the tool proxy
        limit, _ = _hand_rows(scene, ready, hand)
        count = limit.n_active
        assert count >= 1
        closest = int(np.argmin([r.distance for r in limit.rows]))
        zero = np.zeros(scene.nv)
        standing_ok = bool(np.all(limit.G[:count] @ zero <= limit.h[:count]))
        assert standing_ok == inside
        # Moving the robot point straight at the hand violates the closest row; moving
        # straight away satisfies it.
        gradient = -limit.G[closest]
        toward = -gradient / np.linalg.norm(gradient) * 0.01
        away = gradient / np.linalg.norm(gradient) * 0.01
        assert limit.G[closest] @ toward > limit.h[closest]
        assert limit.G[closest] @ away <= limit.h[closest] or not inside


def test_hand_velocity_is_fed_forward(scene, ready):
    hand = gripper(scene, ready) + np.array([0.0, 0.0, 0.3])
    still, _ = _hand_rows(scene, ready, hand)
    coming, _ = _hand_rows(scene, ready, hand, (0.0, 0.0, -0.5))  # down at the tool
    i = int(np.argmin([r.distance for r in still.rows]))
    j = int(np.argmin([r.distance for r in coming.rows]))
    assert coming.h[j] < still.h[i] - 0.5 * DT  # the hand's own motion is subtracted
    assert coming.rows[j].bound > ProtectiveSeparation().static_part(0.0)  # and S_h grows


def test_detection_distance_covers_a_hand_at_full_speed(scene):
    limit = HumanSeparationLimit(scene)
    sep = limit.separation
    full = limit.detection_distance(sep.max_human_speed, DT)
    assert full >= sep.distance(sep.max_human_speed, 0.0) + sep.max_human_speed * DT
    assert limit.detection_distance(0.0, DT) < full


def test_protective_separation_distance_by_hand():
    sep = ProtectiveSeparation(
        reaction_time=0.1,
        stopping_time=0.2,
        intrusion=0.01,
        human_uncertainty=0.02,
        robot_uncertainty=0.005,
        d_min=0.05,
    )
    # S_h = 1.0 * (0.1 + 0.2) = 0.3; S_r + S_s = 0.5 * (0.1 + 0.1) = 0.1; + C + Z = 0.035
    assert sep.distance(1.0, 0.5) == pytest.approx(0.3 + 0.1 + 0.035)
    # The floor: d_min on the true separation plus the position uncertainties.
    assert sep.floor == pytest.approx(0.05 + 0.02 + 0.005)
    assert sep.distance(0.0, 0.0) == pytest.approx(0.075)
    assert sep.static_part(0.0) == pytest.approx(0.075)
    assert np.allclose(sep.static_part_array([0.0, 1.0]), [0.075, 0.3 + 0.035])
    assert sep.robot_speed_coefficient == pytest.approx(0.2)
    with pytest.raises(ConfigError):
        ProtectiveSeparation(d_min=0.0)
    with pytest.raises(ConfigError):
        ProtectiveSeparation(reaction_time=-1.0)


def test_scaled_velocity_limit_uses_the_urdf_limits(scene):
    limit = ScaledVelocityLimit(scene)
    assert np.allclose(limit.velocity, tiago_limits().velocity)
    limit.set_scale(0.25)
    constraint = limit.compute_qp_inequalities(mink.Configuration(scene), DT)
    assert np.allclose(constraint.h[: scene.nv], 0.25 * DT * limit.velocity)
    for bad in (0.0, 1.5, math.nan):
        with pytest.raises(ConfigError):
            limit.set_scale(bad)


def test_ee_polytope_contains_the_ball_and_little_more():
    for kind, kappa in (("26", 1.13), ("14", 1.24)):
        directions = polytope_directions(kind)
        assert np.allclose(np.linalg.norm(directions, axis=1), 1.0)
        rng = np.random.default_rng(0)
        worst = 0.0
        for _ in range(200):
            c = rng.normal(size=3)
            result = linprog(
                -c / np.linalg.norm(c),
                A_ub=directions,
                b_ub=np.ones(len(directions)),
                bounds=[(None, None)] * 3,
            )
            worst = max(worst, float(np.linalg.norm(result.x)))
        assert 1.0 < worst <= kappa  # every unit step allowed, none longer than kappa


def test_ee_limit_rows(scene, ready):
    limit = EndEffectorMotionLimit(scene)
    configuration = mink.Configuration(scene)
    configuration.update(ready)
    assert limit.compute_qp_inequalities(configuration, DT).inactive  # no bound yet
    limit.set_bounds(speed=0.2, step_rate=0.1)
    assert limit.binding == "ee_step"
    constraint = limit.compute_qp_inequalities(configuration, DT)
    assert np.allclose(constraint.h, 0.1 * DT)
    jac = np.zeros((3, scene.nv))
    mujoco.mj_jacSite(scene, configuration.data, jac, None, scene.site("gripper").id)
    assert np.allclose(constraint.G, limit.directions @ jac)
    with pytest.raises(ConfigError):
        limit.set_bounds(0.0, 0.1)


def _table_configuration(scene, ready, height_above_top):
    """The ready pose with arm_1 turned until the arm is ``height_above_top`` over the table [m].

    Turning the shoulder (within its limits) from the ready pose swings the elbow
    down onto the table top; bisection finds the angle.
    """
    table_top = scene.geom("table_top").id
    robot = robot_collision_geoms(scene)
    data = mujoco.MjData(scene)
    joint = scene.joint("arm_1_joint").qposadr[0]

    def gap(angle):
        q = ready.copy()
        q[joint] = angle
        data.qpos[:] = q
        mujoco.mj_kinematics(scene, data)
        return min(_pair_distance(scene, data, g, table_top) for g in robot), q

    low, high = ready[joint], ready[joint] + 0.36  # gap(low) > 6 cm, gap(high) < 0
    assert gap(low)[0] > height_above_top > gap(high)[0]
    for _ in range(40):
        middle = 0.5 * (low + high)
        if gap(middle)[0] > height_above_top:
            low = middle
        else:
            high = middle
    d, q = gap(low)
    assert d == pytest.approx(height_above_top, abs=1e-6)
    return q


def test_environment_rows_keep_the_clearance_from_the_table(scene, ready):
    from qp_psdapf.qp import environment_geoms

    limit = EnvironmentClearanceLimit(scene, clearance=0.02)
    configuration = mink.Configuration(scene)
    far = np.array([3.0, 2.0, 1.5])  # the person out of reach: only the table counts
    table_top = scene.geom("table_top").id
    for gap, inside in ((0.035, True), (0.01, False)):
        q = _table_configuration(scene, ready, gap)
        place_hand(configuration, far, q)
        assert limit.compute_rows(configuration, DT) >= 1
        env = range(limit.n_active)
        assert all(limit.row_geoms(i)[1] in environment_geoms(scene) for i in env)
        assert all(kind == "environment" for kind in limit.row_kind)
        assert [limit.row_name(i) for i in env] == limit.row_names  # one row, or all
        table_rows = [i for i in env if limit.row_geoms(i)[1] == table_top]
        assert table_rows
        i = table_rows[0]
        # Outside the clearance the gap may close by a fraction of its excess; inside
        # it, no further approach is allowed but standing still stays feasible.
        robot_geom = limit.row_geoms(i)[0]
        d0 = _pair_distance(scene, configuration.data, robot_geom, table_top)
        assert (d0 > 0.02) == inside
        expected = limit.gain * (d0 - 0.02) if inside else 0.0
        assert limit.h[i] == pytest.approx(expected, abs=1e-6)
        # The row's gradient is the finite-difference derivative of the table distance.
        for j in range(scene.nv):
            dq = np.zeros(scene.nv)
            dq[j] = 1e-6
            place_hand(configuration, far, q + dq)
            fd = (_pair_distance(scene, configuration.data, robot_geom, table_top) - d0) / 1e-6
            assert fd == pytest.approx(-limit.G[i, j], abs=2e-5)
        place_hand(configuration, far, q)
        # Lowering the torso further (into the table) violates the row.
        down = np.zeros(scene.nv)
        down[scene.joint("torso_lift_joint").dofadr[0]] = -0.05
        assert limit.G[i] @ down > limit.h[i]
        constraint = limit.compute_qp_inequalities(configuration, DT)
        assert constraint.G is not None and constraint.G.shape[0] == limit.n_active


def test_environment_rows_reject_overlapping_geom_sets(scene):
    from qp_psdapf.qp import robot_collision_geoms

    robot = scene.geom(robot_collision_geoms(scene)[0]).name
    with pytest.raises(ConfigError, match="environment geoms"):
        EnvironmentClearanceLimit(scene, environment=[robot])


def test_arm_inside_the_table_clearance_does_not_lift_the_psychological_limits(scene, ready):
    from _qp_helpers import observation

    from qp_psdapf.qp import PsdapfController

    q = _table_configuration(scene, ready, 0.01)  # the elbow 1 cm over the table top
    controller = PsdapfController(scene)
    controller.reset(q)
    far = np.array([3.0, 2.0, 1.5])
    for k in range(5):
        command = controller.step(observation(k * DT, q, far))
        assert not command.elastic  # the table is not a person: no slack, no lifted limits
        assert command.fallback is None
        limit = controller.environment_limit
        table_rows = [
            i for i in range(limit.n_active) if limit.row_geoms(i)[1] == scene.geom("table_top").id
        ]
        assert table_rows
        dq = command.q_target - q
        assert np.all(limit.G[table_rows] @ dq <= limit.h[table_rows] + 1e-4)
        q = command.q_target


@pytest.mark.parametrize("dt", [0.0, -0.01, math.nan, math.inf])
def test_every_limit_refuses_a_period_that_is_no_period_at_its_mink_entry(scene, ready, dt):
    """``compute_qp_inequalities`` is mink's entry point, open to anyone: a zero period
    divided by zero, a negative or NaN one gave rows that meant nothing (or, for the
    end-effector bound, silently none)."""
    from qp_psdapf import DataError

    configuration = mink.Configuration(scene)
    configuration.update(ready)
    separation = HumanSeparationLimit(scene)
    separation.update(HumanBodies.hand(gripper(scene, ready) + np.array([0.1, 0.0, 0.0])))
    ee = EndEffectorMotionLimit(scene)
    ee.set_bounds(speed=0.2, step_rate=0.2)
    limits = [
        separation,
        EnvironmentClearanceLimit(scene, clearance=0.02),
        ScaledVelocityLimit(scene),
        ee,
    ]
    for limit in limits:
        with pytest.raises(DataError, match="dt"):
            limit.compute_qp_inequalities(configuration, dt)
        assert np.all(np.isfinite(limit.compute_qp_inequalities(configuration, 0.01).h))
