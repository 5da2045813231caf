"""The compiled assembly kernels against the numpy they replace."""

from __future__ import annotations

import numpy as np
import pytest

from qp_psdapf.qp.joint_box import box_bounds
from qp_psdapf.qp.limits import NO_BOUND, ROW_KINDS
from qp_psdapf.qp.limits.fused_rows import fastest_speed
from qp_psdapf.qp.objective import combine_parts
from qp_psdapf.qp.row_stack import elastic_caps, stack_block
from qp_psdapf.qp.tasks import ObjectiveParts
from qp_psdapf.qp.tasks.cartesian_force import site_force_parts
from qp_psdapf.qp.tasks.goal_attraction import attraction_parts
from qp_psdapf.qp.tasks.regularisation import damping_parts, posture_parts
from qp_psdapf.qp.tasks.smoothing import smoothing_parts

MEASURED, PREDICTED, PATH, ENVIRONMENT = (ROW_KINDS.index(k) for k in ROW_KINDS)


def test_box_bounds_is_the_clipped_box_and_flags_a_joint_out_of_range() -> None:
    rng = np.random.default_rng(0)
    lower, upper = -np.ones(8), np.ones(8)
    speed, factor = rng.uniform(1.0, 3.0, 8), 0.01  # the speed limits and dt times the scale
    velocity = factor * speed
    for q in (rng.uniform(-0.9, 0.9, 8), np.r_[1.3, rng.uniform(-0.9, 0.9, 7)]):
        lo, hi = np.empty(8), np.empty(8)
        outside = box_bounds(lower, upper, 0.5, q, speed, factor, lo, hi)
        np.testing.assert_array_equal(lo, np.clip(0.5 * (lower - q), -velocity, 0.0))
        np.testing.assert_array_equal(hi, np.clip(0.5 * (upper - q), 0.0, velocity))
        assert outside == bool(np.any(np.abs(q) > 1.0))
    assert (lo <= 0.0).all() and (hi >= 0.0).all()  # standing still is always inside


