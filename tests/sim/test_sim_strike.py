"""The strike scenario and the perception faults of the runner."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from qp_psdapf import ConfigError
from qp_psdapf.human.tracking import TrackerConfig
from qp_psdapf.safety.meter import SeparationMeter
from qp_psdapf.sim.config import RANDOM_FAULTS, SimConfig, random_faults
from qp_psdapf.sim.perception import Perception
from qp_psdapf.sim.scenarios import (
    RANDOM_STRIKE_SPEEDS,
    ScenarioOptions,
    build_scenario,
    random_strike_options,
    scenario_model,
)
from qp_psdapf.sim.strike import (
    FOLLOW_THROUGH,
    JITTER_AIM,
    JITTER_ANGLE,
    STRIKE_AIMS,
    STRIKE_DIRECTIONS,
    plan_strike,
    strike_person,
)


@pytest.fixture(scope="module")
def model():
    return scenario_model()


def _initial_separation(model, spec) -> float:
    from qp_psdapf.core.rotations import x_axis_quaternion as _x_axis_to

    sample = spec.person.sample(0.0)
    data = mujoco.MjData(model)
    data.qpos[:8] = spec.q0
    hand = model.body_mocapid[model.body("human_hand").id]
    data.mocap_pos[hand] = sample.hand
    data.mocap_quat[hand] = _x_axis_to(sample.elbow - sample.hand)
    data.mocap_pos[model.body_mocapid[model.body("human_head").id]] = sample.head
    mujoco.mj_forward(model, data)
    contacts = [data.contact[i] for i in range(data.ncon)]
    table = [c for c in contacts if "table" in model.geom(int(c.geom[1])).name]
    assert not table, "the arm starts in the table"
    return SeparationMeter(model)(data.qpos, data.mocap_pos, data.mocap_quat)


@pytest.mark.parametrize("direction", STRIKE_DIRECTIONS)
@pytest.mark.parametrize("aim", STRIKE_AIMS)
def test_every_strike_starts_clear_and_goes_through_its_aim_at_speed(model, direction, aim):
    spec = build_scenario("strike", 0, ScenarioOptions(direction=direction, aim=aim))
    strike = spec.meta["strike"]
    assert _initial_separation(model, spec) > 0.085  # clear of the floor (7.5 cm)
    # The hand passes through the aim point, near its peak speed, and keeps going.
    end_time = spec.duration - 1.5
    t = np.arange(strike["start"], end_time, 0.005)
    hands = np.array([spec.person.sample(x).hand for x in t])
    speeds = np.array([np.linalg.norm(spec.person.sample(x).hand_velocity) for x in t])
    aim_point = np.array(strike["aim_point"])
    closest = int(np.argmin(np.linalg.norm(hands - aim_point, axis=1)))
    assert np.linalg.norm(hands[closest] - aim_point) < 0.01
    assert speeds[closest] > 0.6 * speeds.max()
    assert speeds.max() == pytest.approx(1.0, rel=0.02)
    end = spec.person.sample(spec.duration).hand
    if direction != "above":  # a strike from above stops on the table
        assert np.linalg.norm(end - aim_point) == pytest.approx(FOLLOW_THROUGH, abs=1e-6)
    # The forearm trails the hand, towards the person.
    sample = spec.person.sample(strike["start"])
    assert np.linalg.norm(sample.elbow - sample.hand) == pytest.approx(0.26, abs=1e-6)
    assert spec.hazard_start == pytest.approx(strike["start"])


def test_seeds_jitter_the_strike_within_bounds():
    canonical = build_scenario("strike", 0, ScenarioOptions(direction="left"))
    aim = np.array(canonical.meta["strike"]["aim_point"])
    others = [build_scenario("strike", s, ScenarioOptions(direction="left")) for s in (1, 2, 3)]
    points = [np.array(o.meta["strike"]["aim_point"]) for o in others]
    assert all(np.linalg.norm(p - aim) <= JITTER_AIM + 1e-9 for p in points)
    assert any(np.linalg.norm(p - aim) > 1e-3 for p in points)
    again = build_scenario("strike", 2, ScenarioOptions(direction="left"))
    assert again.meta == others[1].meta  # deterministic per seed


def _tilts(tilt_deg: float | None) -> list[float]:
    """The angles [deg] between seeds 1-40's ``left`` strike lines and the canonical one."""
    out = []
    for seed in range(1, 41):
        options = ScenarioOptions(direction="left", strike_tilt=tilt_deg)
        tilt = JITTER_ANGLE if tilt_deg is None else math.radians(tilt_deg)
        plan = plan_strike(
            "left", "gripper", 1.0, None, np.random.default_rng([seed, 5]), 0.0, tilt
        )
        u = np.subtract(plan.target, plan.origin)
        cos = float(-u[1] / np.linalg.norm(u))
        out.append(math.degrees(math.acos(min(1.0, cos))))
        # The scenario draws the same line: its hand starts on it, behind the aim point.
        spec = build_scenario("strike", seed, options)
        along = np.subtract(spec.meta["strike"]["aim_point"], spec.person.sample(0.0).hand)
        assert along @ u / (np.linalg.norm(along) * np.linalg.norm(u)) == pytest.approx(1.0)
    return out


