"""PartLayouts: each layout's names and allowed pairs, made once; the rows unchanged."""

from __future__ import annotations

import mink
import numpy as np
import pytest
from _qp_helpers import gripper, place_hand

from qp_psdapf.human.bodies import BodyPart, HumanBodies
from qp_psdapf.qp.limits import HumanSeparationLimit
from qp_psdapf.qp.limits.part_layouts import KEPT_LAYOUTS, PartLayouts

DT = 0.01


def _parts(x0: np.ndarray, with_path: bool, shift: float = 0.0) -> HumanBodies:
    hand = x0 + np.array([0.14 + shift, 0.0, 0.0])
    parts = [BodyPart.sphere(hand, 0.045, (-0.5, 0.0, 0.0), name="hand")]
    if with_path:
        parts.append(BodyPart.capsule(hand, hand - np.array([0.1, 0.0, 0.0]), 0.045,
                                      (-0.5, 0.0, 0.0), kind="path", name="path"))  # fmt: skip
    return HumanBodies.of(parts)


def test_a_layout_is_made_once_read_only_and_its_path_kept_from_the_path_shapes():
    layouts = PartLayouts(np.array([True, False, True]))
    hand = BodyPart.sphere(np.zeros(3), 0.045, name="hand")
    path = BodyPart.capsule(np.zeros(3), np.ones(3), 0.045, kind="path", name="path")
    bodies = HumanBodies.of([hand, path])
    names, allowed = layouts.names_and_pairs(PartLayouts.layout(bodies), bodies)
    assert names == ("hand", "path")
    assert allowed[:, 0].all() and allowed[:, 1].tolist() == [True, False, True]
    with pytest.raises(ValueError):
        allowed[0, 0] = False  # shared by every tick of the layout
    again = HumanBodies.of([hand, path])  # other arrays, the same layout
    assert layouts.names_and_pairs(PartLayouts.layout(again), again)[1] is allowed
    other = HumanBodies.of([path, hand])
    assert layouts.names_and_pairs(PartLayouts.layout(other), other)[0] == ("path", "hand")


def test_two_people_are_named_by_person():
    layouts = PartLayouts(np.ones(2, dtype=bool))
    bodies = HumanBodies.of(
        [BodyPart.sphere(np.zeros(3), 0.045, name="hand", person=p) for p in (0, 1)]
    )
    names, _ = layouts.names_and_pairs(PartLayouts.layout(bodies), bodies)
    assert names == ("person0.hand", "person1.hand")


def test_past_the_kept_layouts_a_new_one_is_still_made_right():
    layouts = PartLayouts(np.ones(2, dtype=bool))
    for i in range(KEPT_LAYOUTS + 3):
        bodies = HumanBodies.of([BodyPart.sphere(np.zeros(3), 0.045, name=f"part{i}")])
        names, allowed = layouts.names_and_pairs(PartLayouts.layout(bodies), bodies)
        assert names == (f"part{i}",) and allowed.shape == (2, 1)


def test_rows_of_a_recurring_layout_equal_a_fresh_limits(scene, ready):
    """The path comes and goes: the cached layout gives the rows a new limit gives."""
    x0 = gripper(scene, ready)
    configuration = mink.Configuration(scene)
    place_hand(configuration, np.array([0.0, 0.0, -100.0]), ready)
    limit = HumanSeparationLimit(scene)
    for k, with_path in enumerate((True, False, True, False, True)):
        bodies = _parts(x0, with_path, shift=0.01 * k)
        limit.update(bodies)
        rows = limit.compute_rows(configuration, DT)
        fresh = HumanSeparationLimit(scene)
        fresh.update(bodies)
        assert fresh.compute_rows(configuration, DT) == rows > 0
        np.testing.assert_array_equal(limit.G, fresh.G)
        np.testing.assert_array_equal(limit.h, fresh.h)
        assert limit.row_names == fresh.row_names
        assert any(name.endswith("/path") for name in limit.row_names) == with_path


def test_trusted_parts_named_by_a_list_have_the_layout_of_a_tuple(scene, ready):
    limit = HumanSeparationLimit(scene)
    bodies = _parts(gripper(scene, ready), with_path=True)
    listed = bodies._replace(names=list(bodies.names))
    assert PartLayouts.layout(listed) == PartLayouts.layout(bodies)
    limit.update(listed, trusted=True)  # as the limit took them before layouts were kept
    limit.update(bodies, trusted=True)


def test_trusted_arrays_are_known_by_identity_and_others_read_again():
    layouts = PartLayouts(np.ones(2, dtype=bool))
    hand = BodyPart.sphere(np.zeros(3), 0.045, name="hand")
    bodies = HumanBodies.of([hand, hand._replace(name="head")])
    first = layouts.layout_of(bodies, trusted=False)
    assert first == PartLayouts.layout(bodies)
    # Not trusted, the same arrays are read again: changed in place, the layout changes.
    bodies.kind[1] = 3
    changed = layouts.layout_of(bodies, trusted=False)
    assert changed != first and changed == PartLayouts.layout(bodies)
    known = layouts.layout_of(bodies, trusted=True)
    assert layouts.layout_of(bodies, trusted=True) is known
    # Other arrays of the same layout: read again, equal.
    again = bodies._replace(kind=bodies.kind.copy())
    assert layouts.layout_of(again, trusted=True) == known


def test_the_controller_hands_the_same_kinds_while_its_parts_stay(scene, ready):
    """The person's layout arrays are made once for each set of parts, not each tick."""
    from qp_psdapf.qp import PsdapfController
    from qp_psdapf.qp.values import Observation, TrackedPoint

    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    kinds = []
    for k in range(4):
        hand = TrackedPoint(0.01 * k, x0 + np.array([0.3, 0.0, 0.0]))
        controller.step(Observation(t=0.01 * k, q=ready, goal=x0, hand=hand))
        kinds.append(controller.separation_limit.bodies.kind)
    assert kinds[2] is kinds[3]


def test_the_controllers_parts_are_one_value_while_their_set_and_delay_hold(scene, ready):
    """The same parts and delay: the same value, which the limit takes without reading it;
    a late tick (a longer delay) gives a new value, and a new row budget is taken even
    for the same value."""
    from qp_psdapf.benchmark import DT as TICK
    from qp_psdapf.benchmark import tracked_observation
    from qp_psdapf.human import FaceState
    from qp_psdapf.qp import PsdapfController

    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    seen = []
    for k in range(40):
        t = k * TICK + (0.05 if k >= 30 else 0.0)  # late from tick 30 on
        hand = x0 + np.array([0.3, 0.0, 0.0])
        controller.step(tracked_observation(t, ready, x0, hand, np.zeros(3), FaceState(t=t)))
        seen.append(controller.separation_limit.bodies)
    assert all(b is seen[20] for b in seen[20:30])  # one value, rewritten each tick
    assert seen[30] is not seen[29] and seen[30].extra_delay > seen[29].extra_delay
    limit = controller.separation_limit
    limit.update(seen[-1], trusted=True, rows=2)
    assert limit._budget == 2
    limit.update(seen[-1], trusted=True, rows=None)
    assert limit._budget == limit.max_rows
