"""The evasion oracle on hand-made cases whose answer is known, its escapes and the meter."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.qp import Observation
from qp_psdapf.robot.arm_limits import ArmLimits
from qp_psdapf.safety.escapes import escape_library, time_optimal_references
from qp_psdapf.safety.meter import SeparationMeter
from qp_psdapf.safety.oracle import EvasionOracle
from qp_psdapf.sim.methods import Method, MethodOutput
from qp_psdapf.sim.person import ScriptedPerson
from qp_psdapf.sim.runner import EpisodeSpec, SimConfig, run_episode
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model
from qp_psdapf.sim.strike import PARK_POSITION


class HoldStill(Method):
    """A controller that never moves: whatever comes at it, it does nothing."""

    name = "hold_still"

    def reset(self, q0):
        self.q0 = np.array(q0, dtype=float)

    def step(self, observation: Observation) -> MethodOutput:
        return MethodOutput(
            q_target=np.asarray(observation.q, dtype=float).copy(),
            predicted_hand=None,
            speed=0.0,
            velocity_scale=1.0,
            step_size=math.nan,
            slack=0.0,
            elastic=False,
            active=0,
            fallback=False,
            face=None,
            tick_us=0.0,
        )


@pytest.fixture(scope="module")
def model():
    return scenario_model()


@pytest.fixture(scope="module")
def oracle(model):
    return EvasionOracle(model)


def test_a_slow_hand_from_the_front_through_a_still_arm_was_avoidable(model, oracle):
    spec = build_scenario("strike", 0, ScenarioOptions(direction="person", hand_speed=0.5))
    log = run_episode(model, spec, HoldStill())
    assert log.separation.min() < 0.05  # the still arm is hit
    verdict = oracle.evaluate(log)
    assert verdict.avoidable is True and verdict.label == "true"
    assert verdict.escape is not None and verdict.fire_time is not None
    # The first sign of the approach comes after the hand starts moving, from what the
    # robot perceived, never before.
    assert verdict.fire_time >= spec.hazard_start
    best = verdict.trials[0]
    assert best.min_separation >= 0.05 and best.escape == verdict.escape


def test_a_hand_already_inside_was_unavoidable(model, oracle):
    base = build_scenario("strike", 0, ScenarioOptions(direction="person"))
    inside = np.array(PARK_POSITION) + np.array([0.03, 0.0, 0.0])  # on the gripper
    person = ScriptedPerson(hand=tuple(inside), elbow_offset=(0.26, 0.0, 0.0), duration=1.5)
    spec = EpisodeSpec(
        scenario="inside",
        seed=0,
        person=person,
        face=base.face,
        goals=base.goals,
        duration=1.5,
        q0=base.q0,
    )
    log = run_episode(model, spec, HoldStill())
    assert log.separation[0] < 0.05
    verdict = oracle.evaluate(log)
    assert verdict.avoidable is False
    assert "from the start" in verdict.reason


def test_the_floor_held_needs_no_verdict(model, oracle):
    spec = build_scenario("strike", 0, ScenarioOptions(direction="person", hand_speed=0.5))
    log = run_episode(model, spec, HoldStill())
    log.separation = np.maximum(log.separation, 0.2)
    verdict = oracle.evaluate(log)
    assert verdict.avoidable is None and verdict.label == ""


def test_a_phantom_is_no_sign_of_an_approach(model, oracle):
    spec = build_scenario("strike", 0, ScenarioOptions(direction="person", hand_speed=0.5))
    log = run_episode(model, spec, HoldStill(), SimConfig(position_noise=0.0))
    quiet = oracle.threats(log)
    k = 30  # before the strike: the hand rests 40 cm away
    assert not quiet[: round(spec.hazard_start / 0.01)].any()
    gripper = log.ee[k]
    for j in range(k, k + 4):  # one camera frame of a hand on the gripper
        log.hand_measured[j] = gripper
    log.hand_measured_t[k : k + 4] = log.hand_measured_t[k] + 1e-3
    assert not oracle.threats(log)[k : k + 4].any()


def test_escapes_stay_within_the_joint_limits(model):
    limits = ArmLimits.from_model(model)
    dt = 0.01
    rng = np.random.default_rng(0)
    for _ in range(5):
        span = limits.upper - limits.lower
        start = rng.uniform(limits.lower + 0.2 * span, limits.upper - 0.2 * span)
        velocity = rng.uniform(-0.5 * limits.velocity, 0.5 * limits.velocity)
        target = rng.uniform(limits.lower + 0.2 * span, limits.upper - 0.2 * span)
        path = time_optimal_references(limits, start, velocity, target, dt, 300)
        full = np.vstack([start, path])
        v = np.diff(full, axis=0) / dt
        assert np.all(np.abs(v) <= limits.velocity * (1 + 1e-9) + 1e-12)
        a = np.abs(np.diff(np.vstack([velocity, v]), axis=0) / dt)
        at = path == target
        first = at & ~np.vstack([np.zeros((1, 8), dtype=bool), at[:-1]])  # arrival tick
        arriving = first | np.vstack([np.zeros((1, 8), dtype=bool), first[:-1]])
        bound = np.broadcast_to(limits.acceleration, a.shape)
        assert np.all(a[~arriving] <= bound[~arriving] * 1.001)
        assert np.all(a <= 1.25 * bound)
        assert np.allclose(path[-1], target)  # arrived, and at rest
        assert np.all(path >= limits.lower - 1e-12) and np.all(path <= limits.upper + 1e-12)
    # Every escape of the library, fired from the parked pose, within the limits too.
    q = np.array(build_scenario("strike", 0, ScenarioOptions()).q0)
    for escape in escape_library(model):
        path = escape.references(model, q, q, np.zeros(8), dt, 80)
        v = np.diff(np.vstack([q, path]), axis=0) / dt
        assert np.all(np.abs(v) <= limits.velocity * (1 + 1e-9) + 1e-9), escape.name
        assert np.all(path >= limits.lower - 1e-9) and np.all(path <= limits.upper + 1e-9)


def test_a_sideways_escape_moves_the_gripper_sideways(model):
    q = np.array(build_scenario("strike", 0, ScenarioOptions()).q0)
    escape = next(e for e in escape_library(model) if e.name == "cartesian:right")
    path = escape.references(model, q, q, np.zeros(8), 0.01, 100)
    data = mujoco.MjData(model)
    site = model.site(GRIPPER_SITE).id
    points = []
    for qk in (q, path[-1]):
        data.qpos[:8] = qk
        mujoco.mj_kinematics(model, data)
        points.append(data.site_xpos[site].copy())
    moved = points[1] - points[0]
    assert moved[1] < -0.25  # to the robot's right
    assert abs(moved[0]) < 0.08 and abs(moved[2]) < 0.08


def test_the_meter_reports_the_robot_closing_speed(model):
    meter = SeparationMeter(model)
    data = mujoco.MjData(model)
    q = np.array(build_scenario("strike", 0, ScenarioOptions()).q0)
    data.qpos[:8] = q
    mujoco.mj_forward(model, data)
    hand = model.body_mocapid[model.body("human_hand").id]
    gripper = data.site_xpos[model.site(GRIPPER_SITE).id].copy()
    data.mocap_pos[hand] = gripper + np.array([0.2, 0.0, 0.0])
    jac = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jac, None, model.site(GRIPPER_SITE).id)
    towards = np.linalg.pinv(jac) @ np.array([0.3, 0.0, 0.0])  # the gripper at the hand
    still = meter.closest(data.qpos, data.mocap_pos, data.mocap_quat, np.zeros(model.nv))
    closing = meter.closest(data.qpos, data.mocap_pos, data.mocap_quat, towards)
    leaving = meter.closest(data.qpos, data.mocap_pos, data.mocap_quat, -towards)
    assert still.closing_speed == 0.0
    assert closing.closing_speed > 0.2 and leaving.closing_speed < -0.2
    assert np.isclose(np.linalg.norm(closing.normal), 1.0)
    assert closing.distance == pytest.approx(meter(data.qpos, data.mocap_pos, data.mocap_quat))