def test_a_strike_is_tilted_by_at_most_its_tilt_and_a_wider_one_reaches_between():
    default, wide = _tilts(None), _tilts(30.0)
    assert max(default) <= 10.0 + 1e-9
    assert max(wide) <= 30.0 + 1e-9 and max(wide) > 15.0
    assert _tilts(0.0) == pytest.approx([0.0] * 40, abs=1e-6)
    # The default tilt is the old jitter's: the same strike as before for every seed.
    assert _tilts(10.0) == pytest.approx(default)


def test_no_strike_at_up_to_2_m_s_accelerates_beyond_the_trackers_largest_hand_acceleration():
    # The tracker's room for a hand that speeds up unseen is sized by a_h,max: a strike
    # of the scenario that accelerates harder leaves it. Measured on the scripted hand.
    a_max = TrackerConfig().max_acceleration
    peak = 0.0
    for direction in STRIKE_DIRECTIONS:
        for aim in STRIKE_AIMS:
            for seed in range(40):
                jitter = None if seed == 0 else np.random.default_rng(seed)
                strike = plan_strike(direction, aim, 2.0, jitter=jitter, tilt=math.radians(45))
                person = strike_person(strike, strike.end + 0.1)
                t = np.linspace(strike.start, strike.end, 201)
                dt = t[1] - t[0]
                v = np.array([person.sample(x).hand_velocity for x in t])
                peak = max(peak, float(np.max(np.linalg.norm(np.diff(v, axis=0), axis=1))) / dt)
    assert 15.0 < peak <= a_max


@pytest.mark.parametrize("tilt", [-1.0, 91.0, math.nan, math.inf])
def test_a_tilt_outside_0_to_90_degrees_is_refused(tilt):
    with pytest.raises(ConfigError, match="strike_tilt"):
        ScenarioOptions(strike_tilt=tilt)


def test_strike_options_are_checked():
    with pytest.raises(ConfigError, match="direction"):
        ScenarioOptions(direction="sideways")
    with pytest.raises(ConfigError, match="aim"):
        ScenarioOptions(aim="elbow")
    with pytest.raises(ConfigError, match="hand-speed"):
        ScenarioOptions(hand_speed=100.0)
    with pytest.raises(ConfigError, match="hand-speed"):
        ScenarioOptions(hand_speed=-1.0)
    with pytest.raises(ConfigError):
        plan_strike("person", "gripper", 0.0)


def test_random_strikes_cover_the_directions_and_speeds():
    drawn = [random_strike_options(seed) for seed in range(200)]
    assert {o.direction for o in drawn} == set(STRIKE_DIRECTIONS)
    speeds = [o.hand_speed for o in drawn]
    assert min(speeds) >= RANDOM_STRIKE_SPEEDS[0] and max(speeds) <= RANDOM_STRIKE_SPEEDS[1]
    assert random_strike_options(7) == random_strike_options(7)
    faults = [random_faults(seed, SimConfig()) for seed in range(100)]
    assert sum(f == SimConfig() for f in faults) > 5  # some episodes have none
    assert any(f.dropout > 0 for f in faults) and any(f.outlier_rate > 0 for f in faults)
    for f in faults:
        if f.latency != SimConfig().latency:
            assert RANDOM_FAULTS["latency"][0] <= f.latency <= RANDOM_FAULTS["latency"][1]
    # A fault set on the command line is kept.
    fixed = SimConfig(dropout=0.3)
    assert all(random_faults(seed, fixed).dropout == 0.3 for seed in range(20))


