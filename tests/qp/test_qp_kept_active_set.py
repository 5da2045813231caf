"""The active set kept: the last tick's binding rows tried before ADMM, certified or refused."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _qp_helpers import exact_qp, gripper, random_qp, run

from qp_psdapf.qp import ControllerConfig, PsdapfController, SolverSettings
from qp_psdapf.qp.active_set_polish import ROWS, SIDES, PolishWork, X, certify_active_set
from qp_psdapf.qp.osqp_tick import KEPT_SIZE, WARM_PENDING


def _certify(P, q, A, lower, upper, active_rows, sides):
    """Whether the rows ``active_rows`` (at the bounds ``sides``) give the optimum, and its x."""
    n, m = A.shape[1], A.shape[0]
    work = PolishWork(n, m)
    k = len(active_rows)
    work.indices[ROWS, :k] = active_rows
    work.vectors[SIDES, :k] = sides
    certified = certify_active_set(
        P, q, A, lower, upper, n, m, k, work.matrices, work.vectors, work.indices, 1e-9
    )
    return certified, work.vectors[X, :n].copy()


def _active_set(y):
    rows = np.flatnonzero(np.abs(y) > 1e-9)
    return rows, np.sign(y[rows])


def _problem_and_its_active_set(seed):
    """A random QP of ``seed``, its generator, and the rows (and sides) binding at its optimum."""
    rng = np.random.default_rng(seed)
    problem = random_qp(rng)
    _, y_star = exact_qp(*problem)
    rows, sides = _active_set(y_star)
    return rng, problem, rows, sides


@pytest.mark.parametrize("seed", range(20))
def test_the_optimums_active_set_is_certified_on_a_nearby_problem(seed):
    rng, (P, q, A, lower, upper), rows, sides = _problem_and_its_active_set(seed)
    assert len(rows) >= 1
    nearby = q + rng.normal(scale=1e-6, size=q.shape)  # the next tick: the same rows bind
    certified, x = _certify(P, nearby, A, lower, upper, rows, sides)
    x_next, y_next = exact_qp(P, nearby, A, lower, upper)
    assert np.array_equal(_active_set(y_next)[0], rows)
    assert certified and np.abs(x - x_next).max() < 1e-9


@pytest.mark.parametrize("seed", range(20))
def test_a_row_that_no_longer_binds_is_not_kept(seed):
    """Its bound moved away: held at it, the row pulls (a multiplier of the wrong sign)."""
    _, (P, q, A, lower, upper), rows, sides = _problem_and_its_active_set(seed)
    released = rows[0]
    lower, upper = lower.copy(), upper.copy()
    if sides[0] > 0:
        upper[released] += 10.0
    else:
        lower[released] -= 10.0
    _, y_next = exact_qp(P, q, A, lower, upper)
    assert released not in _active_set(y_next)[0]
    certified, _ = _certify(P, q, A, lower, upper, rows, sides)
    assert not certified


@pytest.mark.parametrize("seed", range(20))
def test_a_row_that_comes_to_bind_is_not_left_out(seed):
    """The kept set misses a row the optimum needs: its answer crosses that row."""
    _, (P, q, A, lower, upper), rows, sides = _problem_and_its_active_set(seed)
    certified, x = _certify(P, q, A, lower, upper, rows[1:], sides[1:])
    assert not certified
    z = A @ x
    assert max((lower - z).max(), (z - upper).max()) > 1e-6


#: The names of rows the limits' blocks write (a person's part, the table).
_ROWS_OF_BLOCKS = ("separation:", "clearance:")


def _crossing(x0):
    def hand_at(t: float) -> np.ndarray:
        return x0 + np.array([max(0.3 - 0.8 * t, -0.05), 0.25 - 0.4 * t, 0.05])

    return hand_at


def test_the_kept_active_set_gives_the_motion_of_osqp_every_tick(scene, ready):
    """A hand crossing the arm: the same motion with and without the active set kept.

    On most hard ticks the kept set answers (no ADMM), some of them with a block's row
    binding (the table's, once the hand has passed); OSQP runs when the rows that bind
    change, warm-started from the kept answer.
    """
    keep = PsdapfController(scene)
    config = ControllerConfig()
    each_tick = PsdapfController(
        scene, dataclasses.replace(config, solver=SolverSettings(keep_active_set=False))
    )
    x0 = gripper(scene, ready)
    for controller in (keep, each_tick):
        controller.reset(ready)
    hard = keep.qp._hard_workspace()
    assert hard._keep and not each_tick.qp._hard_workspace()._keep
    streams = [run(c, ready, _crossing(x0), 150) for c in (keep, each_tick)]
    kept = osqp_after_kept = kept_binding = hard_ticks = 0
    pending_before = 0
    for (_, _, mine), (_, _, theirs) in zip(*streams, strict=True):
        assert np.abs(mine.dq - theirs.dq).max() < 1e-7
        if keep.qp.elastic_used or mine.fallback is not None:
            pending_before = int(hard._kept[WARM_PENDING])
            continue
        hard_ticks += 1
        if hard.kept_active_sets > kept:
            kept = hard.kept_active_sets
            assert int(hard._kept[WARM_PENDING]) == 1 and int(hard._kept[KEPT_SIZE]) >= 0
            assert mine.status == "solved"  # not the text of OSQP's last run
            names = mine.active_constraints
            kept_binding += any(name.startswith(_ROWS_OF_BLOCKS) for name in names)
        elif "daqp;" in mine.status:  # DAQP's answer: OSQP starts from it at its next run
            assert int(hard._kept[WARM_PENDING]) == 1
        elif pending_before:
            osqp_after_kept += 1
            assert int(hard._kept[WARM_PENDING]) == 0  # OSQP started from the kept answer
        pending_before = int(hard._kept[WARM_PENDING])
    assert hard_ticks >= 100 and kept >= hard_ticks // 2
    assert kept_binding > 0 and osqp_after_kept > 0
    assert each_tick.qp._hard_workspace().kept_active_sets == 0
    assert hard.c_solver is not None and hard.c_solver.status(1) == "solved"


def test_an_answer_found_elsewhere_gives_the_next_active_set_to_try(scene, ready):
    """DAQP's exact answer warm-starts OSQP; its active set is the one tried next."""
    controller = PsdapfController(scene)
    controller.reset(ready)
    hard = controller.qp._hard_workspace()
    x = np.zeros(hard.n)
    y = np.zeros(hard.m)
    y[[2, 9, hard.m - 1]] = (-0.5, 2.0, 1e-3)
    x[4] = 0.25
    hard.warm_start(x, y)
    size = int(hard._kept[KEPT_SIZE])
    assert size == 3 and int(hard._kept[WARM_PENDING]) == 1  # OSQP takes it at its next run
    assert hard._warm_x.tolist() == [*x, 0.0] and hard._warm_y.tolist() == [*y, 1.0]
    assert hard._work.indices[ROWS, :size].tolist() == [2, 9, hard.m - 1]
    assert hard._work.vectors[SIDES, :size].tolist() == [-1.0, 1.0, 1.0]


def test_under_daqp_the_kept_active_set_gives_daqps_motion(scene, ready):
    """With DAQP as the solver, the last hard answer's active set is tried first too."""

    def daqp(keep: bool) -> PsdapfController:
        settings = SolverSettings(solver="daqp", keep_active_set=keep)
        controller = PsdapfController(scene, ControllerConfig(solver=settings))
        controller.reset(ready)
        return controller

    keep, each_tick = daqp(True), daqp(False)
    x0 = gripper(scene, ready)
    streams = [run(c, ready, _crossing(x0), 150) for c in (keep, each_tick)]
    hard = kept = 0
    for (_, _, mine), (_, _, theirs) in zip(*streams, strict=True):
        assert np.abs(mine.dq - theirs.dq).max() < 1e-7
        assert mine.active_constraints == theirs.active_constraints
        if not keep.qp.elastic_used and mine.fallback is None:
            hard += 1
            answered = keep.qp.kept_active_sets > kept
            kept = keep.qp.kept_active_sets
            assert not answered or mine.status == "solved"
    assert hard >= 100 and hard // 2 <= kept < hard
    assert each_tick.qp.kept_active_sets == 0
