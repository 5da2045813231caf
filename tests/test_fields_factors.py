"""Attention, prediction, attraction and the distance and speed factors (qp_psdapf.fields)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _fields_helpers import FEW, HALF_PI, distance
from hypothesis import given
from numpy.testing import assert_allclose, assert_array_equal

from qp_psdapf import fields

# --- Sec. III-C: attention and prediction (existing functions) ---------------------------


def test_turning_angle_values() -> None:
    assert_allclose(fields.turning_angle(0.3, 0.1, 0.4), 0.2 / 0.4 * HALF_PI)
    assert_allclose(fields.turning_angle([0.1, -0.3], 0.1, 0.4), [0.0, -HALF_PI])
    with pytest.raises(ValueError, match="non-zero"):
        fields.turning_angle(0.3, 0.0, 0.0)


def test_predicted_hand_position_and_velocity() -> None:
    p = fields.predicted_hand_position([0.4, 0.1, 0.8], [0.0, -1.0, 0.0], 0.3, math.pi / 4)
    assert_allclose(p, [0.4, 0.1 - 0.15, 0.8])
    stacked = fields.predicted_hand_position(np.zeros((2, 3)), [1.0, 0.0, 0.0], 0.3, [HALF_PI, 0])
    assert_allclose(stacked, [[0.3, 0, 0], [0, 0, 0]])
    assert_allclose(fields.predicted_hand_velocity(p, [0.4, 0.1, 0.8], 0.5), [0, -0.3, 0])
    with pytest.raises(ValueError):
        fields.predicted_hand_velocity(p, p, 0.0)


# --- attraction --------------------------------------------------------------------------


def test_attractive_force_values() -> None:
    assert_allclose(fields.attractive_force([0, 0, 0], [1, 2, 3], 2.0), [2, 4, 6])
    assert_array_equal(fields.attractive_force([1, 1, 1], [1, 1, 1], 2.0), [0, 0, 0])


# --- distance factor ---------------------------------------------------------------------


def test_distance_scale_values_and_validation() -> None:
    assert_allclose(fields.distance_scale(0.1, 0.3), 0.15)
    for bad in [(0.3, 0.3), (0.3, 0.1), (0.0, 0.3), (-0.1, 0.3)]:
        with pytest.raises(ValueError, match="p_min < p_max"):
            fields.distance_scale(*bad)
    with pytest.raises(ValueError):
        fields.distance_scale(np.array([0.1, 0.4]), np.array([0.3, 0.3]))


def test_distance_factor_values() -> None:
    # eta = 0.15: f_d = 0.15 (1/p - 1/0.3)
    assert_allclose(fields.distance_factor(0.2, 0.1, 0.3), 0.25)
    assert_allclose(fields.distance_factor(0.1, 0.1, 0.3), 1.0)  # 1 at p_min
    assert_allclose(fields.distance_factor(0.05, 0.1, 0.3), 2.5)  # > 1 inside p_min
    assert fields.distance_factor(0.3, 0.1, 0.3) == 0.0  # exactly 0 at p_max
    assert fields.distance_factor(0.31, 0.1, 0.3) == 0.0
    assert fields.distance_factor(math.inf, 0.1, 0.3) == 0.0


def test_distance_factor_near_zero_is_finite_and_clamped() -> None:
    eps = fields.DISTANCE_EPS
    at_eps = 0.15 * (1.0 / eps - 1.0 / 0.3)
    values = fields.distance_factor([0.0, -1.0, eps / 10, eps], 0.1, 0.3)
    assert np.all(np.isfinite(values))
    assert_allclose(values, at_eps)
    assert math.isnan(float(fields.distance_factor(math.nan, 0.1, 0.3)))  # NaN is not hidden


@FEW
@given(distance, distance)
def test_distance_factor_non_increasing_and_zero_beyond_p_max(p1: float, p2: float) -> None:
    lo, hi = sorted((p1, p2))
    f_lo, f_hi = fields.distance_factor([lo, hi], 0.1, 0.3)
    assert f_lo >= f_hi >= 0.0
    if hi >= 0.3:
        assert f_hi == 0.0


# --- speed factor ------------------------------------------------------------------------


def test_speed_factor_values_and_sign_of_zero() -> None:
    v_o, v_r = [0.3, 0.0, 0.0], [0.0, 0.1, 0.0]
    assert fields.speed_factor(v_o, v_r, 1.0) == 1
    assert fields.speed_factor(v_o, v_r, 0.2) == -1  # 0.06 < 0.1
    assert fields.speed_factor([0.1, 0, 0], [0, 0, 0.1], 1.0) == 0  # sgn(0) = 0
    assert fields.speed_factor([0, 0, 0], [0, 0, 0], 1.0) == 0  # both at rest
    k = fields.speed_factor([[0.3, 0, 0], [0, 0, 0]], [[0, 0, 0], [0.1, 0, 0]], 1.0)
    assert_array_equal(k, [1, -1])
    assert np.issubdtype(k.dtype, np.integer)
    with pytest.raises(ValueError, match="gamma"):
        fields.speed_factor(v_o, v_r, -1.0)
