"""Trackers on the rows of a bank, stepped in one call, against trackers of their own."""

from __future__ import annotations

import math

import numpy as np
import pytest

from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.human.tracker_bank import TrackerBank
from qp_psdapf.human.tracking import HandTracker, TrackerConfig
from qp_psdapf.qp import hand_perception as hp

CONSTANTS = np.array([0.1, 0.066, 0.3])


def _stream(rng: np.random.Generator, k: int, start: np.ndarray) -> tuple[float, ...] | None:
    """Frame ``k`` of a point moving about ``start``: noise, outliers, gaps, NaN, late frames."""
    t = 0.01 * k
    if k < 20:
        return None  # not measured yet
    event = rng.uniform()
    if event < 0.1:
        return (math.inf, math.nan, math.nan, math.nan)  # not believed: the track ages
    position = start + 0.3 * np.sin(0.02 * k) + rng.normal(0.0, 0.004, 3)
    if event < 0.15:
        position = position + rng.normal(0.0, 0.5, 3)  # an outlier
    elif event < 0.18:
        position[1] = math.nan
    elif event < 0.2:
        t += 0.05  # from after now: not believed
    latency = float(rng.choice([0.033, 0.05, 0.1]))
    return (t - latency, *position.tolist())


def test_a_bank_stepped_at_once_equals_trackers_stepped_one_by_one() -> None:
    rng = np.random.default_rng(8)
    config = TrackerConfig()
    bank = TrackerBank(config, 3)
    alone = [HandTracker(config) for _ in range(3)]
    starts = [np.array([0.6, 0.0, 0.9]), np.array([0.8, 0.1, 0.9]), np.array([1.0, 0.0, 1.5])]
    measurements = np.zeros((3, hp.MEASUREMENT_SIZE))
    outs, codes = np.zeros((3, hp.OUT_SIZE)), np.zeros(3, dtype=np.intp)
    out = np.zeros(hp.OUT_SIZE)
    states = set()
    for k in range(1500):
        now = 0.01 * k
        frames = [_stream(rng, k, s) for s in starts]
        if k <= 300:  # the third point: not measured, then not believed, before its first frame
            frames[2] = None if k < 290 else (math.inf, math.nan, math.nan, math.nan)
        for i, frame in enumerate(frames):
            if frame is None and not alone[i].started:
                measurements[i, hp.STEPPED] = 0.0
            else:
                measurements[i] = (*(frame or (math.inf, math.nan, math.nan, math.nan)), 1.0)
        hp.perceive_points(*bank.arrays, measurements, now, CONSTANTS, outs, codes)
        for i in range(3):
            if measurements[i, hp.STEPPED] == 0.0:
                assert codes[i] == hp.NOT_STEPPED
                continue
            code = hp.perceive_hand(*alone[i].arrays, *measurements[i, :4], now, CONSTANTS, out)
            assert codes[i] == code
            if code:
                np.testing.assert_array_equal(outs[i], out)
            states.add(int(code))
    for i in range(3):
        for mine, theirs in zip(bank.trackers[i].arrays, alone[i].arrays, strict=True):
            np.testing.assert_array_equal(mine, theirs)
    assert states == {0, 1, 2}  # tracking and lost, and never seen, all met


def test_a_banked_tracker_is_a_tracker_on_its_row() -> None:
    bank = TrackerBank(TrackerConfig(), 2)
    first, second = bank.trackers
    assert first.update(0.0, (0.5, 0.0, 0.9), 0.03)
    assert bank.arrays[0][0].tolist() == first.arrays[0].tolist()
    assert not second.started and first.started
    assert first.estimate(0.05).state == "tracking"
    first.reset()
    assert not first.started


def test_storage_of_the_wrong_shape_is_refused() -> None:
    config = TrackerConfig()
    storage = tuple(a[0] for a in TrackerBank(config, 1).arrays)
    with pytest.raises(ConfigError, match="storage of shapes"):
        HandTracker(TrackerConfig(noise_window=7), storage=storage)  # type: ignore[arg-type]
