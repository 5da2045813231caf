"""DAQP's compact problem: the rows and slacks left out cannot change the minimiser."""

from __future__ import annotations

import daqp
import numpy as np
from _qp_helpers import gripper, observation, solve_from_scratch

from qp_psdapf.qp import PsdapfController
from qp_psdapf.qp.daqp_problem import DaqpProblem
from qp_psdapf.qp.limits import NO_BOUND

NV, N_EE, N_SEP = 3, 2, 5


def _full_daqp(P, q, A, lower, upper, nv, n_sep, elastic):
    """Every row and (elastic) every slack, as the solver passed them before compaction."""
    n = nv + n_sep if elastic else nv
    rows = A.shape[0] if elastic else A.shape[0] - n_sep
    bu = np.concatenate([upper[:nv], np.full(n - nv, NO_BOUND), upper[nv:rows]])
    bl = np.concatenate([lower[:nv], np.zeros(n - nv), lower[nv:rows]])
    x, _, flag, _ = daqp.solve(
        np.ascontiguousarray(P[:n, :n]),
        q[:n].copy(),
        np.ascontiguousarray(A[nv:rows, :n]),
        bu,
        bl,
        np.zeros(bu.shape[0], dtype=np.int32),
    )
    assert flag == 1
    return np.asarray(x)


def _problem(rng):
    """A QP laid out as the controller's: box, end-effector rows, separation rows, slack caps.

    Separation row 0 is violated at rest (h < 0: its slack may be used), row 1 kept at
    rest (cap 0), row 2 not chosen (``NO_BOUND``), row 3 a predicted hand's violated
    row (no cap), row 4 kept at rest.
    """
    nv, k = NV, N_SEP
    nx, m = nv + k, nv + N_EE + 2 * k
    J = rng.normal(size=(nv, nv))
    P = np.zeros((nx, nx))
    P[:nv, :nv] = J @ J.T + 0.1 * np.eye(nv)
    P[nv:, nv:] = 100.0 * np.eye(k)
    q = np.concatenate([rng.normal(size=nv), np.full(k, 1e4)])
    A = np.zeros((m, nx))
    A[:nv, :nv] = np.eye(nv)
    A[nv : nv + N_EE, :nv] = rng.normal(size=(N_EE, nv))
    r0 = nv + N_EE
    G = rng.normal(size=(k, nv))
    G[2] = 0.0
    A[r0 : r0 + k, :nv] = G
    A[r0 : r0 + k, nv:] = -np.eye(k)
    A[r0 + k :, nv:] = np.eye(k)
    lower = np.full(m, -NO_BOUND)
    upper = np.full(m, NO_BOUND)
    lower[:nv], upper[:nv] = -0.5, 0.5
    upper[nv : nv + N_EE] = 0.3
    h = np.array([-0.05, 0.02, NO_BOUND, -0.1, 0.04])
    upper[r0 : r0 + k] = h
    lower[r0 + k :] = 0.0
    upper[r0 + k :] = np.maximum(-h, 0.0)
    upper[r0 + k + 3] = NO_BOUND  # a predicted row's slack has no cap
    return P, q, A, lower, upper


def test_compact_problem_keeps_only_rows_that_bind_and_slacks_that_can_be_nonzero():
    P, q, A, lower, upper = _problem(np.random.default_rng(0))
    compact = DaqpProblem(NV, N_EE, N_SEP)
    compact.write(P, q, A, lower, upper, elastic=True)
    H, f, C, bu, bl, sense = compact.arguments
    np.testing.assert_array_equal(f[NV:], 1e4)
    # The slacks of rows 0 and 3 (h < 0); the end-effector rows and rows 0, 1, 3, 4.
    assert compact.n == NV + 2 and H.shape == (NV + 2, NV + 2)
    assert compact.m == N_EE + 4 and C.shape == (N_EE + 4, NV + 2)
    assert bu.shape == bl.shape == sense.shape == (NV + 2 + N_EE + 4,)
    np.testing.assert_array_equal(bl[NV : NV + 2], 0.0)
    assert bu[NV] == 0.05 and bu[NV + 1] == NO_BOUND
    # The hard problem: no slacks; the row not chosen is left out.
    compact.write(P, q, A, lower, upper, elastic=False)
    H, _, C, _, _, _ = compact.arguments
    assert compact.n == NV and compact.m == N_EE + 4 and C.shape == (N_EE + 4, NV)


