"""The person's perception in one compiled call (qp/person_perception.py) against Python.

The reference is the controller's Python before the call: each point's estimate taken
when its tracker gives one, a point never seen not stepped, the forearm pointed at the
tracked elbow but while the hand's track is lost, and the rows' entries written one by
one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.human import hand_filter as hf
from qp_psdapf.human.tracker_bank import TrackerBank
from qp_psdapf.human.tracking import TrackerConfig
from qp_psdapf.qp import hand_perception as hp
from qp_psdapf.qp import person_parts as pp
from qp_psdapf.qp import person_perception as ppc
from qp_psdapf.qp.perceived_point import NOT_GIVEN, PerceivedPoint, measurement_row
from qp_psdapf.qp.values import TrackedPoint

HORIZON, ROOM = 0.3, 0.33
CONSTANTS = np.array([0.1, 0.066, 0.3, HORIZON, ROOM])
DEFAULT_HEAD = np.array([1.0, 0.0, 1.5])


def _frame(rng: np.random.Generator, k: int, start: np.ndarray, first: int) -> tuple | None:
    """Frame ``k``: ``None`` before ``first`` and in gaps; noise, outliers, NaN, late frames."""
    t = 0.01 * k
    if k < first or 300 <= k < 420:  # not yet, then a gap long enough to lose the track
        return None
    event = rng.uniform()
    if event < 0.08:
        return None
    position = start + 0.2 * np.sin(0.02 * k + start) + rng.normal(0.0, 0.004, 3)
    if event < 0.12:
        position = position + rng.normal(0.0, 0.5, 3)  # an outlier
    elif event < 0.15:
        position[1] = math.nan
    elif event < 0.17:
        t += 0.05  # from after now
    return (t - float(rng.choice([0.033, 0.05, 0.1])), *position.tolist())


class Reference:
    """The three trackers and the person's rows as the controller kept them in Python."""

    def __init__(self, config: TrackerConfig) -> None:
        self.bank = TrackerBank(config, 3)
        self.seen = [False, False]
        self.position: list[np.ndarray | None] = [None, DEFAULT_HEAD.copy()]
        self.velocity = [np.zeros(3), np.zeros(3)]
        self.uncertainty = [0.0, 0.0]
        self.direction = (1.0, 0.0, 0.0)
        self.heading = np.zeros(3)
        self.hand = np.zeros(3)
        self.hand_velocity = np.zeros(3)
        self.sizes: dict[int, float] = {}

    def step(self, frames: list, now: float) -> int:
        rows = np.zeros((3, hp.MEASUREMENT_SIZE))
        for i, frame in enumerate(frames):
            if i > 0 and frame is None and not self.seen[i - 1]:
                rows[i, hp.STEPPED] = 0.0
                continue
            t, x, y, z = frame or (math.inf, math.nan, math.nan, math.nan)
            if not (math.isfinite(t) and math.isfinite(x + y + z)):
                t, x, y, z = math.inf, math.nan, math.nan, math.nan
            rows[i] = (t, x, y, z, 1.0)
        outs, codes = np.zeros((3, hp.OUT_SIZE)), np.zeros(3, dtype=np.intp)
        hp.perceive_points(*self.bank.arrays, rows, now, CONSTANTS, outs, codes)
        for p in range(2):
            if codes[p + 1] not in (hf.NONE, hp.NOT_STEPPED):
                values = outs[p + 1].tolist()
                self.seen[p] = True
                self.position[p] = np.array(values[0:3])
                self.velocity[p] = np.array(values[3:6])
                self.uncertainty[p] = values[hp.HAND_UNCERTAINTY]
        s = self.sizes
        s[pp.HEAD_UNCERTAINTY] = self.uncertainty[1]
        # An elbow never estimated may be anywhere: the forearm's whole room.
        s[pp.ELBOW_UNCERTAINTY] = min(self.uncertainty[0], ROOM) if self.seen[0] else ROOM
        code = int(codes[0])
        if code == hf.NONE:
            return code
        values = outs[0].tolist()
        self.hand, self.hand_velocity = np.array(values[0:3]), np.array(values[3:6])
        self.heading = np.array(values[8:11])
        s[pp.HAND_UNCERTAINTY] = values[hp.HAND_UNCERTAINTY]
        s[pp.PATH_UNCERTAINTY] = max(values[hp.PATH_UNCERTAINTY], 0.0)
        s[pp.PATH_HORIZON] = HORIZON + values[hf.OUT_LOST_FOR]
        s[pp.LOST] = 1.0 if code == hf.LOST else 0.0
        elbow = self.position[0]
        if elbow is not None and code != hf.LOST:
            ex, ey, ez = elbow.tolist()
            hx, hy, hz = self.hand.tolist()
            dx, dy, dz = ex - hx, ey - hy, ez - hz
            norm = math.sqrt(dx * dx + dy * dy + dz * dz)
            if norm >= 1e-9:
                self.direction = (dx / norm, dy / norm, dz / norm)
        return code


