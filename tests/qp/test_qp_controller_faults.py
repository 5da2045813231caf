"""PsdapfController's faults: malformed observations, bad hands, solver failure."""

from __future__ import annotations

import numpy as np
import pytest
from _qp_helpers import GOAL, gripper, observation

from qp_psdapf import ConfigError, ObservationError
from qp_psdapf.human import FaceState
from qp_psdapf.qp import ControllerConfig, Observation, PsdapfController, TrackedPoint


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


def _failed_tick(scene, ready, monkeypatch):
    """A controller whose second tick's solver failed, a hand 12 cm above the gripper."""
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = gripper(scene, ready) + np.array([0.0, 0.0, 0.12])
    controller.step(observation(0.0, ready, hand))
    monkeypatch.setattr(controller.qp, "_solve_osqp", lambda: (None, "forced failure", 0))
    return controller, controller.step(observation(0.01, ready, hand))


def test_solver_failure_returns_a_retreat_and_counts_it(scene, ready, monkeypatch):
    controller, command = _failed_tick(scene, ready, monkeypatch)
    assert command.fallback == "solver: forced failure"
    assert controller.fallbacks == 1
    assert np.all(np.isfinite(command.dq)) and np.any(command.dq != 0.0)
    # The retreat opens every active row's gap, within the box.
    limit = controller.separation_limit
    assert np.all(limit.G[: limit.n_active] @ command.dq <= 1e-12)
    assert np.all(command.dq <= controller.qp.upper[:8] + 1e-12)
    assert np.all(command.dq >= controller.qp.lower[:8] - 1e-12)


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


def test_a_lost_hand_path_reaches_as_far_as_the_fastest_hand_along_its_heading(scene, ready):
    """While lost, the path runs from where the hand was last known, along the way it was
    going, ``max_speed`` x (horizon + time lost) long, whatever speed it was seen at."""
    controller = PsdapfController(scene)
    controller.reset(ready)
    config, tracker = controller.config, controller.config.tracker
    assert tracker is not None
    start = gripper(scene, ready) + np.array([0.9, 0.3, 0.1])
    velocity = np.array([-0.6, 0.0, 0.0])  # slower than the fastest hand, above path_min_speed
    q, t = ready, 0.0
    for k in range(30):
        t = k * config.dt
        q = controller.step(observation(t, q, start + velocity * t)).q_target
    last = Observation(t=t, q=q, goal=GOAL, hand=TrackedPoint(t, start + velocity * t))
    now = t + 0.25  # no new measurement: lost after lost_after
    command = controller.step(last._replace(t=now))
    assert command.hand_state == "lost"
    bodies = controller.separation_limit.bodies
    path = bodies.names.index("path")
    lost_for = now - t - tracker.lost_after
    reach = bodies.end[path] - bodies.start[path]
    assert np.linalg.norm(reach) == pytest.approx(
        tracker.max_speed * (config.path_horizon + lost_for), rel=1e-9
    )
    heading = reach / np.linalg.norm(reach)
    assert heading @ (velocity / np.linalg.norm(velocity)) > 0.99
    # It starts where the hand was last known (the lost track's reachable set's centre).
    assert bodies.start[path] == pytest.approx(bodies.start[bodies.names.index("hand")])


def test_a_still_hand_with_no_minimum_path_speed_draws_no_path_and_never_raises(scene, ready):
    """``path_min_speed = 0`` (allowed): a hand at rest has no way it is going, so no
    path (it once divided by its zero speed inside the tick)."""
    controller = PsdapfController(scene, ControllerConfig(path_min_speed=0.0))
    controller.reset(ready)
    hand = gripper(scene, ready) + np.array([0.4, 0.0, 0.0])
    q = ready
    for k in range(20):
        command = controller.step(observation(k * controller.config.dt, q, hand))
        assert np.all(np.isfinite(command.dq))
        q = command.q_target
    names = controller.separation_limit.bodies.names
    assert "hand" in names and "path" not in names


