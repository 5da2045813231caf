"""The controller's safety machinery: bound terms, the elastic cap, joint limits, faults, fuzz."""

from __future__ import annotations

import math

import mink
import mujoco
import numpy as np
import pytest
from _qp_helpers import GOAL, gripper, observation, place_hand
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_psdapf import ObservationError
from qp_psdapf.human.bodies import BodyPart, HumanBodies
from qp_psdapf.qp import (
    HumanSeparationLimit,
    Observation,
    ProtectiveSeparation,
    PsdapfController,
    TrackedPoint,
)
from qp_psdapf.robot import tiago_limits

DT = 0.01


def test_the_evasion_term_is_the_room_to_reach_the_hand_speed():
    sep = ProtectiveSeparation()
    assert sep.evasion_term(2.0, 40.0) == pytest.approx(4.0 / (2 * sep.evasion_share * 40.0))
    assert sep.evasion_term(-1.0, 40.0) == 0.0  # a receding hand needs no room
    assert sep.evasion_term(1.0, 0.0) == sep.evasion_cap  # cannot accelerate that way
    assert sep.evasion_term(50.0, 1.0) == sep.evasion_cap


def test_only_the_robot_closing_speed_enlarges_the_bound(scene, ready):
    """A row that asks for a retreat (h < 0) has coefficient 1: backing away does not
    shrink the robot's own bound; a row that limits closing (h >= 0) has 1 + xi c_r/dt."""
    limit = HumanSeparationLimit(scene)
    configuration = mink.Configuration(scene)
    x = gripper(scene, ready)
    coefficient = 1.0 + limit.gain * limit.separation.robot_speed_coefficient / DT
    seen = set()
    for offset in (0.06, 0.25):  # inside the bound, then outside it
        hand = x + np.array([0.0, 0.0, offset])
        place_hand(configuration, hand, ready)
        limit.update(HumanBodies.hand(hand))
        count = limit.compute_rows(configuration, DT)
        assert count
        data = configuration.data
        for i, row in enumerate(limit.rows):
            jac = np.zeros((3, scene.nv))
            body = scene.geom_bodyid[row.robot_geom]
            mujoco.mj_jac(scene, data, jac, None, row.robot_point, body)
            gradient = -(row.normal @ jac)  # d(distance)/dq
            expected = 1.0 if limit.h[i] < 0.0 else coefficient
            assert np.allclose(limit.G[i], -expected * gradient, atol=1e-9)
            seen.add(limit.h[i] < 0.0)
    assert seen == {True, False}


def test_an_uncertain_body_has_a_larger_bound_and_ranks_first(scene, ready):
    configuration = mink.Configuration(scene)
    x = gripper(scene, ready)
    hand = x + np.array([0.0, 0.0, 0.2])
    place_hand(configuration, hand, ready)
    certain = BodyPart.sphere(x + np.array([0.0, 0.0, 0.12]), 0.05, name="head")  # nearer
    one_row = HumanSeparationLimit(scene, max_rows=1)
    one_row.update(HumanBodies.of([certain, BodyPart.sphere(hand, 0.045)]))
    one_row.compute_rows(configuration, DT)
    assert [r.part for r in one_row.rows] == [0]  # the nearer part takes the row
    one_row.update(HumanBodies.of([certain, BodyPart.sphere(hand, 0.045, uncertainty=0.3)]))
    one_row.compute_rows(configuration, DT)
    assert [r.part for r in one_row.rows] == [1]  # the uncertain one ranks first now
    limit = HumanSeparationLimit(scene)
    bounds = []
    for uncertainty in (0.0, 0.3):
        limit.update(HumanBodies.hand(hand, uncertainty=uncertainty))
        limit.compute_rows(configuration, DT)
        bounds.append({r.robot_geom: r.bound for r in limit.rows})
    common = set(bounds[0]) & set(bounds[1])
    assert common
    for key in common:
        assert bounds[1][key] == pytest.approx(bounds[0][key] + 0.3)
    with pytest.raises(Exception, match=">= 0"):
        BodyPart.sphere(hand, 0.045, uncertainty=-1.0)


