"""person_tick: the person's tick in one compiled call equals its three kernels one by one."""

from __future__ import annotations

import math

import numpy as np

from qp_psdapf.human import FaceState
from qp_psdapf.human import hand_filter as hf
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.qp import person_parts as pp
from qp_psdapf.qp import person_perception as ppc
from qp_psdapf.qp.hand_prediction import NO_PREDICTION, predict_hand
from qp_psdapf.qp.perceived_person import PerceivedPerson
from qp_psdapf.qp.perceived_point import measurement_row
from qp_psdapf.qp.values import TrackedPoint

RADIUS = 0.045


def _state(person: PerceivedPerson) -> list[np.ndarray]:
    """Every array the tick writes, in a fixed order."""
    return [
        *person._bank.arrays, person._outs, person._codes, person._points, person._vectors,
        person._sizes, person._held, person._predicted, person._out_vectors, person._out_scalars,
    ]  # fmt: skip


def _one_by_one(arrays, measured, now, person, face, h, v):
    """The three kernels called in turn on ``arrays`` (copies of :func:`_state`'s)."""
    states, rings, ordered, params, ages, outs, codes, points, vectors, sizes = arrays[:10]
    held, predicted, vectors_out, scalars_out = arrays[10:]
    code = ppc.perceive_person(
        states, rings, ordered, params, ages, measured, now, person._constants, outs, codes,
        points, vectors, sizes,
    )  # fmt: skip
    present = pp.HEAD if points[ppc.HEAD, ppc.KNOWN] != 0.0 else 0
    kind = NO_PREDICTION
    if code != hf.NONE:
        present |= pp.HAND | person._forearm_bit
        kind = predict_hand(
            outs[0, hf.OUT_POSITION : hf.OUT_POSITION + 3].copy(),
            outs[0, hf.OUT_VELOCITY : hf.OUT_VELOCITY + 3].copy(),
            now, face.valid, bool(face.attention), h, v, face.a_h,
            person._prediction_constants, held, predicted,
        )  # fmt: skip
        if kind != NO_PREDICTION:
            present |= pp.PREDICTED_HAND
            vectors[ppc.PREDICTED_ROW] = predicted[0]
    sizes[pp.PREDICTED_RADIUS] = RADIUS
    present = pp.person_parts(
        person._fixed_vectors, person._fixed_scalars, person._forearm_local, vectors, sizes,
        present, vectors_out, scalars_out,
    )  # fmt: skip
    return code, present, kind


def _face(rng: np.random.Generator, t: float) -> FaceState:
    event = rng.uniform()
    if event < 0.1:
        return FaceState(t=t, valid=False, e_x=1, attention=1, lost_reason="lost")
    turn = rng.normal(size=2) if event < 0.5 else np.zeros(2)
    return FaceState(
        t=t, attention=int(event < 0.7), a_h=rng.uniform(0.0, 1.2), turn_direction=turn
    )


def test_the_tick_is_its_kernels_one_by_one_through_gaps_outliers_and_lost_faces(scene):
    rng = np.random.default_rng(11)
    person = PerceivedPerson(scene, ControllerConfig(prediction_hold=0.2))
    start = np.array([0.6, 0.1, 1.0])
    kinds = set()
    for k in range(700):
        now = 0.01 * k
        position = start + 0.2 * np.sin(0.02 * k + start) + rng.normal(0.0, 0.004, 3)
        event = rng.uniform()
        if k < 20 or 300 <= k < 420 or event < 0.08:
            hand = TrackedPoint(math.inf, np.full(3, math.nan))  # not measured: not believed
        else:
            if event < 0.12:
                position = position + rng.normal(0.0, 0.5, 3)  # an outlier
            hand = TrackedPoint(now - 0.033, position)
        elbow = TrackedPoint(now - 0.033, position + 0.25) if event > 0.3 else None
        head = TrackedPoint(now - 0.05, np.array([1.2, 0.0, 1.5])) if event > 0.5 else None
        face = _face(rng, now)
        h, v = face.turn_direction.tolist() if face.valid else (0.0, 0.0)
        before = [a.copy() for a in _state(person)]
        x, y, z = hand.position.tolist()
        measured = np.array(
            (hand.t, x, y, z, 1.0, *measurement_row(elbow), *measurement_row(head))
        ).reshape(3, -1)
        expected = _one_by_one(before, measured, now, person, face, h, v)
        _, _, predicted, parts = person.perceive(
            hand, hand.position, now, (elbow, head), face, RADIUS
        )
        code = hf.NONE if person.hand_state == "none" else None
        assert (code is None) == (expected[0] != hf.NONE)
        for got, want in zip(_state(person), before, strict=True):
            np.testing.assert_array_equal(got, want)  # every state and output, bit for bit
        assert (predicted is None) == (expected[2] == NO_PREDICTION)
        if predicted is not None:
            np.testing.assert_array_equal(np.array(predicted), before[11])
        n = len(parts.names)
        np.testing.assert_array_equal(parts.start, before[12][pp.START, :n])
        np.testing.assert_array_equal(parts.radius, before[13][pp.RADIUS, :n])
        kinds.add((expected[0], expected[2], bool(expected[1] & pp.HAND_PATH)))
    codes = {c for c, _, _ in kinds}
    assert codes >= {hf.NONE, hf.TRACKING, hf.LOST}  # never seen, tracked, lost
    assert {p for _, p, _ in kinds} >= {0, 1, 2, 3}  # none, lost face, fresh, held


def test_integer_turns_and_radii_compile_nothing_in_the_loop(scene, ready):
    """A face's turn may hold integers (FaceState accepts them): the call is typed for floats."""
    from qp_psdapf.qp import PsdapfController
    from qp_psdapf.qp.person_tick import perceive_tick
    from qp_psdapf.qp.values import Observation

    controller = PsdapfController(scene, ControllerConfig(hand_radius=1, lost_face_radius=0.12))
    controller.reset(ready)
    compiled = len(perceive_tick.signatures)
    hand = np.array([0.9, 0.0, 1.0])
    faces = (
        FaceState(t=0.0, attention=1, a_h=1, turn_direction=np.array([1, 0])),
        FaceState(t=0.01, valid=False, e_x=1, attention=1, lost_reason="lost"),
    )
    for k, face in enumerate(faces):
        t = 0.01 * k
        command = controller.step(
            Observation(t=t, q=ready, goal=hand, hand=TrackedPoint(t, hand), face=face)
        )
        assert command.predicted_hand is not None  # a turn, then a lost face
    assert len(perceive_tick.signatures) == compiled