def test_compact_problem_has_the_full_problems_minimiser():
    rng = np.random.default_rng(1)
    compact = DaqpProblem(NV, N_EE, N_SEP)
    for _ in range(200):
        P, q, A, lower, upper = _problem(rng)
        for elastic in (True, False):
            if not elastic:
                # The hard problem must be feasible: keep every row at rest.
                r0 = NV + N_EE
                upper[r0 : r0 + N_SEP] = np.where(
                    upper[r0 : r0 + N_SEP] < 0.0, 0.01, upper[r0 : r0 + N_SEP]
                )
            compact.write(P, q, A, lower, upper, elastic)
            H, f, C, bu, bl, sense = compact.arguments
            x, _, flag, _ = daqp.solve(H, f, C, bu, bl, sense)
            assert flag == 1
            x = compact.expand(np.asarray(x))
            assert x.shape == ((NV + N_SEP,) if elastic else (NV,))
            full = _full_daqp(P, q, A, lower, upper, NV, N_SEP, elastic)
            np.testing.assert_allclose(x, full, rtol=0.0, atol=1e-8)


def test_elastic_ticks_solved_compact_match_another_solver_on_the_whole_problem(scene, ready):
    """A hand inside the protective distance: each elastic tick's DAQP answer on the
    compact problem is the minimiser of the whole elastic QP (OSQP, tight, from scratch)."""
    controller = PsdapfController(scene)
    controller.reset(ready)
    hand = gripper(scene, ready) + np.array([0.0, 0.0, 0.09])
    q = ready
    compared = 0
    for k in range(1, 25):
        command = controller.step(observation(k * 0.01, q, hand))
        assert command.fallback is None
        qp = controller.qp
        if qp.elastic_used:
            reference = solve_from_scratch(qp.problem(), "osqp")
            np.testing.assert_allclose(qp.last_x, reference, rtol=0.0, atol=1e-6)
            assert qp.daqp_problem.n < qp.nx  # the slacks capped at zero were left out
            compared += 1
        q = command.q_target
    assert compared >= 5


def test_daqp_multipliers_name_only_rows_at_their_bound(scene, ready):
    """With DAQP the active constraints come from its multipliers; each row they name is
    within 1e-6 of its bound at the solution (complementary slackness), and the hand's
    separation row is among them while it pushes the arm."""
    from qp_psdapf.qp import ControllerConfig, SolverSettings
    from qp_psdapf.qp.active_constraints import active_constraints

    controller = PsdapfController(scene, ControllerConfig(solver=SolverSettings(solver="daqp")))
    controller.reset(ready)
    dofs = [f"joint:{scene.joint(int(scene.dof_jntid[i])).name}" for i in range(scene.nv)]
    hand = gripper(scene, ready) + np.array([0.0, 0.0, 0.12])
    q = ready
    named = set()
    for k in range(1, 25):
        command = controller.step(observation(k * 0.01, q, hand))
        qp = controller.qp
        assert qp.last_dual is not None
        dual_names = command.active_constraints
        qp.last_dual = None  # the primal test: rows within 1e-6 of their bound
        tight = active_constraints(qp, command.dq, qp.last_x[qp.nv :], controller.config.dt, dofs)
        assert set(dual_names) <= set(tight), (k, dual_names, tight)
        named.update(dual_names)
        q = command.q_target
    assert any(name.startswith("separation:") for name in named), named


