"""The force cost terms: Jacobians by finite differences, linear terms, fulfilled goals."""

from __future__ import annotations

import mink
import numpy as np
import pytest

from qp_psdapf import ConfigError
from qp_psdapf.qp import (
    DistanceRepulsionTask,
    GoalAttractionTask,
    SmoothingTask,
    VelocityRepulsionTask,
)
from qp_psdapf.qp.tasks import PostureTask
from qp_psdapf.robot import tiago_limits


def _random_q(rng: np.random.Generator) -> np.ndarray:
    limits = tiago_limits()
    span = limits.upper - limits.lower
    return rng.uniform(limits.lower + 0.05 * span, limits.upper - 0.05 * span)


def test_attraction_jacobian_matches_finite_differences(scene):
    task = GoalAttractionTask(scene, cost=1.0, k_att=2.0)
    task.set_goal([0.6, -0.1, 0.9])
    configuration = mink.Configuration(scene)
    rng = np.random.default_rng(3)
    eps = 1e-6
    for _ in range(10):
        q = _random_q(rng)
        configuration.update(q)
        jac = task.compute_jacobian(configuration)
        e0 = task.compute_error(configuration)
        fd = np.zeros_like(jac)
        for i in range(scene.nv):
            dq = np.zeros(scene.nv)
            dq[i] = eps
            configuration.update(q + dq)
            fd[:, i] = (task.compute_error(configuration) - e0) / eps
        configuration.update(q)
        assert np.abs(fd - jac).max() < 1e-5


def test_attraction_gain_is_the_scaled_force_for_one_tick(scene):
    task = GoalAttractionTask(scene, cost=1.0, k_att=2.0)
    task.set_scale(0.5, 0.01)
    assert task.gain == pytest.approx(0.5 * 2.0 * 0.01)
    task.set_scale(1e9, 1.0)  # mink's gains live in [0, 1]
    assert task.gain == 1.0


@pytest.mark.parametrize("cls", [DistanceRepulsionTask, VelocityRepulsionTask])
def test_force_work_term_is_minus_the_gradient_of_the_work(scene, cls):
    """c = -lambda w sigma dt dW/dq with W(q) = F . x(q) (checked by finite differences)."""
    task = cls(scene, weight=0.7, reference=2.0)
    force = np.array([0.3, -0.2, 0.5])
    task.set_force(force, sigma=0.4, dt=0.01)
    configuration = mink.Configuration(scene)
    q = _random_q(np.random.default_rng(1))
    configuration.update(q)
    objective = task.compute_qp_objective(configuration)
    assert np.all(objective.H == 0.0)
    site = scene.site("gripper").id
    work0 = force @ configuration.data.site_xpos[site]
    grad = np.zeros(scene.nv)
    eps = 1e-6
    for i in range(scene.nv):
        dq = np.zeros(scene.nv)
        dq[i] = eps
        configuration.update(q + dq)
        grad[i] = (force @ configuration.data.site_xpos[site] - work0) / eps
    assert np.allclose(objective.c, -0.7 * 2.0 * 0.4 * 0.01 * grad, atol=1e-8)


def test_fulfilled_goal_gives_zero_residual(scene, ready):
    task = GoalAttractionTask(scene)
    configuration = mink.Configuration(scene)
    configuration.update(ready)
    task.set_goal(configuration.data.site("gripper").xpos)
    task.set_scale(1.0, 0.01)
    weighted_jacobian, weighted_error, _ = task.compute_qp_residual(configuration)
    assert np.abs(weighted_error).max() == 0.0
    assert weighted_jacobian.shape == (3, scene.nv)


def test_bad_task_parameters_are_rejected(scene):
    with pytest.raises(ConfigError):
        GoalAttractionTask(scene, cost=0.0)
    with pytest.raises(ConfigError):
        GoalAttractionTask(scene, k_att=-1.0)
    with pytest.raises(ConfigError):
        GoalAttractionTask(scene, site="no_such_site")
    with pytest.raises(ConfigError):
        DistanceRepulsionTask(scene, weight=-1.0)
    task = GoalAttractionTask(scene)
    with pytest.raises(ConfigError):
        task.set_goal([np.nan, 0.0, 0.0])
    with pytest.raises(ConfigError):
        SmoothingTask(scene, cost=-1.0)


def test_smoothing_objective_is_minimised_by_the_previous_motion(scene, ready):
    rng = np.random.default_rng(3)
    cost = rng.uniform(0.1, 2.0, scene.nv)
    task = SmoothingTask(scene, cost)
    configuration = mink.Configuration(scene)
    configuration.update(ready)
    previous = rng.normal(size=scene.nv) * 0.01
    task.set_previous(previous)
    H, c = task.compute_qp_objective(configuration)
    assert np.allclose(H, np.diag(cost**2))
    # 1/2 dq^T H dq + c^T dq is 1/2 |W (dq - prev)|^2 up to a constant: its minimum is prev.
    assert np.allclose(np.linalg.solve(H, -c), previous)
    dq = rng.normal(size=scene.nv) * 0.01
    value = 0.5 * dq @ H @ dq + c @ dq + 0.5 * previous @ H @ previous
    assert value == pytest.approx(0.5 * np.sum((cost * (dq - previous)) ** 2))
    task.set_previous(None)
    assert np.all(task.compute_qp_objective(configuration).c == 0.0)
    assert np.all(SmoothingTask(scene, 0.5).cost == 0.5)
    with pytest.raises(ConfigError):
        SmoothingTask(scene, np.ones(scene.nv + 1))


def test_a_posture_says_whether_its_target_is_set(scene, ready):
    """``has_target`` follows ``target_q``: unset, set, set to ``None`` again."""
    posture = PostureTask(scene, cost=1e-2)
    assert not posture.has_target and posture.target_q is None
    posture.set_target(ready)
    assert posture.has_target and np.array_equal(posture.target_q, ready)
    posture.target_q = None
    assert not posture.has_target