_MALFORMED_FACES = [
    {"e_x": float("nan")},
    {"e_x": 2},
    {"attention": -1},
    {"attention": float("nan")},
    {"a_h": float("nan")},
    {"a_h": -0.1},
    {"a_h": float("inf")},
    {"expression": 7},
    {"expression_confidence": 1.5},
    {"expression_confidence": float("nan")},
    {"turn_angles": np.array([np.nan, 0.0])},
    {"turn_angles": np.zeros(3)},
    {"turn_direction": [0.0, 1.0]},
    {"turn_rate": float("nan")},
    {"valid": "yes"},
    {"t": float("nan")},
    {"t": "now"},
    {"t": 1e9},  # after the tick: out of order
]


@pytest.mark.parametrize("fields", _MALFORMED_FACES, ids=lambda f: f"{f}")
def test_a_malformed_face_state_is_a_lost_face_not_an_exception(scene, ready, fields):
    """Unknown means dangerous: a ready face state that is malformed is read as a lost
    face (the cautious mode), and the next good one is read again; nothing sticks."""
    hand = gripper(scene, ready) + np.array([0.4, 0.0, 0.0])
    lost = PsdapfController(scene)
    lost.reset(ready)
    lost.step(observation(0.0, ready, hand))
    cautious = lost.step(observation(0.01, ready, hand, face=FaceState(t=0.01, valid=False)))
    controller = PsdapfController(scene)
    controller.reset(ready)
    controller.step(observation(0.0, ready, hand))
    t = 0.01
    face = FaceState(**{"t": t, **fields})
    for _ in range(2):  # the same object twice: read as lost both times
        command = controller.step(observation(t, ready, hand, face=face))
        assert not command.face.valid and "malformed face state" in command.face.lost_reason
        assert command.fallback is None and np.all(np.isfinite(command.dq))
        t += 0.01
    assert cautious.speed == pytest.approx(controller.psychology.speed_step.speed, abs=0.01)
    good = controller.step(observation(t, ready, hand, face=FaceState(t=t)))
    assert good.face.valid and np.isfinite(good.speed) and good.fallback is None


def test_a_well_formed_face_state_is_read_as_it_is(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = gripper(scene, ready) + np.array([0.4, 0.0, 0.0])
    face = FaceState(
        t=0.0, e_x=np.int64(1), attention=True, a_h=0.4, expression_confidence=0.7,
        turn_angles=np.array([0.4, 0.0]), turn_direction=np.array([1.0, 0.0]), turn_rate=0.2,
    )  # fmt: skip
    command = controller.step(observation(0.0, ready, hand, face=face))
    assert command.face is face


def test_observations_of_the_wrong_types_are_refused_and_nothing_is_lost(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = GOAL + np.array([0.4, 0.0, 0.0])
    controller.step(observation(0.0, ready, hand))
    good = observation(0.01, ready, hand)
    bad = [
        good._replace(hand=None),
        good._replace(hand=hand),
        good._replace(hand=TrackedPoint("soon", hand)),
        good._replace(hand=TrackedPoint(None, hand)),
        good._replace(hand=TrackedPoint(0.01, hand[:2])),
        good._replace(elbow="elbow"),
        good._replace(head=np.zeros(3)),
        good._replace(head=TrackedPoint("now", np.zeros(3))),
        good._replace(elbow=TrackedPoint(None, hand)),
        good._replace(face="happy"),
        good._replace(t="0.01"),
        tuple(good),
    ]
    for value in bad:
        with pytest.raises(ObservationError):
            controller.step(value)  # type: ignore[arg-type]
    # None of the refused ticks changed anything: the tick at 0.01 s is accepted.
    assert controller.step(good).fallback is None


def test_other_parts_built_by_hand_are_read_with_the_rows_types(scene, ready):
    """Lists and float32 arrays give the same command as the canonical arrays; kinds
    that are not integers are refused."""
    from qp_psdapf.human.bodies import HumanBodies

    hand = gripper(scene, ready) + np.array([0.4, 0.0, 0.0])
    other = HumanBodies.hand(gripper(scene, ready) + np.array([0.0, 0.12, 0.0]))
    by_hand = other._replace(
        start=other.start.tolist(),
        end=other.end.astype(np.float32).astype(np.float64).astype(np.float32),
        radius=list(other.radius),
        kind=other.kind.astype(np.int32),
        person=other.person.astype(float),
        names=list(other.names),
    )
    commands = []
    for value in (other._replace(end=by_hand.end.astype(np.float64)), by_hand):
        controller = PsdapfController(scene)
        controller.reset(ready)
        controller.step(observation(0.0, ready, hand))
        commands.append(controller.step(observation(0.01, ready, hand)._replace(others=value)))
    assert commands[0].fallback is None and controller.separation_limit.n_active > 0
    np.testing.assert_array_equal(commands[0].dq, commands[1].dq)
    with pytest.raises(ObservationError, match="integers"):
        controller.step(
            observation(0.02, ready, hand)._replace(others=other._replace(kind=np.array([0.5])))
        )


@pytest.mark.parametrize("name", ["max_separation_rows", "environment_rows"])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), 1.5, -1, 10**9, "8", True])
def test_row_counts_that_are_no_sane_integer_are_refused(name, value):
    """A NaN environment_rows silently dropped the table's rows (NaN > 0 is false), an
    infinite or huge count failed inside the constructor (OverflowError, MemoryError)."""
    with pytest.raises(ConfigError, match=name):
        ControllerConfig(**{name: value})


