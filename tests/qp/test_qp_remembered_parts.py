"""RememberedParts: a part of ``Observation.others`` the caller stops giving is lost, not gone."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from _qp_helpers import gripper, observation, sphere_distance

from qp_psdapf.human.bodies import BodyPart, HumanBodies
from qp_psdapf.qp import PsdapfController
from qp_psdapf.qp.limits import robot_collision_geoms
from qp_psdapf.qp.remembered_parts import RememberedParts, part_keys


def _hand(position, velocity=(0.0, 0.0, 0.0), person=1, name="hand", **fields) -> BodyPart:
    return BodyPart.sphere(position, 0.045, velocity, person=person, name=name, **fields)


def _bodies(*parts: BodyPart) -> HumanBodies:
    return HumanBodies.of(list(parts)).checked()


def test_parts_given_every_tick_come_back_as_given():
    memory = RememberedParts(2.0)
    for k in range(3):
        given = _bodies(_hand((1.0, k, 0.0)), _hand((0.0, 1.0, 0.0), name="head"))
        assert memory.update(given, 0.01 * k) is given
    assert memory.update(None, 0.02) is not None  # both lost now


def test_a_missing_part_is_kept_where_it_was_and_grows_at_the_largest_speed():
    memory = RememberedParts(2.0)
    left, right = _hand((1.0, 0.0, 0.0), (0.5, 0.0, 0.0), name="left"), _hand((0.0, 1.0, 0.0))
    memory.update(_bodies(left, right._replace(uncertainty=0.01)), 1.0)
    kept = memory.update(_bodies(left), 1.25)
    assert kept is not None and kept.names == ("left", "hand")
    assert memory.lost == ((1, "hand", 0),)
    np.testing.assert_array_equal(kept.start[1], right.start)
    np.testing.assert_array_equal(kept.velocity[1], np.zeros(3))  # where it goes is unknown
    assert kept.uncertainty[1] == pytest.approx(0.01 + 2.0 * 0.25)
    # Still missing: it goes on growing from when it was last given, not from the last tick.
    assert memory.update(None, 1.5).uncertainty.tolist() == pytest.approx([0.01 + 2.0 * 0.5, 0.5])


def test_a_part_faster_than_the_largest_speed_grows_at_its_own():
    memory = RememberedParts(2.0)
    memory.update(_bodies(_hand((0.0, 0.0, 0.0), (3.0, 0.0, 4.0))), 0.0)
    assert memory.update(None, 0.1).uncertainty[0] == pytest.approx(0.5)


def test_a_part_given_again_is_not_kept_twice():
    memory = RememberedParts(2.0)
    memory.update(_bodies(_hand((1.0, 0.0, 0.0))), 0.0)
    memory.update(None, 0.1)
    again = _bodies(_hand((0.9, 0.0, 0.0)))
    assert memory.update(again, 0.2) is again
    assert memory.lost == ()


def test_forget_drops_one_persons_parts_and_does_not_lose_them_next():
    memory = RememberedParts(2.0)
    memory.update(_bodies(_hand((1.0, 0.0, 0.0), person=1), _hand((0.0, 1.0, 0.0), person=2)), 0.0)
    memory.update(None, 0.1)
    memory.forget(2)
    assert memory.lost == ((1, "hand", 0),)
    memory.forget()
    assert memory.update(None, 0.2) is None
    # Forgotten while still given: missing at the next tick, it is not lost.
    memory.update(_bodies(_hand((1.0, 0.0, 0.0), person=1), _hand((0.0, 1.0, 0.0), person=2)), 0.3)
    memory.forget(1)
    kept = memory.update(None, 0.4)
    assert kept is not None and kept.person.tolist() == [2]


def test_predicted_and_path_parts_are_not_remembered():
    memory = RememberedParts(2.0)
    predicted = _hand((1.0, 0.0, 0.0), name="hand.predicted", kind="predicted")
    path = _hand((1.0, 0.0, 0.0), name="hand.path", kind="path")
    memory.update(_bodies(predicted, path), 0.0)
    assert memory.update(None, 0.1) is None


def test_parts_of_one_name_are_known_by_their_rank():
    both = _bodies(_hand((1.0, 0.0, 0.0)), _hand((0.0, 1.0, 0.0)), _hand((0.0, 0.0, 1.0), person=2))
    assert part_keys(both) == ((1, "hand", 0), (1, "hand", 1), (2, "hand", 0))
    memory = RememberedParts(2.0)
    memory.update(both, 0.0)
    kept = memory.update(_bodies(_hand((1.0, 0.0, 0.0))), 0.1)
    assert memory.lost == ((1, "hand", 1), (2, "hand", 0))
    assert kept.start[1:].tolist() == [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


@pytest.mark.parametrize(
    ("direction", "speed"), [((0.0, 1.0, 0.0), 1.0), ((1.0, 0.0, 0.0), 2.0), ((0.0, 0.7, 0.7), 0.5)]
)
def test_a_second_hand_the_caller_loses_is_still_kept_from(scene, ready, direction, speed):
    """The other hand comes at the gripper; the caller stops giving it from 0.1 s on, and
    it comes on to 5 cm of where the gripper started: the arm still keeps d_min from it.
    (Taken as gone, the arm went back to its goal and into the hand: -2 cm.)"""
    x0 = gripper(scene, ready)
    d = np.asarray(direction) / np.linalg.norm(direction)
    start = x0 + 0.45 * d
    controller = PsdapfController(scene)
    controller.reset(ready)
    far = x0 + np.array([1.0, 0.0, 0.3])
    geoms = robot_collision_geoms(scene)
    data = mujoco.MjData(scene)
    q, closest, stop = ready.copy(), np.inf, 0.4 / speed
    for k in range(150):
        t = k * 0.01
        other = start - d * speed * min(t, stop)
        velocity = -d * speed if t < stop else np.zeros(3)
        given = HumanBodies.of([BodyPart.sphere(other, 0.045, velocity, name="left_hand")])
        command = controller.step(
            observation(t, q, far, goal=x0)._replace(others=given if t < 0.1 else None)
        )
        q = command.q_target
        closest = min(closest, sphere_distance(scene, data, geoms, q, other))
    assert closest >= 0.05
    assert controller.others.lost == ((0, "left_hand", 0),)
    assert "left_hand" in controller.separation_limit.bodies.names


def test_every_part_once_given_is_guarded_until_forgotten_in_any_order():
    """Random ticks: each of six parts given or not, people forgotten now and then. Every
    part given once and not forgotten since is in the output, where it was last given and
    at least as uncertain as then plus the largest speed times its age; no other is."""
    rng = np.random.default_rng(7)
    names = [(person, name) for person in (1, 2) for name in ("hand", "forearm", "head")]
    memory = RememberedParts(2.0)
    last: dict[tuple[int, str], tuple[float, np.ndarray, float]] = {}
    for k in range(300):
        now = 0.01 * k
        if rng.random() < 0.03:
            person = int(rng.integers(1, 3))
            memory.forget(person)
            last = {key: value for key, value in last.items() if key[0] != person}
        given = [key for key in names if rng.random() < 0.6]
        parts = []
        for person, name in given:
            position = rng.normal(size=3)
            uncertainty = float(rng.uniform(0.0, 0.05))
            parts.append(_hand(position, person=person, name=name, uncertainty=uncertainty))
            last[(person, name)] = (now, position, uncertainty)
        out = memory.update(_bodies(*parts) if parts else None, now)
        seen = {} if out is None else {(p.person, p.name): p for p in out.parts}
        assert set(seen) == set(last)
        for key, (t, position, uncertainty) in last.items():
            part = seen[key]
            np.testing.assert_allclose(part.start, position)
            assert part.uncertainty >= uncertainty + 2.0 * (now - t) - 1e-12
