"""SDAPF's step size and the psychological speed and step rules (qp_psdapf.fields)."""

from __future__ import annotations

import math

import pytest
from _fields_helpers import FEW, HALF_PI, vec3, vel3
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from qp_psdapf import fields
from qp_psdapf.core.exceptions import ConfigError

# --- step size of SDAPF ------------------------------------------------------------------


def test_sdapf_step_size_branches() -> None:
    v_r = [0.2, 0.0, 0.0]
    args = {"dt_m": 0.2, "d0": 0.03, "p_d": 0.3, "goal_distance": 0.5}
    assert_allclose(fields.sdapf_step_size(0.5, -0.1, v_r, **args), 0.04)  # far, closing
    assert_allclose(fields.sdapf_step_size(0.5, 0.0, v_r, **args), 0.04)  # far, steady
    assert fields.sdapf_step_size(0.5, 0.1, v_r, **args) == 0.5  # far, receding: toGoal
    assert fields.sdapf_step_size(0.3, 0.1, v_r, **args) == 0.03  # at p_d: d0
    assert fields.sdapf_step_size(0.1, -0.1, v_r, **args) == 0.03  # near: d0
    assert fields.sdapf_step_size(0.5, -0.1, [0, 0, 0], **args) == 0.0  # at rest
    with pytest.raises(ValueError):
        fields.sdapf_step_size(0.5, -0.1, v_r, 0.0, 0.03, 0.3, 0.5)


# --- psychological safety ----------------------------------------------------------------


def test_psdapf_velocity_literal_values() -> None:
    v = [0.2, 0.0, 0.0]
    # Abnormal face: V_t - E_x V_b, a scalar V_b taken off every component as printed.
    assert_allclose(fields.psdapf_velocity(v, 0.0, 0.1, 0.0, 1, 0.05, 0), [0.15, -0.05, -0.05])
    assert_allclose(fields.psdapf_velocity(v, 0.0, 0.1, 0.0, 1, [0.05, 0, 0], 0), [0.15, 0.0, 0.0])
    # Turn along V_t: V_p = V_t + V_max A_h/(pi/2) turn, which *speeds up* (literal).
    assert_allclose(
        fields.psdapf_velocity(v, [1.0, 0, 0], 0.1, math.pi / 4, 0, 0.05, 1), [0.25, 0, 0]
    )
    # Speed reading with a signed turn.
    assert_allclose(fields.psdapf_velocity(0.2, -1.0, 0.1, math.pi / 4, 0, 0.05, 1), 0.15)
    # H = 1 drops the expression term: a lost face (E_x = H = 1, A_h = 0) does not slow.
    assert_allclose(fields.psdapf_velocity(0.2, 0.0, 0.1, 0.0, 1, 0.05, 1), 0.2)


@FEW
@given(vel3, vec3, st.floats(0, 1), st.floats(0, HALF_PI), st.floats(0, 1))
def test_psdapf_velocity_unchanged_when_normal_and_attentive(v, turn, v_max, a_h, v_b) -> None:
    assert_array_equal(fields.psdapf_velocity(v, turn, v_max, a_h, 0, v_b, 0), v)