def test_the_person_in_one_call_equals_the_python_it_replaces() -> None:
    rng = np.random.default_rng(3)
    config = TrackerConfig()
    reference = Reference(config)
    bank = TrackerBank(config, 3)
    points = np.zeros((2, ppc.POINT_SIZE))
    elbow = PerceivedPoint(points[ppc.ELBOW], None)
    head = PerceivedPoint(points[ppc.HEAD], DEFAULT_HEAD)
    vectors, sizes = np.zeros((len(pp.VECTORS), 3)), np.zeros(len(pp.SIZES))
    vectors[ppc.DIRECTION_ROW] = (1.0, 0.0, 0.0)
    measurements = np.zeros((3, hp.MEASUREMENT_SIZE))
    outs, codes = np.zeros((3, hp.OUT_SIZE)), np.zeros(3, dtype=np.intp)
    starts = [np.array([0.6, 0.0, 0.9]), np.array([0.8, 0.1, 0.9]), np.array([1.0, 0.0, 1.5])]
    met, directions = set(), set()
    for k in range(900):
        now = 0.01 * k
        frames = [_frame(rng, k, s, first) for s, first in zip(starts, (10, 40, 150), strict=True)]
        expected = reference.step(frames, now)
        for i, frame in enumerate(frames):
            point = None if frame is None else TrackedPoint(frame[0], np.array(frame[1:]))
            measurements[i] = measurement_row(point)
        measurements[0, hp.STEPPED] = 1.0  # the hand's tracker is stepped every tick
        code = ppc.perceive_person(
            *bank.arrays, measurements, now, CONSTANTS, outs, codes, points, vectors, sizes
        )
        assert code == expected
        met.add(code)
        for p, point in enumerate((elbow, head)):
            mine, theirs = point.position, reference.position[p]
            assert (mine is None) == (theirs is None)
            if theirs is not None:
                assert mine.tolist() == theirs.tolist()
                assert point.velocity.tolist() == reference.velocity[p].tolist()
                assert point.uncertainty == reference.uncertainty[p]
        for entry, value in reference.sizes.items():
            assert sizes[entry] == value, pp.SIZES[entry]
        assert vectors[ppc.DIRECTION_ROW].tolist() == list(reference.direction)
        directions.add(tuple(reference.direction))
        if code != hf.NONE:
            assert vectors[ppc.HAND_ROW].tolist() == reference.hand.tolist()
            assert vectors[ppc.HAND_VELOCITY_ROW].tolist() == reference.hand_velocity.tolist()
            assert vectors[ppc.HEADING_ROW].tolist() == reference.heading.tolist()
        if head.position is not None:
            assert vectors[ppc.HEAD_ROW].tolist() == head.position.tolist()
    assert met == {hf.NONE, hf.TRACKING, hf.LOST}
    assert len(directions) > 100  # the forearm followed the elbow
    for mine, theirs in zip(bank.arrays, reference.bank.arrays, strict=True):
        np.testing.assert_array_equal(mine, theirs)


def test_a_forearm_too_short_to_point_keeps_its_direction() -> None:
    direction = np.array([0.0, 1.0, 0.0])
    hand = np.array([0.5, 0.2, 0.9])
    ppc.forearm_direction(hand + 1e-10, hand, direction)
    assert direction.tolist() == [0.0, 1.0, 0.0]
    ppc.forearm_direction(hand + np.array([0.0, 0.0, -0.3]), hand, direction)
    assert direction.tolist() == [0.0, 0.0, -1.0]


def test_a_point_is_at_its_default_until_seen_and_believed_as_given_without_tracker() -> None:
    state = np.zeros(ppc.POINT_SIZE)
    head = PerceivedPoint(state, DEFAULT_HEAD)
    assert head.position.tolist() == DEFAULT_HEAD.tolist()
    head.position[0] = 9.0  # a copy: the state is not written through it
    assert head.position.tolist() == DEFAULT_HEAD.tolist()
    assert PerceivedPoint(np.zeros(ppc.POINT_SIZE), None).position is None
    head.believe(TrackedPoint(0.10, (0.9, 0.0, 1.4)), now=0.10)
    head.believe(TrackedPoint(0.20, (0.9, 0.2, 1.4)), now=0.20)
    assert head.position.tolist() == [0.9, 0.2, 1.4]
    assert np.allclose(head.velocity, [0.0, 2.0, 0.0])
    for refused in (
        TrackedPoint(0.15, (5.0, 5.0, 5.0)),  # older than the one believed
        TrackedPoint(0.50, (5.0, 5.0, 5.0)),  # from after now
        TrackedPoint(0.21, (math.nan, 5.0, 5.0)),
        TrackedPoint(0.21, "not a point"),  # type: ignore[arg-type]
    ):
        head.believe(refused, now=0.21)
        assert head.position.tolist() == [0.9, 0.2, 1.4]
    head.reset()
    assert head.position.tolist() == DEFAULT_HEAD.tolist()
    assert head.velocity.tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("point", "row"),
    [
        (None, NOT_GIVEN),
        (TrackedPoint(0.5, (1.0, 2.0, 3.0)), (0.5, 1.0, 2.0, 3.0, 1.0)),
        (TrackedPoint(0.5, [1, 2]), (0.5, math.nan, math.nan, math.nan, 1.0)),
        (TrackedPoint(0.5, "abc"), (0.5, math.nan, math.nan, math.nan, 1.0)),  # type: ignore[arg-type]
    ],
)
def test_a_measurement_row_is_nan_where_the_position_is_not_three_numbers(point, row) -> None:
    got = measurement_row(point)
    assert len(got) == hp.MEASUREMENT_SIZE
    assert np.array_equal(np.array(got), np.array(row), equal_nan=True)


def test_a_point_state_of_the_wrong_size_is_refused() -> None:
    with pytest.raises(ConfigError, match="entries"):
        PerceivedPoint(np.zeros(4), None)
