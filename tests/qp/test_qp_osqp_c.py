"""OSQP through its C API (osqp_c, osqp_tick): OSQP's own answers, to the bit."""

from __future__ import annotations

import gc

import numpy as np
import osqp
import pytest
import scipy.sparse as sp
from _qp_helpers import gripper, observation

from qp_psdapf import SolverError
from qp_psdapf.qp import PsdapfController
from qp_psdapf.qp import osqp_workspace as workspace_module
from qp_psdapf.qp.active_set_polish import PolishWork
from qp_psdapf.qp.osqp_c import CSolver, Solver, c_api
from qp_psdapf.qp.osqp_state import osqp_state
from qp_psdapf.qp.osqp_tick import LOADED, REFUSED, load_and_solve
from qp_psdapf.qp.osqp_workspace import OsqpWorkspace


def _problem(rng: np.random.Generator, n: int = 6, m: int = 9):
    """A random strictly convex QP with a box and some general rows."""
    root = rng.normal(size=(n, n))
    P = root @ root.T + 0.1 * np.eye(n)
    A = np.vstack([np.eye(n), rng.normal(size=(m - n, n))])
    lower = np.concatenate([-rng.uniform(0.1, 1.0, n), np.full(m - n, -1e30)])
    upper = np.concatenate([rng.uniform(0.1, 1.0, n), rng.uniform(-0.2, 0.5, m - n)])
    return P, rng.normal(size=n), A, lower, upper


def _both(P, q, A, lower, upper, **settings):
    """The Python bindings' solver and the C one, set up alike."""
    reference = osqp.OSQP()
    P_csc, A_csc = sp.csc_matrix(np.triu(P)), sp.csc_matrix(A)
    reference.setup(P=P_csc, q=q, A=A_csc, l=lower, u=upper, verbose=False, **settings)
    c = CSolver(P_csc, q, A_csc, lower, upper, reference.settings, rho=settings.get("rho"))
    return reference, c, P_csc, A_csc


def _c_solve(c: CSolver, n: int, m: int, load_from=None):
    """One load_and_solve without dense polishing; ``load_from`` = (P, A, q, l, u) images."""
    work = PolishWork(n, m)
    if load_from is None:
        args = (False, np.zeros((n, n)), np.zeros((m, n)), np.zeros(n), np.zeros(m), np.zeros(m))
        p_flat = a_flat = np.zeros(0, dtype=np.intp)
        px = ax = np.zeros(0)
        q_in, lower_in, upper_in = np.zeros(n), np.zeros(m), np.zeros(m)
    else:
        P, A, q, lower, upper = load_from
        P_csc, A_csc = sp.csc_matrix(np.triu(P)), sp.csc_matrix(A)
        p_flat = _flat(P_csc, n)
        a_flat = _flat(A_csc, n)
        px, ax = np.zeros(len(p_flat)), np.zeros(len(a_flat))
        q_in, lower_in, upper_in = np.zeros(n), np.zeros(m), np.zeros(m)
        args = (True, P, A, q, lower, upper)
    state = osqp_state(
        c.address, *args[1:], p_flat, a_flat, px, ax, q_in, lower_in, upper_in, n, m,
        c.x, c.y, c.info_ints, c.info_floats, False, work.matrices, work.vectors, work.indices,
        1e-9, np.array([-1, 0], dtype=np.intp), np.zeros(n), np.zeros(m),
    )  # fmt: skip
    answer = np.full(n + m, np.nan)
    return (*load_and_solve(state, args[0], False, answer), answer[:n], answer[n:])


def _flat(matrix: sp.csc_matrix, columns: int) -> np.ndarray:
    cols = np.repeat(np.arange(matrix.shape[1]), np.diff(matrix.indptr))
    return (matrix.indices * columns + cols).astype(np.intp)


def test_the_c_api_is_usable_with_the_installed_osqp():
    library, reason = c_api()
    assert library is not None, reason


@pytest.mark.parametrize("settings", [{}, {"rho": 0.3, "alpha": 1.4, "polishing": True}])
def test_c_solver_takes_every_setting_the_bindings_have(settings):
    P, q, A, lower, upper = _problem(np.random.default_rng(0))
    reference, c, _, _ = _both(P, q, A, lower, upper, eps_abs=1e-7, max_iter=321, **settings)
    mine = Solver.from_address(c.address).settings.contents
    theirs = reference.settings
    for name in dir(theirs):
        if not name.startswith("_"):
            assert float(getattr(mine, name)) == float(getattr(theirs, name)), name
    assert mine.max_iter == 321 and mine.eps_abs == 1e-7


