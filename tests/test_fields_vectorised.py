"""Vectorised calls equal looped ones, and every float fast path its batch path (fields)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _fields_helpers import FEW, HALF_PI, REV, X_O, ZERO3, distance, vec3, vel3
from hypothesis import example, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from qp_psdapf import fields
from qp_psdapf.core.exceptions import ConfigError
from qp_psdapf.fields import forces, rules, vectors, velocity_repulsion

# --- vectorised calls equal looped calls --------------------------------------------------


def stack(strategy: st.SearchStrategy[np.ndarray], n: int = 6) -> st.SearchStrategy[np.ndarray]:
    return st.lists(strategy, min_size=n, max_size=n).map(np.array)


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
