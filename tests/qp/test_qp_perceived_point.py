"""The head and the elbow as the controller perceives them (qp/perceived_point.py)."""

from __future__ import annotations

import numpy as np
import pytest
from _qp_helpers import gripper, observation

from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.qp import ControllerConfig, PsdapfController, TrackedPoint
from qp_psdapf.qp.scene_person import scene_person


def _head(controller, name="head"):
    """A part the controller handed its separation limit: position, velocity, room."""
    bodies = controller.separation_limit.bodies
    i = bodies.names.index(name)
    return bodies.start[i], bodies.velocity[i], float(bodies.uncertainty[i])


def _setup(scene, ready, config=None):
    controller = PsdapfController(scene, config)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    hand = x0 + np.array([0.7, 0.0, 0.0])
    head = x0 + np.array([0.35, 0.0, 0.25])

    def tick(t, head_point):
        return controller.step(observation(t, ready, hand, goal=x0)._replace(head=head_point))

    return controller, head, tick


def test_a_still_head_said_to_leave_at_a_kilometre_a_second_is_kept_still(scene, ready):
    controller, head, tick = _setup(scene, ready)
    for k in range(30):
        t = k * 0.01
        command = tick(t, TrackedPoint(t, head, np.array([1e3, 0.0, 0.0])))
        assert command.fallback is None
    position, velocity, _ = _head(controller)
    assert np.linalg.norm(velocity) < 0.05  # its own track: the head is still
    assert np.linalg.norm(position - head) < 0.005


def test_a_phantom_head_is_an_outlier_and_a_head_no_longer_seen_may_be_anywhere(scene, ready):
    controller, head, tick = _setup(scene, ready)
    for k in range(30):
        tick(k * 0.01, TrackedPoint(k * 0.01, head))
    # One frame 0.6 m off, away from the arm: no head gets there in 10 ms.
    tick(0.30, TrackedPoint(0.30, head + np.array([0.6, 0.0, 0.0])))
    position, _, room = _head(controller)
    assert np.linalg.norm(position - head) < 0.01  # the head is still kept where it is
    # No head for half a second: it may be anywhere within 2 m/s of where it was.
    for k in range(31, 81):
        tick(k * 0.01, None)
    position, velocity, room = _head(controller)
    tracker = controller.config.tracker
    assert tracker is not None
    lost_for = 0.80 - 0.29 - tracker.lost_after
    assert room >= tracker.max_speed * lost_for
    assert np.all(velocity == 0.0)
    # The rows keep the whole set from the arm.
    limit = controller.separation_limit
    rows = [r for r in limit.rows if limit.bodies.names[r.part] == "head"]
    assert rows and min(r.bound for r in rows) >= room


def test_a_head_measurement_from_the_future_or_not_finite_is_not_believed(scene, ready):
    controller, head, tick = _setup(scene, ready)
    for k in range(10):
        tick(k * 0.01, TrackedPoint(k * 0.01, head))
    for k, point in enumerate(
        (
            TrackedPoint(0.5, head + 0.3),  # captured after the tick
            TrackedPoint(0.11, np.full(3, np.nan)),
            TrackedPoint(float("nan"), head + 0.3),
        ),
        start=10,
    ):
        command = tick(k * 0.01, point)
        assert command.fallback is None
        assert np.linalg.norm(_head(controller)[0] - head) < 0.005


@pytest.mark.parametrize("given", [None, (np.nan, 0.0, 0.0)])
def test_without_tracker_a_head_velocity_not_given_is_the_positions(scene, ready, given):
    controller, head, tick = _setup(scene, ready, ControllerConfig(tracker=None))
    v = np.array([0.0, -0.4, 0.1])
    for k in range(5):
        t = k * 0.01
        tick(t, TrackedPoint(t, head + v * t, None if given is None else np.array(given)))
    _, velocity, room = _head(controller)
    assert np.allclose(velocity, v, atol=1e-9)
    assert room == 0.0  # believed as given