def test_c_solves_are_the_bindings_solves_bit_for_bit():
    """The same data updates, solves, warm starts and setting changes, through both."""
    rng = np.random.default_rng(7)
    P, q, A, lower, upper = _problem(rng)
    n, m = A.shape[1], A.shape[0]
    reference, c, _, _ = _both(P, q, A, lower, upper, eps_abs=1e-4, eps_rel=1e-4)
    for step in range(12):
        if step == 6:  # tighter tolerances, as a refinement asks for
            reference.update_settings(eps_abs=1e-9, eps_rel=1e-9)
            c.update_settings({"eps_abs": 1e-9, "eps_rel": 1e-9})
        if step == 9:  # a warm start from elsewhere (an exact answer found by DAQP)
            start_x, start_y = rng.normal(size=n), rng.normal(size=m)
            reference.warm_start(x=start_x, y=start_y)
            c.warm_start(start_x, start_y)
        if step:
            P2, q2, A2, lower2, upper2 = _problem(rng)
            A2 = np.where(A != 0.0, A2 + rng.uniform(0.5, 1.0, A.shape), 0.0)  # same pattern
            P_new = sp.csc_matrix(np.triu(P2))
            reference.update(q=q2, l=lower2, u=upper2, Px=P_new.data, Ax=sp.csc_matrix(A2).data)
            code, status, iterations, _, x, y = _c_solve(c, n, m, (P2, A2, q2, lower2, upper2))
        else:
            code, status, iterations, _, x, y = _c_solve(c, n, m)
        result = reference.solve(raise_error=False)
        assert code == LOADED
        assert status == result.info.status_val and iterations == result.info.iter
        assert c.status(status) == result.info.status
        np.testing.assert_array_equal(x, result.x)
        np.testing.assert_array_equal(y, result.y)


def test_a_refused_update_is_reported_and_solves_nothing():
    P, q, A, lower, upper = _problem(np.random.default_rng(3))
    n, m = A.shape[1], A.shape[0]
    _, c, _, _ = _both(P, q, A, lower, upper)
    bad_lower = lower.copy()
    bad_lower[0] = upper[0] + 1.0
    code, *_ = _c_solve(c, n, m, (P, A, q, bad_lower, upper))
    assert code == REFUSED
    code, status, *_ = _c_solve(c, n, m, (P, A, q, lower, upper))
    assert code == LOADED and status == 1


def test_the_status_text_is_osqps_for_each_status():
    P, q, A, lower, upper = _problem(np.random.default_rng(5))
    reference, c, _, _ = _both(P, q, A, lower, upper, max_iter=2, check_termination=1)
    _, status, *_ = _c_solve(c, A.shape[1], A.shape[0])
    result = reference.solve(raise_error=False)
    assert status == result.info.status_val == osqp.SolverStatus.OSQP_MAX_ITER_REACHED
    assert c.status(status) == result.info.status == "maximum iterations reached"


def test_a_c_solver_is_freed_with_its_object():
    P, q, A, lower, upper = _problem(np.random.default_rng(1))
    _, c, _, _ = _both(P, q, A, lower, upper)
    finalizer = c.finalizer
    assert finalizer.alive
    del c
    gc.collect()
    assert not finalizer.alive  # osqp_cleanup ran


@pytest.mark.parametrize("fault", ["no C API", "setup fails"])
def test_without_the_c_api_the_controller_answers_the_same(scene, ready, monkeypatch, fault):
    """The Python bindings solve when this osqp's C types are not the known ones, or
    when the C setup fails where the bindings' did not: the same answers."""
    hand = gripper(scene, ready) + np.array([0.3, 0.05, 0.0])
    answers = []
    for available in (True, False):
        if not available and fault == "no C API":
            monkeypatch.setattr(workspace_module, "c_api", lambda: (None, "a test says so"))
        if not available and fault == "setup fails":

            def failing(*args: object, **kwargs: object) -> None:
                raise SolverError("a test says so")

            monkeypatch.setattr(workspace_module, "CSolver", failing)
        controller = PsdapfController(scene)
        controller.reset(ready)
        hard = controller.qp._hard
        assert isinstance(hard, OsqpWorkspace)
        assert (hard.c_solver is not None) == available
        if not available:
            assert hard.c_api_unavailable == "a test says so" and hard.solver is not None
        q, dqs = ready.copy(), []
        for k in range(60):
            t = 0.01 * k
            command = controller.step(observation(t, q, hand - np.array([0.006 * k, 0, 0])))
            q = command.q_target
            dqs.append(command.dq)
        answers.append(np.array(dqs))
    np.testing.assert_array_equal(answers[0], answers[1])


def test_the_c_api_is_refused_when_its_answer_differs_from_the_bindings(monkeypatch):
    """Information read at the wrong offsets (a future osqp's layout) is caught at load."""
    from qp_psdapf.qp import osqp_c

    monkeypatch.setattr(osqp_c, "ITER", osqp_c.ITER + 1)  # reads rho_updates instead
    assert "iter" in osqp_c._disagreement_with_bindings()
    monkeypatch.undo()
    assert osqp_c._disagreement_with_bindings() == ""


def test_the_c_api_is_refused_when_llvm_cannot_load_the_library(monkeypatch):
    import llvmlite.binding as llvm

    from qp_psdapf.qp import osqp_c

    def refuse(path: str) -> None:
        raise RuntimeError(f"cannot load {path}")

    monkeypatch.setattr(llvm, "load_library_permanently", refuse)
    osqp_c.c_api.cache_clear()
    try:
        library, reason = osqp_c.c_api()
        assert library is None and "LLVM does not load" in reason
    finally:
        monkeypatch.undo()
        osqp_c.c_api.cache_clear()
    assert osqp_c.c_api()[0] is not None
