"""The arm's carry-on: a robot point measured closing faster than commanded is kept farther."""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import pytest
from _qp_helpers import GOAL, gripper, observation, place_hand

from qp_psdapf import ObservationError
from qp_psdapf.human.bodies import BodyPart, HumanBodies
from qp_psdapf.qp import PsdapfController
from qp_psdapf.qp.limits import HumanSeparationLimit

DT = 0.01
#: Where the hand is and how it moves: coming at the gripper at 0.5 m/s, so every
#: bound stands above the floor and a change in it shows whole.
OFFSET, COMING = np.array([0.25, 0.0, 0.0]), np.array([-0.5, 0.0, 0.0])


def _rows(limit, configuration):
    """``{row name: (distance, bound, h)}`` of the limit's rows at ``configuration``."""
    k = limit.compute_rows(configuration, DT)
    distances = [row.distance for row in limit.rows]
    return {
        name: (d, b, h)
        for name, d, b, h in zip(
            limit.row_names, distances, limit.bound[:k], limit.h[:k], strict=True
        )
    }


def _towards_hand(scene, configuration, speed):
    """Joint velocities moving the gripper at the hand (+x) at ``speed`` [m/s]."""
    jac = np.zeros((3, scene.nv))
    mujoco.mj_jacSite(scene, configuration.data, jac, None, scene.site("gripper").id)
    return np.linalg.lstsq(jac, np.array([speed, 0.0, 0.0]), rcond=None)[0]


@pytest.fixture
def setting(scene, ready):
    configuration = mink.Configuration(scene)
    place_hand(configuration, np.array([0.0, 0.0, -100.0]), ready)
    limit = HumanSeparationLimit(scene)
    limit.update(HumanBodies.of([BodyPart.sphere(gripper(scene, ready) + OFFSET, 0.045, COMING)]))
    return configuration, limit


def test_the_bound_grows_by_the_robots_share_of_the_speed_past_the_command(scene, ready, setting):
    configuration, limit = setting
    still = _rows(limit, configuration)
    assert still
    qdot = _towards_hand(scene, configuration, 0.8)
    # The rows' own distances, a hair along qdot: each witness point's approach speed.
    eps = 1e-6
    moved = mink.Configuration(scene)
    place_hand(moved, np.array([0.0, 0.0, -100.0]), ready + eps * qdot)
    approach = {name: (r[0] - d) / eps for name, r, d in _moved(limit, moved, still)}
    limit_coefficient = limit.separation.robot_speed_coefficient
    for commanded_share in (0.0, 0.5):
        limit.set_robot_motion(qdot, commanded_share * qdot)
        carried = _rows(limit, configuration)
        assert carried.keys() == still.keys()
        grew = 0
        for name, (_, bound, h) in carried.items():
            closing = approach[name]
            carry = closing - max(commanded_share * closing, 0.0)
            expected = still[name][1] + limit_coefficient * max(carry, 0.0)
            assert bound == pytest.approx(expected, abs=1e-6), name
            assert h <= still[name][2] + 1e-12, name
            grew += carry > 0.05
        assert grew >= 1  # the gripper's rows at least


def _moved(limit, moved, still):
    """``(name, row at rest, distance when moved)`` for the rows at rest."""
    limit.set_robot_motion(None, np.zeros(limit.robot_velocity.shape[1]))
    after = _rows(limit, moved)
    return [(name, row, after[name][0]) for name, row in still.items() if name in after]


@pytest.mark.parametrize("case", ["as_commanded", "leaving", "not_measured", "slower"])
def test_no_carry_on_when_the_arm_closes_no_faster_than_commanded(scene, ready, setting, case):
    configuration, limit = setting
    still = _rows(limit, configuration)
    qdot = _towards_hand(scene, configuration, 0.8)
    measured, commanded = {
        "as_commanded": (qdot, qdot),
        "leaving": (-qdot, np.zeros(scene.nv)),
        "not_measured": (None, qdot),
        "slower": (0.5 * qdot, qdot),
    }[case]
    limit.set_robot_motion(measured, commanded)
    rows = _rows(limit, configuration)
    assert rows.keys() == still.keys()
    for name, row in rows.items():
        assert row == pytest.approx(still[name], abs=1e-12), name


