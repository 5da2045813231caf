"""PsdapfController: forces as costs, scaled limits, the separation guarantee, faults."""

from __future__ import annotations

import math

import mink
import mujoco
import numpy as np
import pytest
from _qp_helpers import GOAL, gripper, observation, one_part_pairs, run
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_psdapf import ConfigError, ObservationError
from qp_psdapf.human import Expression, FaceState
from qp_psdapf.qp import (
    ControllerConfig,
    Observation,
    PsdapfController,
    TrackedPoint,
    human_geoms,
    robot_collision_geoms,
)
from qp_psdapf.robot import tiago_limits

SAD = FaceState(t=0.0, expression=Expression.SAD, e_x=1)


def _jacobian(scene, q):
    data = mujoco.MjData(scene)
    data.qpos[:] = q
    mujoco.mj_kinematics(scene, data)
    mujoco.mj_comPos(scene, data)
    jac = np.zeros((3, scene.nv))
    mujoco.mj_jacSite(scene, data, jac, None, scene.site("gripper").id)
    return jac


def test_unconstrained_step_points_along_the_net_force(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    goal = x0 + np.array([0.2, 0.05, 0.0])  # level with the gripper: the torso stays free
    # A hand beside the path, inside the repulsion radius of the gripper.
    hand = x0 + np.array([0.12, 0.165, -0.02])
    checked = 0
    q = ready
    for k in range(60):
        command = controller.step(observation(k * 0.01, q, hand, goal=goal))
        force = command.net_force
        repelled = (
            np.linalg.norm(force - controller.config.k_att * (goal - gripper(scene, q))) > 1e-3
        )
        if not command.active_constraints and repelled:
            step = _jacobian(scene, q) @ command.dq
            cosine = step @ force / (np.linalg.norm(step) * np.linalg.norm(force))
            assert cosine > 0.95, (k, cosine)
            checked += 1
        q = command.q_target
    assert checked >= 20


def test_far_hand_reduces_to_plain_differential_ik(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    far = GOAL + np.array([0.0, 0.0, -5.0])  # under the floor: out of every field
    q = ready
    for k in range(30):
        assert controller.smoothing is not None
        previous = controller.smoothing.previous.copy()  # the step updates it afterwards
        command = controller.step(observation(k * 0.01, q, far))
        controller.smoothing.set_previous(previous)
        assert not command.elastic and command.min_separation == math.inf
        assert np.all(command.net_force == controller.config.k_att * (GOAL - gripper(scene, q)))
        # The same tasks and limits through stock mink.solve_ik (DAQP, from scratch).
        limits = [controller.configuration_limit, controller.velocity_limit, controller.ee_limit]
        velocity = mink.solve_ik(
            controller.configuration,
            controller.tasks,
            controller.config.dt,
            "daqp",
            damping=controller.qp.settings.damping,
            limits=limits,
        )
        assert np.abs(velocity * controller.config.dt - command.dq).max() < 1e-7
        controller.smoothing.set_previous(command.dq)
        q = command.q_target


def test_fulfilled_goal_gives_zero_motion(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    goal = gripper(scene, ready)
    command = controller.step(observation(0.0, ready, goal + np.array([0.0, 0.0, -5.0]), goal=goal))
    assert np.abs(command.dq).max() < 1e-9
    assert command.reached


def test_velocity_scale_and_ee_bound_are_respected_exactly(scene, ready):
    controller = PsdapfController(scene, ControllerConfig(psych="paper"))
    controller.reset(ready)
    velocity = tiago_limits().velocity
    scales = []
    for _t, q, command in run(
        controller,
        ready,
        lambda t: GOAL + np.array([0.0, 0.0, -5.0]),
        80,
        face_at=lambda t: (
            SAD._replace(t=t)
            if hasattr(SAD, "_replace")
            else FaceState(t=t, expression=Expression.SAD, e_x=1)
        ),
    ):
        s = command.velocity_scale
        assert np.all(np.abs(command.qdot) <= s * velocity + 1e-9)
        step = _jacobian(scene, q - command.dq) @ command.dq
        assert (
            float((controller.ee_limit.directions @ step).max()) <= command.ee_bound * 0.01 + 1e-7
        )
        scales.append(s)
    f = controller.config.psdapf
    assert scales[-1] == pytest.approx(min(f.speed_min, f.step_min / f.t_m) / f.speed)
    assert command.step_size == pytest.approx(f.step_min)


def test_no_psychology_ablation_keeps_nominal_speed(scene, ready):
    controller = PsdapfController(scene, ControllerConfig(method="qp_no_psych"))
    controller.reset(ready)
    for _t, _q, command in run(
        controller,
        ready,
        lambda t: GOAL + np.array([0, 0, -5.0]),
        40,
        face_at=lambda t: FaceState(t=t, expression=Expression.SAD, e_x=1),
    ):
        assert command.velocity_scale == 1.0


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


def test_malformed_observations_are_rejected(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = GOAL + np.array([0.3, 0, 0])
    with pytest.raises(ObservationError, match="q"):
        controller.step(observation(0.0, np.full(8, np.nan), hand))
    with pytest.raises(ObservationError, match="values"):
        controller.step(observation(0.0, ready[:5], hand))
    controller.step(observation(0.1, ready, hand))
    with pytest.raises(ObservationError, match="not after"):
        controller.step(observation(0.1, ready, hand))
    with pytest.raises(ConfigError):
        ControllerConfig(method="magic")  # type: ignore[arg-type]


def test_bad_hand_measurements_never_raise_and_unknown_means_dangerous(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    command = controller.step(observation(0.0, ready, [np.nan, 0.0, 1.0]))
    # Never seen a hand: hold still.
    assert command.fallback is not None and "no hand" in command.fallback
    assert command.hand_state == "none" and np.all(command.dq == 0.0)
    hand = gripper(scene, ready) + np.array([0.25, 0.0, 0.0])
    command = controller.step(observation(0.01, ready, hand))
    assert command.hand_state == "tracking" and command.fallback is None
    # The same measurement 0.99 s later: the track is lost, the hand could be anywhere
    # within 2 m/s of where it was; the arm keeps away from all of it, no fallback.
    stale = Observation(t=1.0, q=ready, goal=GOAL, hand=TrackedPoint(0.01, hand))
    command = controller.step(stale)
    assert command.hand_state == "lost"
    tracker = controller.config.tracker
    assert tracker is not None
    seen = tracker.lost_after  # lost after 0.1 s without a new measurement
    unseen = 0.5 * tracker.max_acceleration * (seen**2 - tracker.nominal_age**2)
    assert command.hand_uncertainty == pytest.approx(unseen + 2.0 * (0.99 - seen))
    assert command.fallback is None and np.all(np.isfinite(command.dq))
    limit = controller.separation_limit
    assert limit.n_active > 0
    closing = limit.G[: limit.n_active] @ command.dq
    assert np.all(closing <= np.maximum(limit.h[: limit.n_active], 0.0) + 1e-9)
    # A non-finite measurement later is not believed either, and does not raise.
    command = controller.step(observation(1.01, command.q_target, [np.nan, 0.0, 1.0]))
    assert command.hand_state == "lost" and np.all(np.isfinite(command.dq))


def test_solver_failure_returns_a_retreat_and_counts_it(scene, ready, monkeypatch):
    controller = PsdapfController(scene)
    controller.reset(ready)
    x = gripper(scene, ready)
    hand = x + np.array([0.0, 0.0, 0.12])
    controller.step(observation(0.0, ready, hand))
    monkeypatch.setattr(controller.qp, "_solve_osqp", lambda: (None, "forced failure", 0))
    command = controller.step(observation(0.01, ready, hand))
    assert command.fallback == "solver: forced failure"
    assert controller.fallbacks == 1
    assert np.all(np.isfinite(command.dq)) and np.any(command.dq != 0.0)
    # The retreat opens every active row's gap, within the box.
    limit = controller.separation_limit
    assert np.all(limit.G[: limit.n_active] @ command.dq <= 1e-12)
    assert np.all(command.dq <= controller.qp.upper[:8] + 1e-12)
    assert np.all(command.dq >= controller.qp.lower[:8] - 1e-12)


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


finite = st.floats(-1.0, 1.0, allow_nan=False)


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    q_unit=st.lists(st.floats(0.02, 0.98), min_size=8, max_size=8),
    hand_offset=st.tuples(finite, finite, finite),
    hand_velocity=st.tuples(finite, finite, finite),
    e_x=st.sampled_from([0, 1]),
    attention=st.sampled_from([0, 1]),
    valid=st.booleans(),
    a_h=st.floats(0.0, 1.5),
)
def test_random_observations_never_give_nan_or_break_limits(
    scene, q_unit, hand_offset, hand_velocity, e_x, attention, valid, a_h
):
    limits = tiago_limits()
    q = limits.lower + np.array(q_unit) * (limits.upper - limits.lower)
    controller = PsdapfController(scene)
    controller.reset(q)
    face = FaceState(
        t=0.0,
        valid=valid,
        e_x=e_x,
        attention=attention,
        a_h=a_h,
        turn_direction=np.array([1.0, 0.0]),
        turn_angles=np.array([a_h, 0.0]),
    )
    hand = gripper(scene, q) + 0.4 * np.array(hand_offset)
    for k in range(3):
        t = 0.01 * k
        command = controller.step(
            observation(
                t,
                q,
                hand,
                2.0 * np.array(hand_velocity),
                face=face._replace(t=t)
                if hasattr(face, "_replace")
                else FaceState(
                    t=t,
                    valid=valid,
                    e_x=e_x,
                    attention=attention,
                    a_h=a_h,
                    turn_direction=np.array([1.0, 0.0]),
                    turn_angles=np.array([a_h, 0.0]),
                ),
            )
        )
        assert np.all(np.isfinite(command.dq))
        lo, hi = controller.qp.lower[:8], controller.qp.upper[:8]
        assert np.all(command.dq >= lo - 1e-8) and np.all(command.dq <= hi + 1e-8)
        velocity = tiago_limits().velocity
        scale = 1.0 if command.elastic else command.velocity_scale
        assert np.all(np.abs(command.qdot) <= scale * velocity + 1e-6)
        q = command.q_target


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
        data.qpos[:] = q
        mujoco.mj_kinematics(scene, data)
        _, distance, _, _ = one_part_pairs(scene, data, geoms, other, other, 0.045)
        closest = min(closest, float(distance.min()))
    assert closest >= 0.05
    assert "left_hand" in controller.separation_limit.bodies.names


def test_malformed_other_parts_are_refused_and_nothing_is_lost(scene, ready):
    from qp_psdapf.human.bodies import HumanBodies

    controller = PsdapfController(scene)
    controller.reset(ready)
    controller.step(observation(0.0, ready, GOAL + np.array([0.4, 0.0, 0.0])))
    bad = HumanBodies.hand(GOAL)._replace(radius=np.array([np.nan]))
    with pytest.raises(ObservationError, match="others"):
        controller.step(observation(0.01, ready, GOAL)._replace(others=bad))
    with pytest.raises(ObservationError, match="others"):
        controller.step(observation(0.01, ready, GOAL)._replace(others="hand"))
    # The refused ticks changed nothing: the next one at 0.01 s is accepted.
    assert (
        controller.step(observation(0.01, ready, GOAL + np.array([0.4, 0.0, 0.0]))).fallback is None
    )
