"""The kept active set as one value: tried in the assembly's call, with the solver's own result."""

from __future__ import annotations

import numpy as np
import pytest
from _qp_helpers import exact_qp, gripper, random_qp, run

from qp_psdapf.qp import ControllerConfig, PsdapfController, SolverSettings
from qp_psdapf.qp.active_set_polish import ROWS, SIDES, PolishWork
from qp_psdapf.qp.kept_set import KEPT_SIZE, WARM_PENDING, answer_on_kept_set, kept_set


def _kept_set_of(problem, rows, sides):
    """A kept set over ``problem`` holding ``rows`` at ``sides``; its arrays."""
    P, q, A, lower, upper = problem
    n, m = A.shape[1], A.shape[0]
    work = PolishWork(n, m)
    work.indices[ROWS, : len(rows)] = rows
    work.vectors[SIDES, : len(rows)] = sides
    kept = np.array([len(rows), 0], dtype=np.intp)
    warm = (np.full(n + 1, 7.0), np.full(m + 1, 7.0))
    return kept_set((P, q, A, lower, upper), n, m, work, 1e-9, kept, warm), kept, warm


def _binding(y):
    rows = np.flatnonzero(np.abs(y) > 1e-9)
    return rows, np.sign(y[rows])


@pytest.mark.parametrize("seed", range(10))
def test_the_optimums_set_answers_and_is_the_next_warm_start(seed):
    problem = random_qp(np.random.default_rng(seed))
    x_star, y_star = exact_qp(*problem)
    rows, sides = _binding(y_star)
    k, kept, (warm_x, warm_y) = _kept_set_of(problem, rows, sides)
    n, m = x_star.shape[0], y_star.shape[0]
    answer = np.full(n + m, np.nan)
    assert answer_on_kept_set(k, answer)
    assert np.abs(answer[:n] - x_star).max() < 1e-9
    assert np.abs(answer[n:] - y_star).max() < 1e-9
    # OSQP starts from it at its next run; the entries behind (the anchor's) untouched.
    assert kept[WARM_PENDING] == 1 and kept[KEPT_SIZE] == len(rows)
    assert np.array_equal(warm_x[:n], answer[:n]) and warm_x[n] == 7.0
    assert np.array_equal(warm_y[:m], answer[n:]) and warm_y[m] == 7.0


@pytest.mark.parametrize("seed", range(10))
def test_a_set_that_misses_a_binding_row_is_dropped(seed):
    problem = random_qp(np.random.default_rng(seed))
    _, y_star = exact_qp(*problem)
    rows, sides = _binding(y_star)
    k, kept, (warm_x, _) = _kept_set_of(problem, rows[1:], sides[1:])
    answer = np.full(warm_x.shape[0] - 1 + problem[2].shape[0], np.nan)
    assert not answer_on_kept_set(k, answer)
    assert kept[KEPT_SIZE] == -1 and kept[WARM_PENDING] == 0  # not tried again
    assert np.isnan(answer).all() and (warm_x == 7.0).all()
    assert not answer_on_kept_set(k, answer)  # -1: none kept


def _crossing(x0):
    def hand_at(t: float) -> np.ndarray:
        return x0 + np.array([max(0.3 - 0.8 * t, -0.05), 0.25 - 0.4 * t, 0.05])

    return hand_at


@pytest.mark.parametrize("solver", ["osqp", "daqp"])
def test_the_assembly_answers_the_kept_ticks_with_the_solvers_own_bits(scene, ready, solver):
    """The set tried in the assembly's call, or only by the solver: the same ticks, the same bits.

    A hand crossing the arm; the second controller's assembly has no kept set, so its
    solver tries the set itself, as before the assembly could.
    """
    config = ControllerConfig(solver=SolverSettings(solver=solver))
    fused, alone = PsdapfController(scene, config), PsdapfController(scene, config)
    assert alone.qp.assembly is not None
    alone.qp.assembly.keep(None)
    for controller in (fused, alone):
        controller.reset(ready)
    x0 = gripper(scene, ready)
    in_assembly = ticks = 0
    before = [c.qp.kept_active_sets for c in (fused, alone)]  # the warm-up's
    streams = [run(c, ready, _crossing(x0), 150) for c in (fused, alone)]
    for (_, _, mine), (_, _, theirs) in zip(*streams, strict=True):
        assert np.array_equal(mine.dq, theirs.dq)
        assert mine.status == theirs.status and mine.elastic == theirs.elastic
        assert mine.active_constraints == theirs.active_constraints
        assert alone.qp.assembly.kept_answer is None
        kept = fused.qp.assembly.kept_answer
        answered = kept is not None
        in_assembly += answered
        if kept is not None:  # the command's motion is the one found with the answer
            assert np.shares_memory(mine.dq, kept.motion)
            assert np.array_equal(kept.motion[2], mine.q_target)
            rows = np.flatnonzero(np.abs(kept.answer[fused.qp.nv :]) > 1e-9).tolist()
            assert kept.active_rows == rows
        ticks += 1
        assert not answered or (mine.status == "solved" and not fused.qp.elastic)
    answered_by = [c.qp.kept_active_sets - k for c, k in zip((fused, alone), before, strict=True)]
    assert answered_by == [in_assembly, in_assembly]
    assert ticks == 150 and in_assembly >= 50
    if solver == "osqp":
        assert np.array_equal(fused.qp._hard.dual, alone.qp._hard.dual)


def test_a_joint_out_of_range_is_not_answered_in_the_assembly(scene, ready):
    """Its recovery term joins the objective after the call: the solver tries the set then."""
    fused, alone = PsdapfController(scene), PsdapfController(scene)
    alone.qp.assembly.keep(None)
    x0 = gripper(scene, ready)
    joint = int(np.flatnonzero(scene.jnt_limited)[1])
    q_out = ready.copy()
    q_out[scene.jnt_qposadr[joint]] = scene.jnt_range[joint, 1] + 0.05
    for controller in (fused, alone):
        controller.reset(q_out)
    streams = [run(c, q_out, lambda t: x0 + np.array([0.6, 0.0, 0.0]), 30) for c in (fused, alone)]
    outside = answered = 0
    for (_, _, mine), (_, _, theirs) in zip(*streams, strict=True):
        assert np.array_equal(mine.dq, theirs.dq)
        if fused.qp.joint_box.out_of_range:
            outside += 1
            assert fused.qp.assembly.kept_answer is None
            assert mine.dq[scene.jnt_dofadr[joint]] < 0.0  # back towards its range
        else:
            answered += fused.qp.assembly.kept_answer is not None
    assert outside >= 1 and answered >= 1


def test_the_structure_holding_the_set_is_made_at_construction_not_at_the_first_tick(
    scene, ready, monkeypatch
):
    """The warm-up ends on a tick without others: the assembly's structure is made then.

    For the rows' usual budget and with OSQP's kept set (its workspace comes at the
    warm-up's first solve), so the first ticks do not make it again.
    """
    from qp_psdapf.qp import tick_assembly

    controller = PsdapfController(scene)
    controller.reset(ready)
    made = []
    original = tick_assembly.assembly_state
    monkeypatch.setattr(tick_assembly, "assembly_state", lambda *a: made.append(1) or original(*a))
    x0 = gripper(scene, ready)
    commands = [c for _, _, c in run(controller, ready, lambda t: x0 + np.array([0.4, 0, 0]), 5)]
    assert not made and len(commands) == 5
    assert controller.qp.assembly.kept_answer is not None  # the set, held, answers
