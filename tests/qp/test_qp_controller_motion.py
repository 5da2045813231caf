"""PsdapfController: forces as costs, plain IK when nothing is near, the scaled limits."""

from __future__ import annotations

import math

import mink
import mujoco
import numpy as np
import pytest
from _qp_helpers import GOAL, gripper, observation, run
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qp_psdapf.human import Expression, FaceState
from qp_psdapf.qp import ControllerConfig, PsdapfController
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
