"""The persistent QP: same problem as mink.build_ik, same answer as OSQP from scratch and DAQP."""

from __future__ import annotations

import mink
import numpy as np
import pytest
import qpsolvers
from _qp_helpers import GOAL, gripper, observation, run, solve_from_scratch

from qp_psdapf import ConfigError, SolverError
from qp_psdapf.qp import ControllerConfig, PsdapfController, SolverSettings
from qp_psdapf.qp.osqp_workspace import OsqpWorkspace

TOL = 1e-5


def _hand_path(x0: np.ndarray):
    """A hand that sweeps across in front of the gripper, then comes straight at it."""

    def hand_at(t: float) -> np.ndarray:
        if t < 1.0:
            return x0 + np.array([0.25, 0.3 - 0.6 * t, 0.05])
        return x0 + np.array(
            [max(0.25 - 1.5 * (t - 1.0), -0.05), -0.3 + 0.3 * min(t - 1.0, 1.0), 0.05]
        )

    return hand_at


def test_objective_is_mink_build_ik_scaled(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    for _t, _q, _command in run(controller, ready, _hand_path(x0), 40):
        pass
    qp = controller.qp
    # The tick updates the smoothing task's previous motion after its solve: assemble
    # again so the QP and mink see the same task state.
    qp.assemble(controller.configuration, controller.config.dt)
    assert controller.smoothing is not None and np.any(controller.smoothing.previous != 0.0)
    limits = [controller.configuration_limit, controller.velocity_limit, controller.ee_limit]
    problem = mink.build_ik(
        controller.configuration,
        controller.tasks,
        controller.config.dt,
        damping=qp.settings.damping,
        limits=limits,
    )
    nv = scene.nv
    assert np.allclose(qp.P[:nv, :nv] / qp.cost_scale, problem.P, rtol=1e-10, atol=1e-14)
    assert np.allclose(qp.q[:nv] / qp.cost_scale, problem.q, rtol=1e-10, atol=1e-14)
    # The generic path (task by task) gives the same numbers as the fast one.
    qp.objective.fast = False
    qp.assemble(controller.configuration, controller.config.dt)
    assert np.allclose(qp.P[:nv, :nv] / qp.cost_scale, problem.P, rtol=1e-10, atol=1e-14)
    assert np.allclose(qp.q[:nv] / qp.cost_scale, problem.q, rtol=1e-10, atol=1e-14)


def test_persistent_osqp_matches_osqp_from_scratch_and_daqp(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    compared = elastic = constrained = 0
    for k, (_t, _q, command) in enumerate(run(controller, ready, _hand_path(x0), 200)):
        if k % 4:
            continue
        assert command.fallback is None
        qp = controller.qp
        assert np.array_equal(qp.P, qp.P.T)  # assembled symmetric: DAQP reads it whole
        problem = qp.problem()
        x = qp.last_x if qp.elastic else qp.last_x[: scene.nv]
        for solver in ("osqp", "daqp"):
            reference = solve_from_scratch(problem, solver)
            assert np.abs(reference - x).max() < TOL, (k, solver, np.abs(reference - x).max())
        # G dq <= h (+ tol) and the bounds hold at the solution.
        if problem.G is not None:
            assert np.max(problem.G @ x - problem.h) <= 1e-7
        assert np.all(x >= problem.lb - 1e-7) and np.all(x <= problem.ub + 1e-7)
        compared += 1
        elastic += qp.elastic
        constrained += bool(command.active_constraints)
    assert compared >= 40
    assert constrained >= 2  # the comparison covers constrained ticks
    assert elastic >= 1  # and the elastic problem


def test_other_back_ends_are_selectable(scene, ready):
    for name in ("daqp", "osqp"):
        controller = PsdapfController(scene, ControllerConfig(solver=SolverSettings(solver=name)))
        controller.reset(ready)
        last = None
        for _t, _q, command in run(
            controller, ready, lambda t: GOAL + np.array([0.5, 0.0, 0.0]), 30
        ):
            last = command
        assert last is not None and last.fallback is None
    with pytest.raises(SolverError, match="not available"):
        SolverSettings(solver="no_such_solver")


#: The back ends with a path of their own in the solver; the rest go through qpsolvers.
_DIRECT = ("osqp", "daqp")
_GENERIC = [name for name in qpsolvers.available_solvers if name not in _DIRECT]


@pytest.mark.parametrize("name", _GENERIC or ["(none installed)"])
def test_every_qpsolvers_back_end_solves_the_same_problem(scene, ready, name):
    """Through qpsolvers, from scratch each tick: the persistent OSQP's answers, hard and elastic.

    Both controllers see the same joints each tick (the OSQP one's), so they solve the
    same problem; the dev extra installs clarabel, proxqp and quadprog for this. Where a
    back end finds no answer (quadprog on the elastic problem) DAQP's stands in, never
    the retreat.
    """
    if not _GENERIC:
        pytest.skip("no qpsolvers back end besides osqp and daqp: pip install '.[dev]'")
    reference = PsdapfController(scene)
    other = PsdapfController(scene, ControllerConfig(solver=SolverSettings(solver=name)))
    reference.reset(ready)
    other.reset(ready)
    hand_at = _hand_path(gripper(scene, ready))
    dt = reference.config.dt
    q, previous = ready, hand_at(-dt)
    elastic = constrained = 0
    for k in range(200):
        t = k * dt
        hand = hand_at(t)
        velocity = (hand - previous) / dt
        previous = hand
        ours = reference.step(observation(t, q, hand, velocity))
        theirs = other.step(observation(t, q, hand, velocity))
        assert ours.fallback is None and theirs.fallback is None, (k, theirs.status)
        assert np.abs(theirs.dq - ours.dq).max() < 1e-6, (k, np.abs(theirs.dq - ours.dq).max())
        problem = other.qp.problem()
        x = other.qp.last_x if other.qp.elastic else other.qp.last_x[: scene.nv]
        if problem.G is not None:
            assert np.max(problem.G @ x - problem.h) <= 1e-7
        assert np.all(x >= problem.lb - 1e-7) and np.all(x <= problem.ub + 1e-7)
        elastic += other.qp.elastic
        constrained += bool(ours.active_constraints)
        q = ours.q_target
    assert elastic >= 1 and constrained >= 2  # both problems, with binding rows


def test_back_end_options_are_the_tight_tolerances_then_the_users():
    assert SolverSettings().backend_options == {}
    if "proxqp" not in qpsolvers.available_solvers:
        pytest.skip("proxqp not installed: pip install '.[dev]'")
    tight = SolverSettings(solver="proxqp").backend_options
    assert tight == {"eps_abs": 1e-9, "eps_rel": 0.0}
    mine = SolverSettings(solver="proxqp", qpsolvers_options={"eps_abs": 1e-6, "max_iter": 50})
    assert mine.backend_options == {"eps_abs": 1e-6, "eps_rel": 0.0, "max_iter": 50}


@pytest.mark.parametrize("name", _GENERIC or ["(none installed)"])
def test_settings_a_back_end_rejects_fail_at_construction(name):
    if not _GENERIC:
        pytest.skip("no qpsolvers back end besides osqp and daqp: pip install '.[dev]'")
    with pytest.raises(ConfigError, match=f"qpsolvers_options .*{name} rejects them"):
        SolverSettings(solver=name, qpsolvers_options={"no_such_setting": 1})


def test_slack_is_used_only_when_no_motion_keeps_the_bound(scene, ready):
    controller = PsdapfController(scene)
    controller.reset(ready)
    x = gripper(scene, ready)
    # Far from the bound: the hard problem, zero slack.
    command = controller.step(_obs(0.0, ready, x + np.array([0.0, 0.0, 0.4])))
    assert not command.elastic and command.slack == 0.0
    # The hand already inside the protective distance, on the tool: the elastic
    # problem, and the robot moves away (the gap grows) without raising. (A new track:
    # the tracker gates a hand that jumps 31 cm in 10 ms as an outlier.)
    controller.reset(ready)
    q = ready
    hand = x + np.array([0.0, 0.0, 0.09])
    gaps = []
    for k in range(1, 30):
        command = controller.step(_obs(k * 0.01, q, hand))
        assert command.fallback is None
        assert command.elastic or k > 5
        q = command.q_target
        gaps.append(command.min_separation)
    assert controller.qp.solves > 0
    assert gaps[-1] > gaps[0]


def _obs(t, q, hand):
    from _qp_helpers import observation

    return observation(t, q, np.asarray(hand, dtype=float))


def test_the_fast_path_and_mink_solve_ik_on_the_same_blocks_give_the_same_dq(scene, ready):
    """Our assembled QP (DAQP, exact) against ``mink.solve_ik`` fed the very same tasks
    and limits through mink's own contract (each limit's ``compute_qp_inequalities``),
    on ticks where standing still keeps every row (mink has no elastic mode)."""
    config = ControllerConfig(solver=SolverSettings(solver="daqp"))
    controller = PsdapfController(scene, config)
    controller.reset(ready)
    x0 = gripper(scene, ready)
    dt = config.dt
    compared = constrained = 0
    for k, (_t, _q, _command) in enumerate(run(controller, ready, _hand_path(x0), 160)):
        if k % 4:
            continue
        qp = controller.qp
        ours = qp.solve(controller.configuration, dt)
        if qp.elastic or ours.dq is None:
            continue
        limits = [
            controller.configuration_limit,
            controller.velocity_limit,
            controller.ee_limit,
            *qp.separation_limits,
        ]
        velocity = mink.solve_ik(
            controller.configuration,
            controller.tasks,
            dt,
            "daqp",
            damping=qp.settings.damping,
            limits=limits,
        )
        assert np.abs(velocity * dt - ours.dq).max() < 1e-9, k
        compared += 1
        constrained += controller.separation_limit.n_active > 0
    assert compared >= 30 and constrained >= 10


def test_the_elastic_workspace_built_ahead_solves_as_one_built_at_its_first_use(scene, ready):
    """The elastic OSQP workspace (the fallback when DAQP fails in an emergency) is built
    with the controller; its first solve loads that tick's problem and gives the answer
    a workspace set up on that very problem gives."""
    controller = PsdapfController(scene)
    controller.reset(ready)
    qp = controller.qp
    ahead = qp._elastic
    assert ahead is not None  # built by the constructor, never solved yet
    hand = gripper(scene, ready) + np.array([0.0, 0.0, 0.09])
    controller.step(observation(0.01, ready, hand))
    assert qp.elastic  # a hand inside its bound: the elastic problem
    x_ahead, status, _ = ahead.solve()
    fresh = OsqpWorkspace(qp, qp.nx, qp.m, qp._p_mask, qp._a_mask)
    x_fresh, _, _ = fresh.solve()
    assert status.startswith("solved") and x_ahead is not None and x_fresh is not None
    np.testing.assert_allclose(x_ahead, x_fresh, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("c_api", [True, False])
def test_a_refused_osqp_update_is_no_answer_not_the_last_ticks(scene, ready, monkeypatch, c_api):
    """OSQP keeps the last tick's data when it refuses an update (a lower bound above
    its upper one); the workspace reports no answer rather than solving that stale
    problem, and takes the next good update. Through OSQP's C API and through its
    Python bindings alike."""
    if not c_api:
        from qp_psdapf.qp import osqp_workspace

        monkeypatch.setattr(osqp_workspace, "c_api", lambda: (None, "a test says so"))
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = gripper(scene, ready) + np.array([0.4, 0.0, 0.0])
    controller.step(observation(0.0, ready, hand))
    qp = controller.qp
    hard = qp._hard
    assert hard is not None and not qp.elastic
    assert (hard.c_solver is not None) == c_api
    good_lower, good_upper = qp.lower.copy(), qp.upper.copy()
    qp.lower[0], qp.upper[0] = 1.0, -1.0
    x, status, _ = hard.solve()
    assert x is None and "refused" in status
    qp.lower[:], qp.upper[:] = good_lower, good_upper
    x, status, _ = hard.solve()
    assert x is not None and status.startswith("solved")


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("check_termination", 5.0),
        ("check_termination", float("nan")),
        ("scaling", 0.0),
        ("max_iter", float("inf")),
        ("max_iter", 10**9),
        ("damping", float("nan")),
        ("damping", -1e-9),
        ("alpha", 2.0),
        ("alpha", 0.0),
        ("alpha", float("nan")),
    ],
)
def test_settings_osqp_would_reject_or_misread_fail_at_construction(field, value):
    """OSQP takes its counts as integers (a float failed at its setup, inside the
    controller's constructor, as a TypeError), and a NaN damping made every tick's
    objective NaN: every tick a fall-back."""
    with pytest.raises(ConfigError, match=field):
        SolverSettings(**{field: value})