def test_a_degenerate_elastic_tick_that_daqp_takes_for_infeasible_is_solved_on_the_retry():
    """An elastic QP recorded from a strike (2026-12-23): standing still with every slack
    at its cap is feasible, but it is a degenerate vertex and DAQP at its default primal
    tolerance reports the problem infeasible. The retry solves it, within its tolerance,
    at an objective no worse than an interior-point solver's on the whole problem."""

    import _degenerate_elastic as recorded

    from qp_psdapf.qp.dense_problem import as_qpsolvers_problem

    nv, n_ee, n_sep = recorded.NV, recorded.N_EE, recorded.N_SEP
    nx, m = nv + n_sep, nv + n_ee + 2 * n_sep
    P = np.reshape(recorded.P, (nx, nx))
    q = np.array(recorded.Q)
    A = np.reshape(recorded.A, (m, nx))
    lower, upper = np.array(recorded.LOWER), np.array(recorded.UPPER)
    compact = DaqpProblem(nv, n_ee, n_sep)
    compact.write(P, q, A, lower, upper, elastic=True)
    H, f, C, bu, bl, sense = compact.arguments
    first_flag = daqp.solve(H, f, C, bu, bl, sense)[2]
    answer = compact.solve(retry_primal_tol=1e-5)
    assert answer.retried == (first_flag < 1)
    assert answer.x is not None and answer.status == "solved"
    problem = as_qpsolvers_problem(P, q, A, lower, upper, nv, n_ee, n_sep, True)
    x = answer.x
    assert np.max(problem.G @ x - problem.h) <= 1e-5
    assert np.all(x >= problem.lb - 1e-5) and np.all(x <= problem.ub + 1e-5)
    _assert_no_worse_than_clarabel(problem, x)


def _cornered_problem():
    """The recorded cornered arm's elastic QP (``_cornered_elastic``) in the controller's layout."""
    import _cornered_elastic as recorded

    nv, k = recorded.NV, recorded.N_SEP
    nx, m = nv + k, nv + 2 * k
    P = np.zeros((nx, nx))
    P[:nv, :nv] = np.reshape(recorded.P_JOINTS, (nv, nv))
    P[nv:, nv:] = recorded.SLACK_QUADRATIC * np.eye(k)
    A = np.zeros((m, nx))
    A[:nv, :nv] = np.eye(nv)
    A[nv : nv + k, :nv] = np.reshape(recorded.G, (k, nv))
    A[nv : nv + k, nv:] = -np.eye(k)
    A[nv + k :, nv:] = np.eye(k)
    lower = np.concatenate([recorded.BOX_LOWER, np.full(k, -NO_BOUND), np.zeros(k)])
    upper = np.concatenate([recorded.BOX_UPPER, recorded.H, recorded.CAPS])
    return P, np.array(recorded.Q), A, lower, upper, nv, k


def test_an_elastic_tick_daqp_fails_twice_is_solved_with_its_caps_raised():
    """A cornered arm (2026-12-25): every row and every cap binds at standing still, 26
    constraints on 21 variables, and DAQP fails at 1e-6 and 1e-5. The third try raises
    each cap by the retry tolerance: solved, no row closing by more than it, at an
    objective no worse than an interior-point solver's on the recorded problem."""

    from qp_psdapf.qp.dense_problem import as_qpsolvers_problem

    P, q, A, lower, upper, nv, k = _cornered_problem()
    tolerance = 1e-5
    compact = DaqpProblem(nv, 0, k)
    compact.write(P, q, A, lower, upper, elastic=True)
    assert (compact.n, compact.m) == (nv + k, k)
    arguments = compact.arguments
    flags = [daqp.solve(*arguments)[2], daqp.solve(*arguments, primal_tol=tolerance)[2]]
    answer = compact.solve(retry_primal_tol=tolerance)
    assert answer.x is not None and answer.status == "solved"
    assert answer.retried == (flags[0] < 1)
    dq, slack = answer.x[:nv], answer.x[nv:]
    G, h = A[nv : nv + k, :nv], upper[nv : nv + k]
    assert np.max(G @ dq) <= tolerance + 1e-9  # no gap closes by more than the tolerance
    assert np.max(G @ dq - slack - h) <= 1e-9
    assert np.all(slack >= -1e-9) and np.all(slack <= upper[nv + k :] + tolerance + 1e-9)
    assert np.all(dq >= lower[:nv] - 1e-9) and np.all(dq <= upper[:nv] + 1e-9)
    problem = as_qpsolvers_problem(P, q, A, lower, upper, nv, 0, k, True)
    _assert_no_worse_than_clarabel(problem, answer.x)


def _assert_no_worse_than_clarabel(problem, x):
    """``x``'s objective is no worse than an interior-point solver's on ``problem``."""
    import warnings

    import qpsolvers

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reference = qpsolvers.solve_problem(problem, solver="clarabel")
    assert reference.found

    def objective(v):
        return 0.5 * v @ problem.P @ v + problem.q @ v

    assert objective(x) <= objective(reference.x) + 1e-6 * abs(objective(reference.x))
