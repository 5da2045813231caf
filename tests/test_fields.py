"""The paper's equations (qp_psdapf.fields): hand-computed values, edge cases, properties."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from qp_psdapf import fields
from qp_psdapf.core.exceptions import ConfigError, QpPsdapfError
from qp_psdapf.fields import forces, rules, vectors, velocity_repulsion

HALF_PI = math.pi / 2.0

# --- strategies --------------------------------------------------------------------------

coord = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(coord, coord, coord).map(np.array)
speed_coord = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
vel3 = st.tuples(speed_coord, speed_coord, speed_coord).map(np.array)
distance = st.floats(0.0, 1.0, allow_nan=False)
FEW = settings(max_examples=60, deadline=None)
ZERO3 = np.zeros(3)


def stack(strategy: st.SearchStrategy[np.ndarray], n: int = 6) -> st.SearchStrategy[np.ndarray]:
    return st.lists(strategy, min_size=n, max_size=n).map(np.array)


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


# --- velocity repulsive force ------------------------------------------------------------

# Robot at the origin, hand 0.2 m ahead on +x: p = 0.2, f_d = 0.25 (p_min 0.1, p_max 0.3).
X_R = np.zeros(3)
X_O = np.array([0.2, 0.0, 0.0])
REV = {"k_ro": 2.0, "p_min": 0.1, "p_max": 0.3, "gamma": 1.0}


def rev(v_r: list[float], v_o: list[float], x_o: np.ndarray = X_O, safe: bool = False):
    fn = fields.velocity_repulsive_force_safe if safe else fields.velocity_repulsive_force
    return fn(X_R, v_r, x_o, v_o, **REV)


def test_velocity_repulsive_force_slow_obstacle() -> None:
    # k_v = sgn(0 - 0.1) = -1: k_ro f_d (v_r - v_o) = 2 * 0.25 * (0.1, 0, 0)
    assert_allclose(rev([0.1, 0, 0], [0, 0, 0]), [0.05, 0, 0])  # literal: towards the hand
    assert_allclose(rev([0.1, 0, 0], [0, 0, 0], safe=True), [-0.05, 0, 0])


def test_velocity_repulsive_force_fast_obstacle() -> None:
    # Hand rushing at the robot: k_v = sgn(0.5 - 0.1) = 1: 2 * 0.25 * (v_r + v_o) = (-0.2, 0, 0)
    assert_allclose(rev([0.1, 0, 0], [-0.5, 0, 0]), [-0.2, 0, 0])
    assert_allclose(rev([0.1, 0, 0], [-0.5, 0, 0], safe=True), [-0.2, 0, 0])
    # Hand crossing sideways: v_r - v_o = (0.1, -0.5, 0) still closes; v_r + v_o = (0.1, 0.5, 0)
    assert_allclose(rev([0.1, 0, 0], [0, 0.5, 0]), [0.05, 0.25, 0])
    assert_allclose(rev([0.1, 0, 0], [0, 0.5, 0], safe=True), [-0.5 * math.hypot(0.1, 0.5), 0, 0])


def test_velocity_repulsive_force_equal_speeds_use_the_difference() -> None:
    # |v_o| = |v_r|: k_v = sgn(0) = 0 <= 0, so v_r - v_o = (0.1, -0.1, 0), which closes.
    assert_allclose(rev([0.1, 0, 0], [0, 0.1, 0]), [0.05, -0.05, 0])


def test_velocity_repulsive_force_inactive_cases() -> None:
    zero = np.zeros(3)
    assert_array_equal(rev([0, 0, 0], [0, 0, 0]), zero)  # no relative velocity
    assert_array_equal(rev([0, 0.1, 0], [0, 0, 0]), zero)  # alpha = pi/2 exactly
    assert_array_equal(rev([-0.1, 0, 0], [0, 0, 0]), zero)  # receding
    assert_array_equal(rev([0.1, 0, 0], [0, 0, 0], x_o=np.array([0.3, 0, 0])), zero)  # p = p_max
    assert_array_equal(rev([0.1, 0, 0], [0, 0, 0], x_o=np.array([0.5, 0, 0])), zero)
    # Robot on the hand: no displacement, so no angle and no force (finite, not NaN).
    assert_array_equal(rev([0.1, 0, 0], [0, 0, 0], x_o=X_R), zero)
    assert_array_equal(rev([0.1, 0, 0], [0, 0, 0], x_o=X_R, safe=True), zero)


def test_velocity_repulsive_force_near_zero_distance_is_finite() -> None:
    x_o = np.array([1e-9, 0.0, 0.0])
    lit = rev([0.1, 0, 0], [0, 0, 0], x_o=x_o)
    safe = rev([0.1, 0, 0], [0, 0, 0], x_o=x_o, safe=True)
    assert np.all(np.isfinite(lit)) and np.all(np.isfinite(safe))
    assert safe[0] < -1e3  # large and pointing away


@FEW
@given(vec3, vel3, vec3, vel3)
# A subnormal displacement (found by hypothesis in CI): the unit vector must stay unit.
@example(np.array([0.0, -1.150484038841719e-308, 0.0]), np.array([0.0, 1.0, 0.0]), ZERO3, ZERO3)
@example(np.array([5e-324, -5e-324, 0.0]), np.array([-1.0, 1.0, 0.0]), ZERO3, ZERO3)
def test_safe_velocity_repulsion_never_pulls_and_keeps_magnitude(x_r, v_r, x_o, v_o) -> None:
    lit = fields.velocity_repulsive_force(x_r, v_r, x_o, v_o, **REV)
    safe = fields.velocity_repulsive_force_safe(x_r, v_r, x_o, v_o, **REV)
    assert float(safe @ (x_o - x_r)) <= 0.0
    assert_allclose(np.linalg.norm(safe), np.linalg.norm(lit), rtol=1e-9, atol=1e-12)


# --- repulsive force ---------------------------------------------------------------------

REP = {"k_rep": 1.0, "p0": 0.25}


def test_classic_repulsive_force_values() -> None:
    # k (1/p - 1/p0) / p^2 = (10 - 5) / 0.01 = 500 along +x
    assert_allclose(fields.classic_repulsive_force([0.1, 0, 0], [0, 0, 0], 1.0, 0.2), [500, 0, 0])
    assert_array_equal(fields.classic_repulsive_force([0.2, 0, 0], [0, 0, 0], 1.0, 0.2), 0.0)
    assert_array_equal(fields.classic_repulsive_force([0.3, 0, 0], [0, 0, 0], 1.0, 0.2), 0.0)
    assert_array_equal(fields.classic_repulsive_force([0, 0, 0], [0, 0, 0], 1.0, 0.2), 0.0)
    with pytest.raises(ValueError):
        fields.classic_repulsive_force([0, 0, 0], [1, 0, 0], 1.0, 0.0)


def test_repulsive_force_values() -> None:
    # p = 0.1, 1/p - 1/p0 = 6, rho_g = 0.5; hand behind (-x), goal on +y.
    x, goal, obs = [0, 0, 0], [0, 0.5, 0], [-0.1, 0, 0]
    # n = 2: F1 = 6 * 0.25 / 0.01 = 150 along +x; F2 = (2/2) 36 * 0.5 = 18 along +y
    f1, f2 = fields.repulsive_force_terms(x, goal, obs, n=2, **REP)
    assert_allclose(f1, [150, 0, 0])
    assert_allclose(f2, [0, 18, 0])
    assert_allclose(fields.repulsive_force(x, goal, obs, n=2, **REP), [150, 18, 0])
    # n = 1: F1 = 6 * 0.5 / 0.01 = 300; F2 = (1/2) 36 = 18
    assert_allclose(fields.repulsive_force(x, goal, obs, n=1, **REP), [300, 18, 0])


def test_repulsive_force_edge_cases() -> None:
    # At p = p0 and beyond: zero.
    assert_array_equal(fields.repulsive_force([0, 0, 0], [1, 0, 0], [-0.25, 0, 0], n=2, **REP), 0)
    assert_array_equal(fields.repulsive_force([0, 0, 0], [1, 0, 0], [-0.4, 0, 0], n=2, **REP), 0)
    # At the goal (inside p0): zero, so the goal stays an equilibrium, for any n.
    for n in (0.5, 1.0, 2.0):
        assert_array_equal(
            fields.repulsive_force([0, 0, 0], [0, 0, 0], [-0.1, 0, 0], n=n, **REP), 0
        )
    # On the obstacle: F_rep1 has no direction (zero); F_rep2 is finite and points at the goal.
    f1, f2 = fields.repulsive_force_terms([0, 0, 0], [1, 0, 0], [0, 0, 0], n=2, **REP)
    assert_array_equal(f1, 0)
    assert np.all(np.isfinite(f2)) and f2[0] > 0 and f2[1] == f2[2] == 0
    with pytest.raises(ValueError):
        fields.repulsive_force([0, 0, 0], [1, 0, 0], [0, 0, 0], 1.0, 0.25, 0.0)


@FEW
@given(vec3, vec3, vec3, st.sampled_from([0.5, 1.0, 2.0, 3.0]))
def test_repulsive_force_properties(x, goal, obs, n) -> None:
    f1, f2 = fields.repulsive_force_terms(x, goal, obs, n=n, **REP)
    total = fields.repulsive_force(x, goal, obs, n=n, **REP)
    assert_allclose(total, f1 + f2)
    r = x - obs
    p, g = np.linalg.norm(r), goal - x
    rho = np.linalg.norm(g)
    if p >= REP["p0"]:
        assert_array_equal(total, 0.0)
        return
    if p < 1e-3 or rho < 1e-3:
        return  # directions degenerate; finiteness is covered above and below
    a = 1.0 / p - 1.0 / REP["p0"]
    if a < 1e-6:
        return  # at the rim of p0 the force is 0 up to rounding
    u = r / p
    # F_rep1 pushes strictly away from the obstacle; F_rep2 is along the goal direction.
    assert float(f1 @ u) > 0.0
    assert_allclose(np.cross(f2, g), 0.0, atol=1e-9 * (1.0 + np.linalg.norm(f2)))
    assert float(f2 @ g) >= 0.0
    # The sum pushes away exactly when rho/p^2 + (n/2) a cos(theta) > 0.
    criterion = rho / p**2 + 0.5 * n * a * float(u @ g) / rho
    along = float(total @ u)
    scale = abs(float(f1 @ u)) + np.linalg.norm(f2)
    if abs(along) > 1e-9 * scale:
        assert (along > 0.0) == (criterion > 0.0)
    if rho > n * REP["p0"] / 8.0:
        assert along > 0.0


def test_repulsive_force_literal_values() -> None:
    # e = X - X_g = (-1, -2, 0); p = 0.1 so 1/p - 1/p0 = 6 and (1/p - 1/p0)/p^2 = 600.
    x, goal, obs = [0, 0, 0], [1, 2, 0], [-0.1, 0, 0]
    # n = 2: 600 * e**2 + (-(2/2) 36) * e = (600, 2400, 0) + (36, 72, 0)
    assert_allclose(fields.repulsive_force_literal(x, goal, obs, n=2, **REP), [636, 2472, 0])
    # n = 1: F_rep2 = -(1/2) 36 * e**0, a multiple of (1, 1, 1)
    assert_allclose(fields.repulsive_force_literal(x, goal, obs, n=1, **REP), [-618, -1218, -18])
    with pytest.raises(ValueError, match="integer"):
        fields.repulsive_force_literal(x, goal, obs, n=1.5, **REP)  # type: ignore[arg-type]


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


# --- vectorised calls equal looped calls --------------------------------------------------


@FEW
@given(stack(vec3), stack(vel3), stack(vec3), stack(vel3), stack(vec3), stack(distance))
def test_vectorised_equals_looped(x, v_r, x_o, v_o, goal, p) -> None:
    n = len(x)
    p_rate = v_r[:, 0]
    turn = v_o / (1.0 + np.linalg.norm(v_o, axis=-1, keepdims=True))
    flags = (np.arange(n) % 2).astype(float)
    a_h = np.linspace(0.0, HALF_PI, n)
    cases = [
        lambda *a: fields.attractive_force(a[0], a[4], 1.5),
        lambda *a: fields.distance_factor(a[5], 0.1, 0.3),
        lambda *a: fields.speed_factor(a[3], a[1], 1.2),
        lambda *a: fields.velocity_repulsive_force(a[0], a[1], a[2], a[3], **REV),
        lambda *a: fields.velocity_repulsive_force_safe(a[0], a[1], a[2], a[3], **REV),
        lambda *a: fields.classic_repulsive_force(a[0], a[2], 0.1, 0.5),
        lambda *a: fields.repulsive_force(a[0], a[4], a[2], 0.1, 0.5, 2.0),
        lambda *a: fields.repulsive_force_literal(a[0], a[4], a[2], 0.1, 0.5, 2),
        lambda *a: fields.sdapf_step_size(a[5], a[6], a[1], 0.2, 0.03, 0.3, a[5] + 0.1),
        lambda *a: fields.psdapf_velocity(a[1], a[7], 0.1, a[9], a[8], 0.05, a[8]),
        lambda *a: fields.psdapf_speed(a[5], 0.1, a[9], a[8], 0.05, 1 - a[8]),
        lambda *a: fields.psdapf_step_size(a[5], a[8] > 0, 0.02, 0.05, 0.01, 0.01),
        lambda *a: fields.predicted_hand_position(a[2], a[7], 0.3, a[9]),
    ]
    args = (x, v_r, x_o, v_o, goal, p, p_rate, turn, flags, a_h)
    for fn in cases:
        together = fn(*args)
        looped = np.array([fn(*(arg[i] for arg in args)) for i in range(n)])
        assert together.shape == looped.shape
        assert_allclose(together, looped, rtol=1e-12, atol=1e-12)


# --- the package: its public names, its imports, its errors --------------------------------

#: The public contract of ``qp_psdapf.fields`` (the names the single module had).
PUBLIC = {
    "DISTANCE_EPS": float,
    "HALF_PI": float,
    "attractive_force": None,
    "classic_repulsive_force": None,
    "distance_factor": None,
    "distance_scale": None,
    "predicted_hand_position": None,
    "predicted_hand_velocity": None,
    "psdapf_speed": None,
    "psdapf_step_size": None,
    "psdapf_velocity": None,
    "repulsive_force": None,
    "repulsive_force_literal": None,
    "repulsive_force_terms": None,
    "sdapf_step_size": None,
    "speed_factor": None,
    "turning_angle": None,
    "velocity_repulsive_force": None,
    "velocity_repulsive_force_safe": None,
}


def test_fields_keeps_its_public_names() -> None:
    assert set(fields.__all__) == set(PUBLIC) - {"HALF_PI"}
    for name, kind in PUBLIC.items():
        value = getattr(fields, name)
        assert isinstance(value, kind) if kind else callable(value), name
    assert fields.DISTANCE_EPS == 1e-6
    assert math.pi / 2.0 == fields.HALF_PI
    for alias in ("ArrayLike", "FloatArray", "IntArray"):
        assert hasattr(fields, alias)


def test_fields_imports_only_numpy_and_core() -> None:
    """fields sits on core alone: the rest of the package uses it, it uses none of it."""
    outside = {"__future__", "collections", "math", "numpy", "typing"}
    for path in sorted(Path(fields.__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                assert {a.name.split(".")[0] for a in node.names} <= outside, path.name
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                assert (node.module or "").split(".")[0] in outside, path.name
            elif isinstance(node, ast.ImportFrom) and node.level > 1:
                assert node.level == 2 and (node.module or "").startswith("core"), path.name


@pytest.mark.parametrize(
    "call",
    [
        lambda: fields.turning_angle(0.3, 0.0, 0.0),
        lambda: fields.predicted_hand_velocity(ZERO3, ZERO3, 0.0),
        lambda: fields.distance_scale(0.3, 0.1),
        lambda: fields.distance_scale(np.array([0.3]), np.array([0.1])),
        lambda: fields.speed_factor(ZERO3, ZERO3, -1.0),
        lambda: fields.velocity_repulsive_force(ZERO3, ZERO3, ZERO3, ZERO3, -1.0, 0.1, 0.3, 1.0),
        lambda: fields.velocity_repulsive_force_safe(
            ZERO3, ZERO3, ZERO3, ZERO3, 1.0, 0.3, 0.1, 1.0
        ),
        lambda: fields.classic_repulsive_force(ZERO3, ZERO3, 1.0, 0.0),
        lambda: fields.repulsive_force_terms(ZERO3, ZERO3, ZERO3, -1.0, 0.25, 2.0),
        lambda: fields.repulsive_force_literal(ZERO3, ZERO3, ZERO3, 1.0, 0.25, 0),
        lambda: fields.sdapf_step_size(0.5, 0.0, ZERO3, 0.2, 0.0, 0.3, 0.5),
        lambda: fields.psdapf_speed(0.1, -0.1, 0.0, 0, 0.05, 0),
        lambda: fields.psdapf_step_size(0.05, True, 0.0, 0.05, 0.01, 0.01),
    ],
)
def test_bad_parameters_raise_config_errors(call) -> None:
    with pytest.raises(ConfigError) as info:
        call()
    assert isinstance(info.value, QpPsdapfError) and isinstance(info.value, ValueError)


# --- every float fast path against its batch path -------------------------------------------
# Each fast path is taken for one finite point; a (1, 3) stack takes the batch path. The
# two share their formulas; their norms (math.hypot, np.hypot) and dot products may differ
# in the last bit, so they agree to rounding, and exactly where no norm is involved.

TIGHT = {"rtol": 1e-12, "atol": 1e-15}
SUBNORMAL = np.array([5e-324, -5e-324, 0.0])
tiny_or_huge = st.builds(lambda v, e: v * 10.0**e, vec3, st.integers(-320, 300)).filter(
    lambda v: bool(np.all(np.isfinite(v)))
)


@settings(max_examples=200, deadline=None)
@given(st.one_of(vec3, tiny_or_huge))
@example(ZERO3)
@example(SUBNORMAL)
@example(np.array([0.0, -1.150484038841719e-308, 0.0]))
def test_point_helpers_match_the_batch_helpers(v) -> None:
    point = vectors.point3(v)
    assert point == (float(v[0]), float(v[1]), float(v[2]))
    length = vectors.norm3(*point)
    assert_allclose(length, vectors.norm(v), rtol=4e-16, atol=0.0)
    assert_allclose(vectors.unit3(*point, length), vectors.unit(v, vectors.norm(v)), rtol=1e-15)
    assert vectors.point3(list(v)) == vectors.point3(tuple(v)) == point


def test_point3_sends_everything_but_a_finite_point_to_the_batch_path() -> None:
    for not_a_point in (
        np.zeros((1, 3)),
        np.zeros(4),
        [0.0, 1.0],
        [0.0, math.nan, 1.0],
        np.array([0.0, math.inf, 1.0]),
        ["a", "b", "c"],
        "abc",
        3.0,
        None,
    ):
        assert vectors.point3(not_a_point) is None
    assert vectors.finite_scalars(1, 0.5, np.float64(2.0))
    assert not vectors.finite_scalars(True) and not vectors.finite_scalars(math.inf)
    assert not vectors.finite_scalars(np.array(1.0))


@settings(max_examples=150, deadline=None)
@given(
    vec3,
    vec3,
    vec3,
    st.floats(0.0, 2.0),
    st.floats(0.01, 1.0),
    st.one_of(st.sampled_from([0.5, 1.0, 2.0, 3.0]), st.floats(0.1, 4.0)),
)
@example(X_O, X_O, X_O, 1.0, 0.25, 2.0)  # on the obstacle and on the goal
@example(ZERO3, X_O, ZERO3, 1.0, 0.25, 2.0)  # on the obstacle: F_rep1 has no direction
@example(X_O, X_O, ZERO3, 1.0, 0.25, 0.5)  # on the goal
@example(X_O, ZERO3, ZERO3, 1.0, 0.2, 2.0)  # exactly at p0
@example(SUBNORMAL, X_O, ZERO3, 1.0, 0.25, 2.0)  # a subnormal distance, below DISTANCE_EPS
@example(np.array([1e-9, 0, 0]), X_O, ZERO3, 1.0, 0.25, 2.0)
def test_repulsive_terms_fast_path_matches_the_batch_path(x, goal, obs, k_rep, p0, n) -> None:
    fast = forces.repulsive_terms_point(x, goal, obs, k_rep, p0, n, fields.DISTANCE_EPS)
    assert fast is not None
    batch = fields.repulsive_force_terms(x[None], goal[None], obs[None], k_rep, p0, n)
    for f, b in zip(fast, batch, strict=True):
        assert f.shape == (3,) and b.shape == (1, 3)
        assert_allclose(f, b[0], **TIGHT)
    public = fields.repulsive_force_terms(list(x), tuple(goal), obs, k_rep, p0, n)
    assert all(np.array_equal(f, p) for f, p in zip(fast, public, strict=True))
    assert forces.repulsive_terms_point(x[None], goal, obs, k_rep, p0, n, 1e-6) is None
    assert forces.repulsive_terms_point(x, goal, obs, math.nan, p0, n, 1e-6) is None


def _decisions(x_r, v_r, x_o, v_o, gamma):
    """The two sign tests of F_rev (k_v > 0, closing) as each path computes them."""
    d, rel = x_o - x_r, v_r - v_o
    fast = (
        gamma * vectors.norm3(*v_o) - vectors.norm3(*v_r) > 0.0,
        (rel[0] * d[0] + rel[1] * d[1]) + rel[2] * d[2] > 0.0,
    )
    batch = (
        gamma * vectors.norm(v_o) - vectors.norm(v_r) > 0.0,
        vectors.dot(rel, d) > 0.0,
    )
    return fast, batch


@settings(max_examples=150, deadline=None)
@given(vec3, vel3, vec3, vel3, st.floats(0.0, 3.0), st.floats(0.0, 2.0))
@example(ZERO3, np.array([0.1, 0, 0]), ZERO3, ZERO3, 2.0, 1.0)  # on the hand
@example(ZERO3, np.array([0.1, 0, 0]), X_O, np.array([0.1, 0, 0]), 2.0, 1.0)  # no rel. velocity
@example(ZERO3, np.array([0.1, 0, 0]), X_O, np.array([0, 0.1, 0]), 2.0, 1.0)  # equal speeds
@example(ZERO3, np.array([0.1, 0, 0]), X_O, np.array([-0.05, 0, 0]), 2.0, 2.0)  # k_v = 0
@example(ZERO3, np.array([0, 0.1, 0]), X_O, ZERO3, 2.0, 1.0)  # perpendicular
@example(ZERO3, np.array([0.1, 0, 0]), np.array([0.3, 0, 0]), ZERO3, 2.0, 1.0)  # at p_max
@example(ZERO3, np.array([-1.0, 1.0, 0]), SUBNORMAL, ZERO3, 2.0, 1.0)  # subnormal distance
@example(ZERO3, np.array([1.0, 0, 0]), np.array([1e-9, 0, 0]), ZERO3, 2.0, 1.0)  # below eps
def test_velocity_repulsion_fast_path_matches_the_batch_path(x_r, v_r, x_o, v_o, k_ro, gamma):
    radii = (0.1, 0.3)
    point = velocity_repulsion.velocity_repulsion_point(x_r, v_r, x_o, v_o, *radii, gamma)
    assert point is not None
    d, p, weight, branch_speed = point
    assert_array_equal(d, x_o - x_r)
    assert_allclose(p, vectors.norm(x_o - x_r), rtol=4e-16, atol=0.0)
    fast = fields.velocity_repulsive_force_safe(x_r, v_r, x_o, v_o, k_ro, *radii, gamma)
    batch = fields.velocity_repulsive_force_safe(
        x_r[None], v_r[None], x_o[None], v_o[None], k_ro, *radii, gamma
    )
    assert fast.shape == (3,) and batch.shape == (1, 3)
    fast_decides, batch_decides = _decisions(x_r, v_r, x_o, v_o, gamma)
    if fast_decides != batch_decides:
        # Only a sign test within rounding of zero may split the paths (hypothesis
        # seldom finds one); everything else must agree.
        return
    assert_allclose(fast, batch[0], **TIGHT)
    closing = fast_decides[1]
    assert weight == (float(fields.distance_factor(p, *radii)) if closing else 0.0)
    assert branch_speed >= 0.0
    for bad in ((x_r[None], v_r, x_o, v_o, *radii, gamma), (x_r, v_r, x_o, v_o, 0.3, 0.1, gamma)):
        assert velocity_repulsion.velocity_repulsion_point(*bad) is None


def _no_batch_path(mp: pytest.MonkeyPatch, module) -> None:
    def refuse(*_: object) -> None:
        raise AssertionError("the fast path called a batch helper")

    mp.setattr(module, "as_floats", refuse)


flag = st.one_of(st.sampled_from([0, 1, 0.0, 1.0]), st.floats(0.0, 1.0))


@settings(max_examples=150, deadline=None)
@given(
    st.floats(-0.5, 1.0),
    st.floats(0.0, 0.2),
    st.floats(-math.pi, math.pi),
    flag,
    st.floats(0.0, 0.2),
    flag,
    st.floats(0.0, 0.05),
)
@example(0.2, 0.1, 0.0, 0, 0.05, 0, 0.01)  # normal and attentive: recovers to the ceiling
@example(0.06, 0.1, 0.0, 1, 0.05, 1, 0.01)  # lost face: down to the floor
@example(0.1, 0.0, -0.0, 0.0, 0.0, 0.0, 0.0)  # nothing changes
def test_psdapf_speed_fast_path_matches_the_batch_path(speed, v_max, a_h, e_x, v_b, h, v_up):
    kw = {"speed_min": 0.05, "speed_max": 0.2, "v_up": v_up}
    with pytest.MonkeyPatch.context() as mp:
        _no_batch_path(mp, rules)
        fast = fields.psdapf_speed(speed, v_max, a_h, e_x, v_b, h, **kw)
    one = [np.array([value]) for value in (speed, a_h, e_x, h)]
    batch = fields.psdapf_speed(one[0], v_max, one[1], one[2], v_b, one[3], **kw)
    assert fast.shape == () and batch.shape == (1,)
    assert_array_equal(fast, batch[0])  # no norm involved: the very same float


@settings(max_examples=150, deadline=None)
@given(
    st.one_of(st.floats(0.0, 0.1), st.floats(-1.0, 1.0)),
    st.one_of(st.booleans(), st.integers(0, 2)),
    st.floats(0.0, 0.02),
    st.floats(0.0, 0.02),
)
@example(0.05, True, 0.01, 0.005)  # from the ceiling down
@example(0.02, True, 0.01, 0.005)  # at the floor
@example(0.05, False, 0.01, 0.005)  # at the ceiling
@example(0.05, 2, 0.01, 0.005)  # any non-zero integer shrinks once
def test_psdapf_step_size_fast_path_matches_the_batch_path(step, abnormal, dec, inc) -> None:
    with pytest.MonkeyPatch.context() as mp:
        _no_batch_path(mp, rules)
        fast = fields.psdapf_step_size(step, abnormal, 0.02, 0.05, dec, inc)
    batch = fields.psdapf_step_size(np.array([step]), np.array([abnormal]), 0.02, 0.05, dec, inc)
    assert fast.shape == () and batch.shape == (1,)
    assert_array_equal(fast, batch[0])


@FEW
@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_distance_scale_checks_scalars_and_arrays_alike(p_min, p_max) -> None:
    try:
        scalar = fields.distance_scale(p_min, p_max)
    except ConfigError:
        with pytest.raises(ConfigError):
            fields.distance_scale(np.array([p_min]), np.array([p_max]))
        return
    assert_array_equal(scalar, fields.distance_scale(np.array([p_min]), np.array([p_max]))[0])
