"""The compiled speed and step rules give the bits of the fields' float paths."""

from __future__ import annotations

import numpy as np

from qp_psdapf.core.python_minmax import py_max, py_min
from qp_psdapf.fields.rules import speed_rule, step_rule
from qp_psdapf.qp.compiled_rules import speed_rule_compiled, step_rule_compiled


def test_the_compiled_rules_with_pythons_max_and_min_give_the_same_bits() -> None:
    rng = np.random.default_rng(4)
    for _ in range(5000):
        speed, v_max, a_h, v_b, low, high, v_up = (float(v) for v in rng.uniform(0.0, 1.0, 7))
        e_x, h = float(rng.integers(2)), float(rng.integers(2))
        speed = float(rng.choice([speed, -0.0, 0.0, 2.0]))  # in, on and out of the bounds
        recover = float(rng.choice([0.0, -0.0, v_up]))
        rates = (e_x, h, a_h * 3.0, v_max, float(rng.choice([v_b, 0.0, -0.0])))
        bounds = (min(low, high), max(low, high))
        want = speed_rule(speed, recover, rates, bounds, max, min)
        got = speed_rule_compiled(speed, recover, rates, bounds, py_max, py_min)
        assert np.signbit(got) == np.signbit(want) and got == want
        step = float(rng.choice([rng.uniform(0.0, 0.1), 0.02, 0.05, 1.0]))
        changes = (float(rng.uniform(0.0, 0.01)), float(rng.uniform(0.0, 0.01)))
        for shrink in (0.0, 1.0):
            got = step_rule_compiled(step, shrink, (0.02, 0.05), changes, py_max, py_min)
            assert got == step_rule(step, shrink, (0.02, 0.05), changes, max, min)
