"""values: the observation's vectors taken as they are when they are float64 of their size."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from qp_psdapf import ObservationError
from qp_psdapf.core.vectors import three_floats
from qp_psdapf.qp.values import checked_vector


def test_a_float64_vector_with_a_dtype_object_of_its_own_is_taken_as_it_is():
    """An array a compiled call returns carries an unpickled float64 dtype, not numpy's."""
    unpickled = pickle.loads(pickle.dumps(np.dtype(np.float64)))
    q = np.zeros(3, dtype=unpickled)
    assert q.dtype is not np.dtype(np.float64)  # what made the check slow
    assert checked_vector("q", q, 3) is q
    assert three_floats(q) == (0.0, 0.0, 0.0)


def test_other_vectors_are_converted_or_refused():
    swapped = np.arange(3.0).astype(">f8")
    converted = checked_vector("goal", swapped, 3)
    assert converted.dtype.isnative and converted.tolist() == [0.0, 1.0, 2.0]
    assert checked_vector("goal", [1, 2, 3], 3).dtype == np.float64
    with pytest.raises(ObservationError, match="3 values"):
        checked_vector("goal", np.zeros(4), 3)
