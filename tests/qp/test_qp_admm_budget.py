"""OSQP's unfinished hard ticks: DAQP's exact answer, and ADMM's refinement should DAQP fail."""

from __future__ import annotations

import numpy as np
from _qp_helpers import gripper, run, solve_from_scratch

from qp_psdapf.qp import ControllerConfig, PsdapfController, SolverSettings


def _hand_at(x0: np.ndarray):
    """A hand that crosses in front of the gripper, 30 cm away: separation rows bind."""

    def hand_at(t: float) -> np.ndarray:
        return x0 + np.array([0.3, 0.3 - 0.6 * t, 0.05])

    return hand_at


#: One ADMM iteration towards tolerances no iteration meets: every hard tick unfinished
#: (ADMM runs every tick: the last tick's active set is not tried first).
_UNREACHABLE = {"admm_budget": 1, "eps_abs": 1e-14, "eps_rel": 1e-14, "keep_active_set": False}


def _controller(scene, ready, **settings) -> PsdapfController:
    controller = PsdapfController(scene, ControllerConfig(solver=SolverSettings(**settings)))
    controller.reset(ready)
    return controller


def test_a_hard_tick_out_of_its_admm_budget_is_solved_exactly_by_daqp(scene, ready):
    """With one iteration to a tolerance no iteration meets, every hard tick is DAQP's."""
    controller = _controller(scene, ready, **_UNREACHABLE)
    qp = controller.qp
    x0 = gripper(scene, ready)
    hard = by_daqp = 0
    before = qp.exact_answers  # the warm-up tick's
    for _t, _q, command in run(controller, ready, _hand_at(x0), 80):
        assert command.fallback is None
        if qp.elastic_used:
            continue
        hard += 1
        by_daqp += "daqp; osqp: maximum iterations reached" in command.status
        reference = solve_from_scratch(qp.problem(), "osqp")  # 1e-10 tolerances
        assert np.abs(reference - qp.last_x[: qp.nv]).max() < 1e-7
        assert qp.last_dual is not None  # the active rows are still named
    assert hard >= 40 and by_daqp == hard == qp.exact_answers - before and qp.refinements == 0


def test_the_budget_changes_no_answer(scene, ready):
    """DAQP's exact answers are the polished ones: the same motion, tick by tick."""
    x0 = gripper(scene, ready)
    default = [c.dq for *_, c in run(_controller(scene, ready), ready, _hand_at(x0), 80)]
    tight = [c.dq for *_, c in run(_controller(scene, ready, **_UNREACHABLE), ready,
                                   _hand_at(x0), 80)]  # fmt: skip
    assert max(np.abs(a - b).max() for a, b in zip(default, tight, strict=True)) < 1e-6


def test_admm_refines_an_unfinished_tick_when_daqp_fails(scene, ready, monkeypatch):
    controller = _controller(scene, ready, **_UNREACHABLE)
    qp = controller.qp
    exact = qp._solve_daqp

    def daqp_failing_on_the_hard_problem(elastic=None):
        return (None, "injected failure", 0) if elastic is False else exact(elastic)

    monkeypatch.setattr(qp, "_solve_daqp", daqp_failing_on_the_hard_problem)
    x0 = gripper(scene, ready)
    hard = 0
    before = qp.exact_answers
    for _t, _q, command in run(controller, ready, _hand_at(x0), 60):
        if command.fallback is not None or qp.elastic_used:
            continue
        hard += 1
        reference = solve_from_scratch(qp.problem(), "osqp")
        assert np.abs(reference - qp.last_x[: qp.nv]).max() < 1e-5
    assert hard >= 30 and qp.exact_answers == before and qp.refinements >= hard


def test_a_step_adapted_in_a_refinement_is_set_back(scene, ready, monkeypatch):
    """OSQP adapts its step in a long solve; the next tick's warm start needs the setup's.

    (Every 3 iterations here: a refinement from an exact warm start may take fewer than 25.)
    """
    controller = _controller(scene, ready, **_UNREACHABLE, adaptive_rho_interval=3)
    qp = controller.qp
    exact = qp._solve_daqp
    monkeypatch.setattr(
        qp, "_solve_daqp", lambda elastic=None: (None, "injected", 0) if elastic is False
        else exact(elastic),
    )  # fmt: skip
    hard = qp._hard_workspace()
    assert hard.c_solver is not None
    setup_rho = hard.c_solver.rho
    adapted = []
    restore = hard._restore_step

    def watched(iterations: int) -> None:
        adapted.append(hard.c_solver.rho != setup_rho)
        restore(iterations)

    monkeypatch.setattr(hard, "_restore_step", watched)
    for *_, command in run(controller, ready, _hand_at(gripper(scene, ready)), 40):
        assert command.fallback is None
        assert hard.c_solver.rho == setup_rho
    assert qp.refinements >= 20 and any(adapted)  # OSQP did adapt it, and it was set back


def _osqp_settings(workspace):
    from qp_psdapf.qp.osqp_c import Solver

    assert workspace.c_solver is not None
    return Solver.from_address(workspace.c_solver.address).settings.contents


def test_the_warm_workspace_takes_the_warm_settings_and_the_elastic_osqps(scene, ready):
    """The hard problem, solved from the last tick's answer, runs without over-relaxation;
    the elastic one (an emergency, from far) and a refinement with OSQP's relaxation."""
    controller = _controller(scene, ready, **_UNREACHABLE)
    qp, settings = controller.qp, controller.config.solver
    hard, elastic = _osqp_settings(qp._hard_workspace()), _osqp_settings(qp._elastic)
    assert (hard.alpha, hard.check_termination) == (settings.alpha, settings.check_termination)
    assert hard.adaptive_rho_interval == settings.adaptive_rho_interval
    assert (elastic.alpha, elastic.check_termination) == (1.6, 5)
    seen = []
    workspace = qp._hard_workspace()
    run_once = workspace._run

    def watched(load: bool):
        seen.append((_osqp_settings(workspace).alpha, load))
        return run_once(load)

    workspace._run = watched  # type: ignore[method-assign]
    exact = qp._solve_daqp
    qp._solve_daqp = lambda elastic=None: (  # type: ignore[method-assign]
        (None, "injected", 0) if elastic is False else exact(elastic)
    )
    for *_, command in run(controller, ready, _hand_at(gripper(scene, ready)), 10):
        assert command.fallback is None
    assert (1.6, False) in seen and (settings.alpha, True) in seen  # refined cold, loaded warm
    assert _osqp_settings(workspace).alpha == settings.alpha


def test_the_osqp_status_codes_read_are_osqps():
    from osqp import SolverStatus

    from qp_psdapf.qp.osqp_workspace import OsqpWorkspace

    solved = (int(SolverStatus.OSQP_SOLVED), int(SolverStatus.OSQP_SOLVED_INACCURATE))
    assert solved == OsqpWorkspace._SOLVED
    assert int(SolverStatus.OSQP_MAX_ITER_REACHED) == OsqpWorkspace._MAX_ITER_REACHED