def test_a_phantom_elbow_does_not_swing_the_forearm_and_a_lost_one_widens_it(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    hand = x0 + np.array([0.5, 0.0, 0.0])
    elbow = hand + np.array([0.25, 0.0, 0.0])

    def tick(t, elbow_point):
        obs = observation(t, ready, hand, goal=x0)._replace(elbow=elbow_point)
        command = controller.step(obs)
        assert command.fallback is None
        forearm = next(p for p in controller.separation_limit.bodies.parts if p.name == "forearm")
        return forearm

    for k in range(30):
        forearm = tick(k * 0.01, TrackedPoint(k * 0.01, elbow))
    steady_end, steady_room = forearm.end.copy(), forearm.uncertainty
    # One elbow frame 0.4 m off, past the gripper: the forearm stays where it is.
    forearm = tick(0.30, TrackedPoint(0.30, hand + np.array([-0.4, 0.0, 0.0])))
    assert np.linalg.norm(forearm.end - steady_end) < 0.01
    # No elbow for a second, the hand still seen: the forearm may have turned any way
    # about the hand, so its room grows, up to the reach and the hand's gap to the segment.
    rooms = [tick(k * 0.01, None).uncertainty for k in range(31, 131)]
    assert np.all(np.diff(rooms) >= 0.0) and rooms[-1] > rooms[0]
    reach = max(np.linalg.norm(forearm.start - hand), np.linalg.norm(forearm.end - hand))
    room = reach + _segment_distance(hand, forearm.start, forearm.end)
    assert rooms[-1] <= steady_room + room + 1e-9
    assert rooms[-1] >= steady_room + room - 0.01


def _segment_distance(point, start, end):
    """The distance from ``point`` to the segment from ``start`` to ``end`` [m]."""
    axis = end - start
    s = np.clip(np.dot(point - start, axis) / np.dot(axis, axis), 0.0, 1.0)
    return float(np.linalg.norm(start + s * axis - point))


@pytest.mark.parametrize("tracker", [True, False])
def test_an_elbow_never_seen_puts_the_forearm_anywhere_about_the_hand(scene, ready, tracker):
    config = ControllerConfig() if tracker else ControllerConfig(tracker=None)
    controller = PsdapfController(scene, config)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    hand = x0 + np.array([0.5, 0.0, 0.0])

    def forearm_at(t, elbow_point):
        obs = observation(t, ready, hand, goal=x0)._replace(elbow=elbow_point)
        assert controller.step(obs).fallback is None
        return next(p for p in controller.separation_limit.bodies.parts if p.name == "forearm")

    forearm = forearm_at(0.0, None)
    # Every forearm from the hand, pointing any way, lies inside the part as drawn: its
    # segment widened by its radius and uncertainty.
    rng = np.random.default_rng(0)
    directions = rng.normal(size=(500, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    length = max(np.linalg.norm(forearm.start - hand), np.linalg.norm(forearm.end - hand))
    gaps = [
        _segment_distance(hand + s * length * d, forearm.start, forearm.end)
        for d in directions
        for s in np.linspace(0.0, 1.0, 11)
    ]
    assert max(gaps) <= forearm.uncertainty + 1e-9
    assert max(gaps) >= forearm.uncertainty - 0.01  # and not much more than that room
    # Once an elbow is given, the forearm follows it and narrows.
    for k in range(1, 20):
        forearm = forearm_at(k * 0.01, TrackedPoint(k * 0.01, hand + np.array([0.25, 0.0, 0.0])))
    assert forearm.uncertainty < 0.05


def _bodies_over(controller, ready, hand, elbow, head, ticks):
    """The parts the controller hands its limit over ``ticks`` ticks, tick by tick."""
    out = []
    for k in range(ticks):
        t = k * 0.01
        obs = observation(t, ready, hand, goal=hand)._replace(
            elbow=TrackedPoint(t, elbow + np.array([0.0, 0.002 * k, 0.0])),
            head=TrackedPoint(t, head + np.array([0.0, 0.0, 0.001 * k])),
        )
        controller.step(obs)
        bodies = controller.separation_limit.bodies
        out.append(
            (bodies.names, bodies.start.copy(), bodies.end.copy(), bodies.uncertainty.copy())
        )
    return out


@pytest.mark.parametrize("tracked", [True, False])
def test_after_a_reset_the_elbow_and_the_head_are_forgotten(scene, ready, tracked):
    config = ControllerConfig() if tracked else ControllerConfig(tracker=None)
    x0 = gripper(scene, ready)
    hand = x0 + np.array([0.5, 0.0, 0.0])
    elbow, head = hand + np.array([0.25, 0.0, 0.0]), x0 + np.array([0.6, 0.0, 0.5])
    used = PsdapfController(scene, config)
    used.reset(ready)
    _bodies_over(used, ready, hand + 0.1, elbow + 0.2, head - 0.1, 40)  # another person
    used.reset(ready)
    fresh = PsdapfController(scene, config)
    fresh.reset(ready)
    for mine, theirs in zip(
        _bodies_over(used, ready, hand, elbow, head, 40),
        _bodies_over(fresh, ready, hand, elbow, head, 40),
        strict=True,
    ):
        assert mine[0] == theirs[0]
        for a, b in zip(mine[1:], theirs[1:], strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("tracked", [True, False])
def test_a_head_never_measured_may_be_anywhere_within_its_room_of_the_scene_head(
    scene, ready, tracked
):
    # A room that brings the set about the scene's head (across the table) to the arm.
    room = 1.2
    config = ControllerConfig(unseen_head_room=room)
    if not tracked:
        config = ControllerConfig(unseen_head_room=room, tracker=None)
    controller, head, tick = _setup(scene, ready, config)
    default = scene_person(scene).head
    assert default is not None
    command = tick(0.0, None)
    assert command.fallback is None
    position, _, uncertainty = _head(controller)
    np.testing.assert_array_equal(position, default)
    assert uncertainty == room
    # The rows keep the arm from the whole set, not from the scene's head alone.
    limit = controller.separation_limit
    rows = [r for r in limit.rows if limit.bodies.names[r.part] == "head"]
    assert rows and min(r.bound for r in rows) >= room
    # Measured, the head is where it was seen, and the room is gone.
    for k in range(1, 6):
        tick(k * 0.01, TrackedPoint(k * 0.01, head))
    position, _, uncertainty = _head(controller)
    assert np.linalg.norm(position - head) < 0.01
    assert uncertainty < 0.05
    # After a reset it is unknown again.
    controller.reset(ready)
    tick(1.0, None)
    assert _head(controller)[2] == room


def test_the_default_room_of_a_head_never_measured_and_a_bad_one(scene, ready):
    controller, _, tick = _setup(scene, ready)
    tick(0.0, None)
    assert _head(controller)[2] == ControllerConfig().unseen_head_room == 0.3
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ConfigError, match="unseen_head_room"):
            ControllerConfig(unseen_head_room=bad)
