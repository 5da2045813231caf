"""The objective in one compiled call, from the terms' parameter rows.

Every term keeps its parameters in a row (``term_parameters``); the objective reads the
rows in one call (``objective_from_rows``). It must give the numbers of the terms
added one by one to the bit, and follow a parameter however it is set.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import pytest
from mink.exceptions import TargetNotSet

from qp_psdapf.qp.objective import Objective
from qp_psdapf.qp.tasks import (
    DampingTask,
    DistanceRepulsionTask,
    GoalAttractionTask,
    ObjectiveParts,
    ObjectiveTerm,
    PostureTask,
    SmoothingTask,
    VelocityRepulsionTask,
)
from qp_psdapf.qp.tasks.sites import site_id

DAMPING = 1e-12


def _terms(scene, rng, lm_damping=0.0):
    """Every kind of term, with parameters that are not round numbers."""
    nv = scene.nv
    attraction = GoalAttractionTask(scene, cost=1.3, k_att=4.0)
    attraction.lm_damping = lm_damping
    attraction.goal = rng.normal(0.6, 0.1, 3)
    attraction.set_scale(0.7, 0.01)
    repulsion = DistanceRepulsionTask(scene, 0.9, 1.69)
    repulsion.set_force(rng.normal(size=3), 0.7, 0.01)
    velocity = VelocityRepulsionTask(scene, 1.1, 1.69)
    velocity.set_force(rng.normal(size=3), 0.7, 0.01)
    posture = PostureTask(scene, cost=rng.uniform(0.01, 0.1, nv), gain=0.02, lm_damping=lm_damping)
    posture.set_target(rng.normal(0.0, 0.3, nv))
    damping = DampingTask(scene, cost=rng.uniform(0.05, 0.2, nv))
    smoothing = SmoothingTask(scene, rng.uniform(0.1, 0.9, nv))
    smoothing.set_previous(rng.normal(0.0, 0.01, nv))
    return [attraction, repulsion, velocity, posture, damping, smoothing]


def _objective(scene, tasks, configuration, fast_rows=True):
    """(H, c) from ``Objective.write``: in one call, or term by term."""
    site = site_id(scene, "gripper")
    objective = Objective(tasks, site, True, DAMPING, scene.nv)
    assert objective.fast and objective.rows is not None
    if not fast_rows:
        objective.rows = None
    jac = np.zeros((3, scene.nv))
    mujoco.mj_jacSite(scene, configuration.data, jac, None, site)
    H, c = np.zeros((scene.nv, scene.nv)), np.zeros(scene.nv)
    objective.write(configuration, jac, 1e4, H, c)
    return H, c


@pytest.mark.parametrize("lm_damping", [0.0, 0.3])
def test_rows_give_the_terms_objective_to_the_bit(scene, ready, lm_damping):
    rng = np.random.default_rng(5)
    configuration = mink.Configuration(scene)
    for _ in range(5):
        configuration.update(ready + rng.normal(0.0, 0.05, scene.nv))
        tasks = _terms(scene, rng, lm_damping)
        H, c = _objective(scene, tasks, configuration)
        H_terms, c_terms = _objective(scene, tasks, configuration, fast_rows=False)
        assert np.array_equal(H, H_terms) and np.array_equal(c, c_terms)
        assert np.any(c != 0.0) and np.all(np.diag(H) > 0.0)
        # and mink's own objective, summed task by task
        problem = mink.build_ik(configuration, tasks, 0.01, damping=DAMPING)
        assert np.allclose(H / 1e4, problem.P, rtol=1e-10, atol=1e-14)
        assert np.allclose(c / 1e4, problem.q, rtol=1e-10, atol=1e-14)


def test_a_parameter_set_any_way_is_in_the_row(scene, ready):
    """mink's setters, plain assignments and ours all write the row the objective reads."""
    rng = np.random.default_rng(6)
    configuration = mink.Configuration(scene)
    configuration.update(ready)
    tasks = _terms(scene, rng)
    attraction, repulsion, _, posture, damping, smoothing = tasks
    before = _objective(scene, tasks, configuration)
    changes = [
        lambda: setattr(attraction, "gain", 0.3),
        lambda: setattr(attraction, "goal", attraction.goal + 0.01),
        lambda: attraction.set_goal([0.5, 0.0, 0.8]),
        lambda: repulsion.set_force([0.0, 0.0, 1.0], 0.5, 0.01),
        lambda: setattr(repulsion, "weight", 2.0),
        lambda: posture.set_cost(np.full(scene.nv, 0.3)),
        lambda: posture.set_target(ready + 0.1),
        lambda: (setattr(posture, "gain", 0.0), setattr(posture, "target_q", None)),
        lambda: setattr(damping, "cost", np.full(scene.nv, 0.5)),
        lambda: smoothing.set_previous(None),
    ]
    for change in changes:
        change()
        after = _objective(scene, tasks, configuration)
        terms = _objective(scene, tasks, configuration, fast_rows=False)
        assert np.array_equal(after[0], terms[0]) and np.array_equal(after[1], terms[1])
        assert not (np.array_equal(after[0], before[0]) and np.array_equal(after[1], before[1]))
        before = after


def test_parameters_read_back_as_set(scene, ready):
    posture = PostureTask(scene, cost=0.1, gain=0.5)
    assert posture.target_q is None and posture.gain == 0.5
    assert np.array_equal(posture.cost, np.full(scene.nv, 0.1))
    posture.set_target(ready)
    assert np.array_equal(posture.target_q, ready)
    posture.target_q = None
    assert posture.target_q is None
    force = DistanceRepulsionTask(scene, 0.9, 1.69)
    force.set_force([1.0, 2.0, 3.0], 0.25, 0.02)
    assert force.force.tolist() == [1.0, 2.0, 3.0] and (force.sigma, force.dt) == (0.25, 0.02)
    assert (force.weight, force.reference) == (0.9, 1.69)


def test_a_pull_without_target_raises_minks_error(scene, ready):
    configuration = mink.Configuration(scene)
    configuration.update(ready)
    posture = PostureTask(scene, cost=0.1, gain=0.5)  # no target set
    with pytest.raises(TargetNotSet):
        _objective(scene, [GoalAttractionTask(scene), posture], configuration)


class _Custom(ObjectiveTerm):
    """A term with no row: it adds itself."""

    def add_to_objective(self, configuration, parts: ObjectiveParts) -> None:
        parts.joint_weight[:] += 2.0


def test_a_term_without_a_row_sends_the_objective_term_by_term(scene, ready):
    configuration = mink.Configuration(scene)
    configuration.update(ready)
    site = site_id(scene, "gripper")
    tasks = [GoalAttractionTask(scene), _Custom()]
    tasks[0].goal = np.array([0.6, 0.0, 0.9])
    objective = Objective(tasks, site, True, DAMPING, scene.nv)  # type: ignore[arg-type]
    assert objective.fast and objective.rows is None
    jac = np.zeros((3, scene.nv))
    H, c = np.zeros((scene.nv, scene.nv)), np.zeros(scene.nv)
    objective.write(configuration, jac, 1.0, H, c)
    assert np.allclose(np.diag(H), 2.0 + DAMPING)