def _perceive(config, seconds=1.0, gripper=None, dropout_start=0.0):
    spec = build_scenario("strike", 0, ScenarioOptions(direction="person", hand_speed=1.0))
    perception = Perception(
        spec.person,
        config,
        np.random.default_rng(0),
        np.random.default_rng(1),
        dropout_start=dropout_start,
    )
    out = []
    for k in range(round(seconds / config.control_dt)):
        t = k * config.control_dt
        capture, positions, _ = perception.observe(t, gripper)
        out.append((t, capture, positions["hand"].copy(), spec.person.sample(capture).hand))
    return out, perception


def test_a_dropout_delivers_nothing_new_for_its_length():
    config = SimConfig(dropout=0.3, dropout_start=0.4)
    frames, _ = _perceive(config)
    during = [capture for t, capture, _, _ in frames if 0.45 <= t < 0.7]
    assert max(during) < 0.4  # the last frame captured before the dropout
    after = [capture for t, capture, _, _ in frames if t >= 0.8]
    assert min(after) >= 0.7 - 1e-9


def test_latency_noise_and_outliers():
    frames, _ = _perceive(SimConfig(latency=0.1, position_noise=0.0))
    ages = [t - capture for t, capture, _, _ in frames[20:]]
    assert min(ages) >= 0.1 - 1e-9 and max(ages) <= 0.1 + 1 / 30 + 1e-9
    frames, _ = _perceive(SimConfig(position_noise=0.01))
    errors = np.array([m - truth for _, _, m, truth in frames])
    assert errors.std() == pytest.approx(0.01, rel=0.3)
    gripper = np.array([0.62, -0.05, 0.95])
    frames, perception = _perceive(SimConfig(outlier_rate=0.2, position_noise=0.0), 3.0, gripper)
    assert perception.outliers > 0
    captures = {}
    for _, capture, m, truth in frames:
        captures[capture] = (m, truth)
    wrong = [m for m, truth in captures.values() if np.linalg.norm(m - truth) > 1e-9]
    assert len(wrong) / len(captures) == pytest.approx(0.2, abs=0.1)
    on_gripper = [m for m in wrong if np.linalg.norm(m - gripper) < 0.05]
    assert 0.2 < len(on_gripper) / len(wrong) < 0.8  # about half on the gripper


@pytest.mark.parametrize(
    "changes",
    [
        {"dropout": -1.0},
        {"latency": math.nan},
        {"position_noise": -0.1},
        {"outlier_rate": 1.5},
        {"dropout_start": -2.0},
        {"control_dt": 0.0},
    ],
)
def test_bad_faults_are_refused(changes):
    with pytest.raises(ConfigError):
        SimConfig(**changes)


def test_two_hands_at_once_are_both_kept_from():
    """A second hand strikes the gripper from the right while the first comes from the
    left, at 1 m/s: the QP keeps d_min from both; the same QP blind to the second hand
    (``Observation.others`` dropped) is hit by it, and so is stock mink."""
    from qp_psdapf.sim.methods import QpMethod, make_method
    from qp_psdapf.sim.runner import run_episode
    from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model

    model = scenario_model()
    options = ScenarioOptions(direction="left", hand_speed=1.0, second_hand="right")
    log = run_episode(model, build_scenario("strike", 0, options), QpMethod(model, "qp_psdapf"))
    assert log.meta["hands"] == 2
    assert log.separation.min() >= 0.05

    class Blind(QpMethod):
        def step(self, observation):
            return super().step(observation._replace(others=None))

    blind = run_episode(model, build_scenario("strike", 0, options), Blind(model, "qp_psdapf"))
    assert blind.separation.min() < 0.05
    stock = run_episode(model, build_scenario("strike", 0, options), make_method(model, "mink_ca"))
    assert stock.separation.min() < 0.05
    # The oracle judges the two-handed episode against both hands: the blind QP's
    # contact was avoidable (the QP that saw both hands kept d_min).
    import dataclasses

    from qp_psdapf.safety import EvasionOracle

    assert np.isfinite(blind.second_hand).all() and np.isfinite(blind.second_hand_measured).all()
    oracle = EvasionOracle(model)
    verdict = oracle.evaluate(blind)
    assert verdict.avoidable is True
    # Its escapes were replayed against the second hand too: without it they keep more.
    one_handed = dataclasses.replace(
        blind,
        second_hand=np.full_like(blind.second_hand, np.nan),
        second_hand_measured=np.full_like(blind.second_hand, np.nan),
        meta={**blind.meta, "hands": 1},
    )
    alone = oracle.evaluate(one_handed)
    with_both = {(t.escape, t.fire_time): t.min_separation for t in verdict.trials}
    without = {(t.escape, t.fire_time): t.min_separation for t in alone.trials}
    shared = with_both.keys() & without.keys()
    assert shared and any(without[key] > with_both[key] + 1e-6 for key in shared)
    # An old log of a two-handed episode (no second hand in it) cannot be judged.
    old = dataclasses.replace(one_handed, meta=blind.meta)
    assert oracle.evaluate(old).avoidable is None


