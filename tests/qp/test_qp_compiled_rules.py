"""The compiled speed and step rules give the bits of the fields' float paths."""

from __future__ import annotations

import numpy as np

from qp_psdapf.fields.rules import speed_update, step_update
from qp_psdapf.qp.compiled_rules import speed_update_compiled, step_update_compiled


def test_the_compiled_rules_equal_the_float_paths_to_the_bit() -> None:
    rng = np.random.default_rng(4)
    for _ in range(5000):
        speed, v_max, a_h, v_b, low, high, v_up = (float(v) for v in rng.uniform(0.0, 1.0, 7))
        e_x, h = float(rng.integers(2)), float(rng.integers(2))
        speed = float(rng.choice([speed, -0.0, 0.0, 2.0]))  # in, on and out of the bounds
        low, high = min(low, high), max(low, high)
        args = (speed, v_max, a_h * 3.0, e_x, v_b, h, low, high, v_up)
        assert speed_update_compiled(*args) == speed_update(*args)
        step = float(rng.choice([rng.uniform(0.0, 0.1), 0.02, 0.05, 1.0]))
        changes = (float(rng.uniform(0.0, 0.01)), float(rng.uniform(0.0, 0.01)))
        for abnormal in (False, True):
            got = step_update_compiled(step, abnormal, 0.02, 0.05, *changes)
            assert got == step_update(step, abnormal, 0.02, 0.05, *changes)
