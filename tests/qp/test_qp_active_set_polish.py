"""Polishing on the dense problem: exact on the right active set, refused on a wrong one."""

from __future__ import annotations

import numpy as np
import pytest
from _qp_helpers import exact_qp, gripper, random_qp, run

from qp_psdapf.qp import PsdapfController
from qp_psdapf.qp.active_set_polish import RESIDUALS, PolishWork, X, Y, polish
from qp_psdapf.qp.osqp_workspace import OsqpWorkspace


def _polish(P, q, A, lower, upper, x, y):
    n, m = A.shape[1], A.shape[0]
    work = PolishWork(n, m)
    active = polish(P, q, A, lower, upper, x, y, n, m, work.matrices, work.vectors, work.indices)
    return (
        active,
        work.vectors[X, :n].copy(),
        work.vectors[Y, :m].copy(),
        work.vectors[RESIDUALS, :3].copy(),
    )


@pytest.mark.parametrize("seed", range(20))
def test_polishing_a_near_answer_gives_the_exact_optimum(seed):
    rng = np.random.default_rng(seed)
    P, q, A, lower, upper = random_qp(rng)
    x_star, y_star = exact_qp(P, q, A, lower, upper)
    assert np.count_nonzero(np.abs(y_star) > 1e-9) >= 1  # some row binds
    # What ADMM at a loose tolerance hands over: near the optimum, near its multipliers.
    x0 = x_star + rng.normal(scale=1e-4, size=x_star.shape)
    y0 = y_star + rng.normal(scale=1e-4, size=y_star.shape)
    active, x, y, (primal, dual, wrong_sign) = _polish(P, q, A, lower, upper, x0, y0)
    assert active == np.count_nonzero(np.abs(y_star) > 1e-9)
    assert np.abs(x - x_star).max() < 1e-9
    assert np.abs(y - y_star).max() < 1e-8
    assert primal < 1e-10 and dual < 1e-10 and wrong_sign == 0.0


def _wrong_guess(seed: int):
    """A QP, its optimum, and ADMM's multipliers with a slack row seen at its bound."""
    rng = np.random.default_rng(seed)
    P, q, A, lower, upper = random_qp(rng)
    x_star, y_star = exact_qp(P, q, A, lower, upper)
    free = [i for i in range(8, 30) if abs(y_star[i]) < 1e-9 and A[i] @ x_star < upper[i] - 0.05]
    y0 = y_star.copy()
    r = free[0]
    y0[r] = 1.0 + 2.0 * (upper[r] - A[r] @ x_star)  # ADMM "sees" it at its upper bound
    return (P, q, A, lower, upper), x_star, y_star, y0


def test_a_row_guessed_active_that_is_not_is_refused():
    """Forcing a slack row onto its bound needs a multiplier of the wrong sign."""
    problem, x_star, _, y0 = _wrong_guess(3)
    _, x, _, (_, dual, wrong_sign) = _polish(*problem, x_star, y0)
    assert dual < 1e-9  # a stationary point of the wrong equality problem...
    assert wrong_sign > 1e-6  # ...whose multiplier says the row pulls, not pushes
    assert np.abs(x - x_star).max() > 1e-6


def test_an_active_row_missed_is_refused():
    rng = np.random.default_rng(4)
    P, q, A, lower, upper = random_qp(rng)
    x_star, y_star = exact_qp(P, q, A, lower, upper)
    binding = int(np.flatnonzero(np.abs(y_star) > 1e-6)[0])
    y0 = y_star.copy()
    y0[binding] = 0.0
    x0 = x_star.copy()
    # Strictly inside that bound, so the guess leaves the row out.
    x0 -= 1e-3 * np.sign(y_star[binding]) * A[binding] / np.linalg.norm(A[binding])
    _, _, _, (primal, _, _) = _polish(P, q, A, lower, upper, x0, y0)
    assert primal > 1e-6  # the unconstrained step crosses the row it dropped


def test_the_controllers_answers_are_osqps_and_kkt_points(scene, ready):
    """Tick by tick: OSQP's own polish finds the same motion, and ours is a KKT point.

    Our multipliers are checked as a certificate (stationary, of their bounds' signs,
    only on tight rows) rather than against OSQP's: on a degenerate tick two sets of
    multipliers may both be right.
    """
    controller = PsdapfController(scene)
    controller.reset(ready)
    x0 = gripper(scene, ready)

    def hand_at(t: float) -> np.ndarray:
        return x0 + np.array([max(0.3 - 0.8 * t, -0.05), 0.25 - 0.4 * t, 0.05])

    qp = controller.qp
    nv, m = qp.nv, qp.nv + qp.n_ee + qp.n_sep
    reference: OsqpWorkspace | None = None
    compared = active_rows = 0
    for _t, _q, command in run(controller, ready, hand_at, 120):
        if qp.elastic_used or command.fallback is not None:
            continue
        hard = qp._hard
        assert hard is not None and hard._dense_polish and hard.anchor
        if reference is None:
            reference = OsqpWorkspace(
                qp, nv, m, qp._p_mask[:nv, :nv], qp._a_mask[:m, :nv], anchor=True
            )
            assert not reference._dense_polish
        x_osqp, status, _ = reference.solve()
        assert x_osqp is not None, status
        x, y = qp.last_x[:nv], qp.last_dual
        assert np.abs(x_osqp - x).max() < 1e-8
        assert y is not None and y.shape == (m,)
        z = qp.A[:m, :nv] @ x
        lower, upper = qp.lower[:m], qp.upper[:m]
        stationarity = qp.P[:nv, :nv] @ x + qp.q[:nv] + qp.A[:m, :nv].T @ y
        assert np.abs(stationarity).max() < 1e-6
        assert np.all(z <= upper + 1e-7) and np.all(z >= lower - 1e-7)
        assert np.all((y <= 1e-9) | (z >= upper - 1e-7))  # pushing only on a tight row
        assert np.all((y >= -1e-9) | (z <= lower + 1e-7))
        compared += 1
        active_rows += int(np.count_nonzero(np.abs(y) > 1e-9))
    assert compared >= 60 and active_rows > 0  # rows bind, not only the anchor
