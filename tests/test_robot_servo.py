"""The servo reference: clipped to the control range and to the lag behind the joints."""

from __future__ import annotations

import numpy as np
import pytest

from qp_psdapf.core.exceptions import ConfigError, DataError
from qp_psdapf.robot.servo import ServoReference, clipped_reference


def _numpy_reference(target, lower, upper, q, lag):
    reference = np.maximum(target, lower)
    np.minimum(reference, upper, out=reference)
    np.maximum(reference, q - lag, out=reference)
    return np.minimum(reference, q + lag)


def test_the_kernel_clips_as_numpy_does_nan_included():
    rng = np.random.default_rng(0)
    for trial in range(500):
        target, q = 2.0 * rng.normal(size=8), rng.normal(size=8)
        lower, upper = -np.abs(rng.normal(size=8)), np.abs(rng.normal(size=8))
        if trial % 5 == 0:
            target[rng.integers(8)] = np.nan
        if trial % 7 == 0:
            q[rng.integers(8)] = np.nan
        out = np.empty(8)
        clipped_reference(target, lower, upper, q, 0.1, out)
        want = _numpy_reference(target, lower, upper, q, 0.1)
        np.testing.assert_array_equal(out, want)  # NaN where numpy has NaN


def test_the_reference_stays_in_range_and_near_the_joints(table_model):
    servo = ServoReference(table_model, max_lag=0.1)
    q = np.clip(np.zeros(8), servo.lower, servo.upper)
    servo.reset(q)
    reference = servo.advance(np.full(8, 1.0), q)  # far past the lag
    np.testing.assert_allclose(reference, np.minimum(q + 0.1, servo.upper))
    reference = servo.track(np.full(8, -100.0), q)  # far below the range
    assert np.all(reference >= servo.lower) and np.all(reference >= q - 0.1 - 1e-15)
    assert servo.value is reference


def test_a_lag_must_be_positive(table_model):
    with pytest.raises(ConfigError):
        ServoReference(table_model, max_lag=0.0)


def test_targets_broadcast_as_numpy_does_and_a_wrong_length_is_refused(table_model):
    servo = ServoReference(table_model, max_lag=0.1)
    q = np.clip(np.zeros(8), servo.lower, servo.upper)
    np.testing.assert_array_equal(servo.track(0.05, q), servo.track(np.full(8, 0.05), q))
    with pytest.raises(DataError):
        servo.track(np.zeros(3), q)
    with pytest.raises(DataError):
        servo.track(np.zeros(8), q[:5])
