"""FaceState.check: what a state built by hand must hold to be read as valid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from qp_psdapf.human import Expression, FaceState


def test_the_default_and_the_lost_states_are_well_formed():
    assert FaceState(t=0.0).check(now=0.0) is None
    assert FaceState(t=-math.inf, valid=False, e_x=1, attention=1).check(now=0.0) is None
    happy = FaceState(
        t=np.float64(0.5), valid=np.bool_(True), expression=Expression.HAPPY, e_x=1,
        expression_confidence=0.0, attention=np.int64(1), a_h=0.5, turn_rate=0.0,
        turn_angles=np.array([0.5, -0.1]), turn_direction=np.array([1, 0]),
    )  # fmt: skip
    assert happy.check(now=0.5) is None


@pytest.mark.parametrize(
    ("fields", "named"),
    [
        ({"valid": 1}, "valid"),
        ({"valid": False, "t": "soon"}, "time"),
        ({"t": math.inf}, "finite"),
        ({"t": 0.2}, "after"),
        ({"e_x": 0.5}, "e_x"),
        ({"attention": None}, "attention"),
        ({"expression": -1}, "expression"),
        ({"expression_confidence": -0.1}, "expression_confidence"),
        ({"a_h": "wide"}, "a_h"),
        ({"turn_rate": -1.0}, "turn_rate"),
        ({"turn_angles": (0.0, 0.0)}, "turn_angles"),
        ({"turn_direction": np.array([np.inf, 0.0])}, "turn_direction"),
    ],
)
def test_a_malformed_state_is_named(fields, named):
    problem = FaceState(**{"t": 0.1, **fields}).check(now=0.1)
    assert problem is not None and named in problem
    # Without a clock, only the time's own checks remain.
    if named != "after":
        assert FaceState(**{"t": 0.1, **fields}).check() is not None