def test_combine_parts_is_the_objective_of_its_parts() -> None:
    rng = np.random.default_rng(1)
    nv = 8
    jac = rng.normal(size=(3, nv))
    parts = ObjectiveParts.zeros(nv)
    parts.site_weight[:] = rng.uniform(0.5, 2.0, 3)
    parts.site_force[:] = rng.normal(size=3)
    parts.joint_weight[:] = rng.uniform(0.0, 1.0, nv)
    parts.joint_linear[:] = rng.normal(size=nv)
    H, c = np.empty((nv, nv)), np.empty(nv)
    combine_parts(jac, parts.buffer, 1e-3, 10.0, H, c)
    expected_H = jac.T @ np.diag(parts.site_weight) @ jac + np.diag(parts.joint_weight + 1e-3)
    np.testing.assert_allclose(H, 10.0 * expected_H, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(c, 10.0 * (jac.T @ parts.site_force + parts.joint_linear))


def test_stacked_rows_weights_lowest_bounds_and_caps() -> None:
    nv, first = 2, 3
    G = np.arange(8.0).reshape(4, nv)
    h = np.array([0.2, -0.1, -0.3, 5.0])
    kinds = np.array([MEASURED, PATH, PREDICTED, ENVIRONMENT])
    A, upper = np.zeros((first + 8, nv)), np.zeros(first + 8)
    penalties, row_kinds, lowest = np.zeros(4), np.zeros(4, dtype=np.intp), np.zeros(2)
    weights = np.array([1e4, 10.0, 1e5, 1e4])
    stack_block(G, h, kinds, 3, A, upper, penalties, row_kinds, first, 0, weights, lowest)
    np.testing.assert_array_equal(A[first : first + 4], G)
    np.testing.assert_array_equal(row_kinds, [MEASURED, PATH, PREDICTED, -1])
    np.testing.assert_array_equal(penalties, [1e4, 1e5, 10.0, 1e4])
    # The prediction counts for the elastic problem, not for lifting the limits.
    assert lowest.tolist() == [-0.3, -0.1]
    elastic_caps(upper, first, row_kinds)
    # A body row gives way only as far as standing still; a prediction fully.
    np.testing.assert_array_equal(upper[first + 4 :], [0.0, 0.1, NO_BOUND, 0.0])
    # The environment never decides the elastic problem.
    stack_block(G, h, np.full(4, ENVIRONMENT), 4, A, upper, penalties, row_kinds, first, 0,
                weights, lowest)  # fmt: skip
    assert lowest.tolist() == [np.inf, np.inf]


def test_fastest_speed_is_the_largest_row_norm() -> None:
    rng = np.random.default_rng(3)
    for n in (1, 2, 5, 9):
        velocity = rng.normal(0.0, 1.0, (n, 3))
        want = float(np.max(np.linalg.norm(velocity, axis=1)))
        assert fastest_speed(velocity) == pytest.approx(want, rel=1e-15)
    assert fastest_speed(np.zeros((0, 3))) == 0.0
    with_nan = np.array([[1.0, 0.0, 0.0], [np.nan, 0.0, 0.0], [3.0, 0.0, 0.0]])
    assert np.isnan(fastest_speed(with_nan))


def test_the_terms_kernels_are_their_numpy_forms() -> None:
    """Each task's parts kernel against the formula it compiles, mink's LM term included."""
    rng = np.random.default_rng(11)
    nv = 8
    for lm in (0.0, 0.3):
        buffer = rng.normal(size=6 + 2 * nv)
        cost3, x, goal, gain = rng.uniform(0.5, 2.0, 3), rng.normal(size=3), rng.normal(size=3), 0.7
        want = buffer.copy()
        e = cost3 * (gain * (x - goal))
        want[:3] += cost3 * cost3
        want[3:6] += cost3 * e
        want[6 : 6 + nv] += lm * float(e @ e)
        attraction_parts(buffer, cost3, gain, x, goal, lm)
        np.testing.assert_allclose(buffer, want, rtol=1e-14, atol=1e-15)

        cost, mask = rng.uniform(0.0, 2.0, nv), (rng.uniform(size=nv) > 0.3).astype(float)
        q, target = rng.normal(size=nv), rng.normal(size=nv)
        w = cost * mask
        e = w * (gain * (q - target))
        want = buffer.copy()
        want[6 : 6 + nv] += w * w + lm * float(e @ e)
        want[6 + nv :] += w * e
        posture_parts(buffer, cost, mask, gain, q, target, lm)
        np.testing.assert_allclose(buffer, want, rtol=1e-14, atol=1e-15)

    buffer = np.zeros(6 + 2 * nv)
    posture_parts(buffer, cost, mask, 0.0, q, target, 0.3)  # no gain: weights only
    np.testing.assert_array_equal(buffer[6 : 6 + nv], w * w)
    assert not buffer[6 + nv :].any()

    want = buffer.copy()
    damping_parts(buffer, cost, mask)
    want[6 : 6 + nv] += cost * cost * mask
    np.testing.assert_array_equal(buffer, want)

    previous = rng.normal(size=nv)
    want = buffer.copy()
    smoothing_parts(buffer, cost, previous)
    want[6 : 6 + nv] += cost * cost
    want[6 + nv :] -= cost * cost * previous
    np.testing.assert_array_equal(buffer, want)

    force = rng.normal(size=3)
    want = buffer.copy()
    site_force_parts(buffer, -0.4, force)
    want[3:6] += -0.4 * force
    np.testing.assert_array_equal(buffer, want)


def test_active_rows_are_numpys_nonzero_multipliers() -> None:
    from qp_psdapf.qp.kept_set import active_rows

    rng = np.random.default_rng(5)
    for size in (0, 1, 7, 45):
        dual = rng.normal(size=size) * (rng.uniform(size=size) < 0.3)
        dual[: size // 3] *= 1e-10  # below the tolerance
        if size:
            dual[-1] = np.nan if size > 1 else np.inf
        rows = np.full(size, -1, dtype=np.intp)
        count = active_rows(dual, 1e-9, rows)
        np.testing.assert_array_equal(rows[:count], np.flatnonzero(np.abs(dual) > 1e-9))
        assert (rows[count:] == -1).all()  # nothing written past the count


def test_tick_motion_is_the_clamped_motion_its_rate_and_target() -> None:
    from qp_psdapf.qp.tick_motion import tick_motion

    rng = np.random.default_rng(6)
    for clamp in (True, False):
        dq = rng.normal(scale=0.02, size=8)
        lower, upper = -rng.uniform(0.0, 0.015, 8), rng.uniform(0.0, 0.015, 8)
        q, dt = rng.normal(size=8), 0.01
        out = np.full((3, 8), np.nan)
        tick_motion(dq, lower, upper, clamp, q, dt, out)
        motion, qdot, target = out
        expected = np.minimum(np.maximum(dq, lower), upper) if clamp else dq
        np.testing.assert_array_equal(motion, expected)
        np.testing.assert_array_equal(qdot, expected / dt)
        np.testing.assert_array_equal(target, q + expected)
        assert motion is not dq and np.shares_memory(motion, qdot) is False
        if clamp:
            assert np.any(motion != dq)  # some joint was outside the box