def test_in_the_elastic_problem_the_arm_never_closes_on_a_body(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    q = ready
    inside = gripper(scene, ready) + np.array([0.0, 0.02, 0.07])  # the hand on the tool
    elastic = 0
    for k in range(25):
        command = controller.step(observation(k * DT, q, inside))
        assert command.fallback is None or k == 0
        limit = controller.separation_limit
        n = limit.n_active
        if command.elastic and n:
            elastic += 1
            closing = limit.G[:n] @ command.dq
            assert np.all(closing <= np.maximum(limit.h[:n], 0.0) + 1e-7)
        q = command.q_target
    assert elastic >= 3


@pytest.mark.parametrize(
    ("joint", "offset"),
    [(0, -0.01), (0, -0.2), (7, -0.126), (7, -0.8), (4, 0.3), (1, -0.5)],
)
def test_a_joint_out_of_its_range_comes_back_at_a_bounded_speed(scene, ready, joint, offset):
    limits = tiago_limits()
    controller = PsdapfController(scene)
    controller.reset(ready)
    q = ready.copy()
    q[joint] = (limits.lower if offset < 0 else limits.upper)[joint] + offset
    hand = gripper(scene, q) + np.array([0.0, 0.0, 0.08])  # and a hand on the gripper
    speeds = limits.velocity
    moved = 0.0
    for k in range(20):
        command = controller.step(observation(k * DT, q, hand))
        assert command.fallback is None, command.fallback
        assert np.all(np.abs(command.qdot) <= speeds + 1e-9)
        moved += command.dq[joint] * np.sign(-offset)
        q = command.q_target
    assert moved > 0.0  # towards its range


def test_a_phantom_on_the_gripper_does_not_move_the_arm(scene, ready):
    def run(phantom: bool) -> np.ndarray:
        controller = PsdapfController(scene)
        controller.reset(ready)
        q = ready
        hand = gripper(scene, ready) + np.array([0.35, 0.1, 0.0])
        path = []
        for k in range(60):
            t = k * DT
            capture = math.floor(t * 30.0) / 30.0
            measured = hand.copy()
            if phantom and capture == 10 / 30:
                measured = gripper(scene, ready)  # one frame puts the hand on the gripper
            # The elbow given, as the simulator gives it: an elbow never seen puts the
            # forearm anywhere about the hand, and the arm would sit on its rows.
            elbow = TrackedPoint(capture, hand + np.array([0.25, 0.0, 0.0]))
            obs = Observation(
                t=t, q=q, goal=gripper(scene, ready), hand=TrackedPoint(capture, measured),
                elbow=elbow,
            )  # fmt: skip
            command = controller.step(obs)
            q = command.q_target
            path.append(gripper(scene, q))
        return np.array(path)

    clean, haunted = run(False), run(True)
    assert np.abs(haunted - clean).max() < 0.005


def test_a_lost_hand_moving_at_the_arm_makes_it_leave(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    start = x0 + np.array([0.4, 0.0, 0.0])
    q = ready
    last_capture = 0.0
    for k in range(60):
        t = k * DT
        if t < 0.2:  # seen coming at 0.5 m/s for 0.2 s, then lost
            last_capture = math.floor(t * 30.0) / 30.0
        hand = start + np.array([-0.5 * last_capture, 0.0, 0.0])
        command = controller.step(
            Observation(t=t, q=q, goal=x0, hand=TrackedPoint(last_capture, hand))
        )
        assert np.all(np.abs(command.qdot) <= tiago_limits().velocity + 1e-9)
        q = command.q_target
    assert command.hand_state == "lost"
    last_seen = start + np.array([-0.5 * last_capture, 0.0, 0.0])
    assert np.linalg.norm(gripper(scene, q) - last_seen) > np.linalg.norm(x0 - last_seen) + 0.05


def test_a_late_perception_lengthens_the_reaction_time(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = gripper(scene, ready) + np.array([0.4, 0.0, 0.0])
    for k in range(40):
        t = k * DT
        capture = math.floor((t - 0.1) * 30.0) / 30.0  # 100 ms latency
        controller.step(Observation(t=t, q=ready, goal=GOAL, hand=TrackedPoint(capture, hand)))
    nominal = controller.config.tracker.nominal_age
    late = controller.separation_limit.bodies.extra_delay
    assert late == pytest.approx(0.1 + 1 / 30 - nominal, abs=0.01)
    rows = controller.separation_limit
    rows.compute_rows(controller.configuration, DT)
    on_time = PsdapfController(scene)
    on_time.reset(ready)
    on_time.separation_limit.update(
        rows.bodies._replace(extra_delay=0.0), rows=controller.config.max_separation_rows
    )
    on_time.configuration.update(ready)
    on_time.separation_limit.compute_rows(on_time.configuration, DT)
    # The same person seen late: every row's protective distance is larger.
    assert rows.n_active and rows.n_active == on_time.separation_limit.n_active
    assert np.all(rows.bound[: rows.n_active] > on_time.separation_limit.bound[: rows.n_active])


finite = st.floats(-3.0, 3.0, allow_nan=False)
anything = st.one_of(finite, st.just(math.nan), st.just(math.inf), st.just(-math.inf))


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    data=st.lists(
        st.tuples(
            st.lists(st.floats(-0.6, 0.6, allow_nan=False), min_size=8, max_size=8),
            st.tuples(anything, anything, anything),
            st.floats(-0.05, 0.05),  # time step (negative: time going backwards)
            st.booleans(),  # a face frame or none
        ),
        min_size=3,
        max_size=12,
    )
)
def test_fuzzed_ticks_raise_only_observation_errors_and_respect_the_speed_limits(
    scene, ready, data
):
    controller = PsdapfController(scene)
    controller.reset(ready)
    speeds = tiago_limits().velocity
    t = 0.0
    from qp_psdapf.human import FaceState

    for offsets, hand, step, face in data:
        t += step
        q = ready + np.array(offsets)  # joints within and out of their range
        obs = Observation(
            t=t,
            q=q,
            goal=GOAL,
            hand=TrackedPoint(t - 0.03, np.array(hand, dtype=float)),
            face=FaceState(t=t) if face else None,
        )
        try:
            command = controller.step(obs)
        except ObservationError:
            continue
        assert np.all(np.isfinite(command.dq)) and np.all(np.isfinite(command.q_target))
        assert np.all(np.abs(command.qdot) <= speeds + 1e-9)
