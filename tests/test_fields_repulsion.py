"""The velocity repulsive force and the repulsive forces (qp_psdapf.fields)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _fields_helpers import FEW, REV, X_O, X_R, ZERO3, vec3, vel3
from hypothesis import example, given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from qp_psdapf import fields

# --- velocity repulsive force ------------------------------------------------------------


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