def test_psdapf_speed_values() -> None:
    kw = {"speed_min": 0.05, "speed_max": 0.2}
    assert_allclose(fields.psdapf_speed(0.2, 0.1, 0.0, 1, 0.05, 0, **kw), 0.15)
    assert_allclose(fields.psdapf_speed(0.2, 0.1, math.pi / 4, 0, 0.05, 1, **kw), 0.15)
    assert_allclose(fields.psdapf_speed(0.2, 0.1, -math.pi / 4, 0, 0.05, 1, **kw), 0.15)
    # Both abnormal and turned: the larger decrement (0.08 > 0.05).
    assert_allclose(fields.psdapf_speed(0.2, 0.1, math.pi / 4, 1, 0.08, 1, **kw), 0.12)
    # Lost face slows, unlike the literal rule.
    assert_allclose(fields.psdapf_speed(0.2, 0.1, 0.0, 1, 0.05, 1, **kw), 0.15)
    assert_allclose(fields.psdapf_speed(0.06, 0.1, 0.0, 1, 0.05, 0, **kw), 0.05)  # floor
    assert_allclose(fields.psdapf_speed(0.1, 0.1, 0.0, 0, 0.05, 0, v_up=0.01, **kw), 0.11)
    assert_allclose(fields.psdapf_speed(0.195, 0.1, 0.0, 0, 0.05, 0, v_up=0.01, **kw), 0.2)
    assert_allclose(fields.psdapf_speed(0.1, 0.1, 0.0, 0, 0.05, 0, **kw), 0.1)  # no v_up
    with pytest.raises(ValueError):
        fields.psdapf_speed(0.1, 0.1, 0.0, 0, 0.05, 0, speed_min=0.3, speed_max=0.2)


def test_psdapf_step_size_rule() -> None:
    kw = {"step_min": 0.02, "step_max": 0.05, "decrement": 0.01, "increment": 0.005}
    step, seen = 0.05, []
    for _ in range(5):
        step = float(fields.psdapf_step_size(step, True, **kw))
        seen.append(step)
    assert_allclose(seen, [0.04, 0.03, 0.02, 0.02, 0.02])  # down to the floor, stays
    for _ in range(3):
        step = float(fields.psdapf_step_size(step, False, **kw))
    assert_allclose(step, 0.035)
    for _ in range(10):
        step = float(fields.psdapf_step_size(step, False, **kw))
    assert step == 0.05
    with pytest.raises(ValueError):
        fields.psdapf_step_size(0.05, True, 0.0, 0.05, 0.01, 0.01)
    with pytest.raises(ValueError):
        fields.psdapf_step_size(0.05, True, 0.06, 0.05, 0.01, 0.01)


@FEW
@given(
    st.floats(-1.0, 1.0),
    st.lists(st.booleans(), min_size=1, max_size=40),
    st.floats(0.0, 0.02),
    st.floats(0.0, 0.02),
)
def test_psdapf_step_size_stays_in_bounds(start, flags, dec, inc) -> None:
    step = start
    for abnormal in flags:
        step = float(fields.psdapf_step_size(step, abnormal, 0.02, 0.05, dec, inc))
        assert 0.02 <= step <= 0.05


@FEW
@given(
    st.floats(0.0, 0.5),
    st.floats(-3.2, 3.2),
    st.integers(0, 1),
    st.integers(0, 1),
    st.floats(0.0, 0.05),
    st.floats(0.005, 0.1),
)
def test_the_rules_stepped_each_tick_equal_the_public_rules(speed, a_h, e_x, h, rate, step) -> None:
    """SpeedAndStep takes the rules' float paths: the same numbers as psdapf_speed and
    psdapf_step_size, and a negative period is refused as they refuse negative rates."""
    from qp_psdapf.planners import PsdapfConfig
    from qp_psdapf.speed_step import SpeedAndStep

    config = PsdapfConfig()
    rules = SpeedAndStep(config)
    rules.speed, rules.step = speed, step
    dt = 0.01 + rate
    expected_speed = float(
        fields.psdapf_speed(
            speed, config.v_max * dt, a_h, e_x, config.v_b * dt, h,
            speed_min=config.speed_min, speed_max=config.speed, v_up=config.v_up * dt,
        )
    )  # fmt: skip
    abnormal = bool(e_x or h)
    expected_step = float(
        fields.psdapf_step_size(
            step, abnormal, config.step_min, config.step_max,
            config.step_decrement * dt, config.step_increment * dt,
        )
    )  # fmt: skip
    rules.advance(e_x, h, a_h, abnormal, dt)
    assert rules.speed == expected_speed and type(rules.speed) is float
    assert rules.step == expected_step and type(rules.step) is float
    with pytest.raises(ConfigError):
        rules.advance(e_x, h, a_h, abnormal, -dt)