@pytest.mark.parametrize(
    ("first", "second", "speed"), [("right", "behind_above", 1.0), ("left", "behind_above", 2.0)]
)
def test_giving_way_to_one_hand_does_not_drive_the_arm_into_the_other(first, second, speed):
    """Two strikes the oracle judged avoidable (seed 0): the arm escaping the first hand
    ran into the second, whose rows the first hand's had crowded out (8 rows) and whose
    path was not drawn. Both hands are now guarded alike, and d_min holds."""
    from qp_psdapf.sim.methods import QpMethod
    from qp_psdapf.sim.runner import run_episode
    from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model

    model = scenario_model()
    options = ScenarioOptions(direction=first, hand_speed=speed, second_hand=second)
    log = run_episode(model, build_scenario("strike", 0, options), QpMethod(model, "qp_psdapf"))
    assert log.separation.min() >= 0.05


def test_a_hand_starting_from_rest_beside_the_arm_gets_its_path_in_time():
    """The two strikes that set ``path_min_speed``. A second hand 10 cm from the parked
    arm starts from rest and chases along it at 1.5 m/s (seed 1); while it speeds up the
    tracker has it at half its speed or less. With paths drawn from 0.25 m/s it came to
    4.8 cm, where an escape would have kept 5.1 cm (the oracle). From 0.15 m/s (the
    default) a path is drawn at 0.94 s, when the hand has barely begun to move and the
    tracked 0.15 m/s is mostly noise, and the arm steps aside in time. A floor deeper in
    the tracker's noise (0.1 m/s) draws paths from a hand resting under the gripper, and
    the arm jumping out of them meets it when it rises at 1 m/s."""
    import dataclasses

    from qp_psdapf.qp import ControllerConfig
    from qp_psdapf.sim.methods import QpMethod
    from qp_psdapf.sim.runner import run_episode
    from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model

    model = scenario_model()
    chase = ScenarioOptions(direction="person", hand_speed=1.5, second_hand="chase")
    rising = ScenarioOptions(direction="below", hand_speed=1.0)

    def closest(options: ScenarioOptions, config: ControllerConfig) -> float:
        spec = build_scenario("strike", 1, options)
        return float(run_episode(model, spec, QpMethod(model, config=config)).separation.min())

    default = ControllerConfig()
    assert closest(chase, default) >= 0.05
    assert closest(chase, dataclasses.replace(default, path_min_speed=0.25)) < 0.05
    assert closest(rising, default) >= 0.05
    assert closest(rising, dataclasses.replace(default, path_min_speed=0.1)) < 0.05


def test_a_second_hand_is_tracked_through_a_dropout_and_kept_in_its_room():
    """The second hand reaches the controller tracked as the first is: through a 0.3 s
    dropout during its 2 m/s strike its part's room grows (the reachable set), so the
    true hand stays within the part's radius and uncertainty at every tick (0.9 cm
    inside at worst); the measurement held and moved on by its last velocity, as before,
    left it 0.46 m outside."""
    options = ScenarioOptions(direction="left", hand_speed=2.0, second_hand="right")
    spec = build_scenario("strike", 0, options)
    config = SimConfig(dropout=0.3)
    perception = Perception(
        spec.person, config, np.random.default_rng(0), np.random.default_rng(1),
        dropout_start=spec.hazard_start + 0.05,
    )  # fmt: skip
    grew = 0.0
    for k in range(round(spec.duration / config.control_dt)):
        t = k * config.control_dt
        perception.observe(t)
        others = perception.others(t)
        if others is None:
            continue
        truth = spec.person.sample(t).second_hand
        (part,) = others.parts
        outside = np.linalg.norm(truth - part.start) - part.radius - part.uncertainty
        assert outside <= 0.0, (t, outside)
        grew = max(grew, part.uncertainty)
    assert grew > 0.3  # the reachable set of a lost track, not the held measurement


def test_an_unknown_second_hand_direction_is_refused():
    from qp_psdapf.sim.scenarios import ScenarioOptions

    with pytest.raises(ConfigError, match="second-hand"):
        ScenarioOptions(second_hand="sideways")
