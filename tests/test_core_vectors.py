"""core.vectors: checked 3-vectors for configuration, three floats for measurements."""

from __future__ import annotations

import math

import numpy as np
import pytest

from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.core.vectors import three_floats, vec3


def test_three_floats_reads_three_numbers_of_any_kind():
    array = np.array([0.1, -0.2, 0.3])
    assert three_floats(array) == (0.1, -0.2, 0.3)
    assert three_floats([1, 2, 3]) == (1.0, 2.0, 3.0)
    assert three_floats(np.array([[1.0], [2.0], [3.0]], dtype=np.float32)) == (1.0, 2.0, 3.0)
    x, _, _ = three_floats((math.nan, 0.0, 0.0))  # not finite is for the caller to judge
    assert math.isnan(x)


@pytest.mark.parametrize("value", [None, "abc", [1.0, 2.0], np.zeros(4), [[1.0, 2.0, 3.0]] * 2])
def test_three_floats_is_none_for_what_is_not_three_numbers(value):
    assert three_floats(value) is None


def test_vec3_refuses_what_is_not_three_finite_numbers():
    assert vec3("offset", [0.0, 1.0, 2.0]) == (0.0, 1.0, 2.0)
    with pytest.raises(ConfigError, match="offset"):
        vec3("offset", [0.0, math.inf, 2.0])