def test_the_controller_takes_the_measured_joint_velocity_into_its_rows(scene, ready):
    x0 = gripper(scene, ready)
    hand = x0 + OFFSET
    bounds = {}
    for label in ("none", "still", "towards"):
        controller = PsdapfController(scene)
        controller.reset(ready)
        obs = observation(0.0, ready, hand, COMING, goal=x0)
        if label != "none":
            configuration = mink.Configuration(scene)
            place_hand(configuration, np.array([0.0, 0.0, -100.0]), ready)
            speed = 0.0 if label == "still" else 0.8
            obs = obs._replace(qdot=_towards_hand(scene, configuration, speed))
        controller.step(obs)
        limit = controller.separation_limit
        bounds[label] = limit.bound[: limit.n_active].max()
    # The first tick's command is standing still: a still arm carries nothing on;
    # one measured closing at 0.8 m/s adds (T_r + T_s/2) 0.8 m/s = 10 cm, over the floor.
    assert bounds["still"] == pytest.approx(bounds["none"])
    assert bounds["towards"] > bounds["none"] + 0.03


def test_malformed_joint_velocities_are_refused_and_nothing_is_lost(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = GOAL + np.array([0.4, 0.0, 0.0])
    for bad, match in ((np.zeros(5), "values"), (np.full(8, np.nan), "qdot"), ("fast", "qdot")):
        with pytest.raises(ObservationError, match=match):
            controller.step(observation(0.0, ready, hand)._replace(qdot=bad))
    # The refused ticks changed nothing: the next one at 0 s is accepted.
    command = controller.step(observation(0.0, ready, hand)._replace(qdot=np.zeros(8)))
    assert command.fallback is None


def test_without_measured_velocities_the_joints_change_since_the_last_tick_stands_for_them(
    scene, ready
):
    x0 = gripper(scene, ready)
    hand = x0 + OFFSET
    configuration = mink.Configuration(scene)
    place_hand(configuration, np.array([0.0, 0.0, -100.0]), ready)
    towards = _towards_hand(scene, configuration, 0.8)
    bounds = {}
    for moved, t in ((False, DT), (True, DT), (False, 0.2), (True, 0.2)):
        controller = PsdapfController(scene)
        controller.reset(ready)
        first = controller.step(observation(0.0, ready, hand, COMING, goal=x0))
        # The arm moved 0.8 m/s at the hand in the tick, whatever it was commanded.
        q = ready + first.dq + (towards * t if moved else 0.0)
        controller.step(observation(t, q, hand, COMING, goal=x0))
        limit = controller.separation_limit
        bounds[moved, t] = limit.bound[: limit.n_active].max()
    assert bounds[True, DT] > bounds[False, DT] + 0.03
    # After a gap of 0.2 s (longer than MAX_RATE_GAP) the arm is taken as commanded.
    assert bounds[True, 0.2] == pytest.approx(bounds[False, 0.2], abs=0.02)


@pytest.mark.parametrize("scale", [1e3, 1e300])
def test_an_absurd_joint_velocity_counts_as_the_fastest_arm_and_the_solver_takes_the_rows(
    scene, ready, scale
):
    # A reading no arm gives (a sensor fault) is not believed: its carry-on is capped at
    # FASTEST_BODY_SPEED, so the rows' numbers stay in a range the solvers take.
    x0 = gripper(scene, ready)
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = x0 + OFFSET
    obs = observation(0.0, ready, hand, COMING, goal=x0)._replace(qdot=np.full(8, scale))
    command = controller.step(obs)
    assert command.fallback is None, command.fallback
    assert np.all(np.isfinite(command.dq))
    limit = controller.separation_limit
    assert limit.bound[: limit.n_active].max() <= 0.075 + 10.0 * 0.125 + 0.2
