"""values: the observation's vectors taken as they are when they are float64 of their size."""

from __future__ import annotations

import numpy as np
import pytest

from qp_psdapf import ObservationError
from qp_psdapf.qp.tick_motion import tick_motion
from qp_psdapf.qp.values import checked_vector


def test_a_commands_joints_are_taken_as_they_are():
    """A compiled call's arrays carry a float64 dtype object of their own, not numpy's."""
    zeros = np.zeros(3)
    _, _, q_target = tick_motion(zeros, zeros, zeros, True, zeros, 0.01)
    assert q_target.dtype is not np.dtype(np.float64)  # what made the check slow
    assert checked_vector("q", q_target, 3) is q_target


def test_other_vectors_are_converted_or_refused():
    swapped = np.arange(3.0).astype(">f8")
    converted = checked_vector("goal", swapped, 3)
    assert converted.dtype.isnative and converted.tolist() == [0.0, 1.0, 2.0]
    assert checked_vector("goal", [1, 2, 3], 3).dtype == np.float64
    with pytest.raises(ObservationError, match="3 values"):
        checked_vector("goal", np.zeros(4), 3)