def test_row_counts_at_their_bounds_are_accepted():
    from qp_psdapf.qp.config import MAX_ROWS

    ControllerConfig(max_separation_rows=MAX_ROWS, environment_rows=0)
    ControllerConfig(max_separation_rows=np.int64(1), environment_rows=np.int32(MAX_ROWS))


@pytest.mark.parametrize("far", [3.0, 1e3])
def test_a_track_started_on_a_far_phantom_still_keeps_the_arm_from_the_hand(scene, ready, far):
    # The first frame is a phantom far off; the hand is at the gripper. Until the track
    # restarts on it, the hand is an outlier the track's doubt must cover: the arm
    # may not move towards it (it did, for two frames, while the doubt was > 1.5 m).
    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    controller.step(observation(0.0, ready, x0 + np.array([far, 0.0, 0.0]), goal=x0))
    hand = x0 + np.array([0.12, 0.0, 0.0])
    q = ready
    for k in range(1, 4):
        command = controller.step(observation(k * 0.01, q, hand, goal=hand))
        assert command.fallback is None
        q = command.q_target
        assert gripper(scene, q)[0] - x0[0] <= 0.0  # towards the hand, never


def test_a_joint_at_its_limit_does_not_hold_the_retreat_still(scene, ready, monkeypatch):
    """The retreat leaves out a joint with no room its way; the others still move away."""
    from qp_psdapf.qp.retreat import retreat

    controller, _ = _failed_tick(scene, ready, monkeypatch)
    limit, qp = controller.separation_limit, controller.qp
    free = retreat(limit, qp)
    joint = int(np.argmax(np.abs(free)))
    side = qp.lower if free[joint] < 0.0 else qp.upper
    side[joint] = 0.0  # that joint at its limit, the way the retreat took it
    held = retreat(limit, qp)
    assert held[joint] == 0.0 and np.any(held != 0.0)
    assert np.all(held <= qp.upper[:8] + 1e-12) and np.all(held >= qp.lower[:8] - 1e-12)
    weights = np.array([1.0 / max(r.distance, 1e-3) for r in limit.rows])
    assert weights @ limit.G[: limit.n_active] @ held < 0.0  # still away from the person
