r"""A tick of a persistent OSQP workspace in one compiled call.

:func:`load_and_solve` reads this tick's values out of the QP's dense images
(:func:`gather`), hands them to OSQP
(``osqp_update_data_vec``, ``osqp_update_data_mat``), runs ``osqp_solve`` and polishes
the answer on the dense problem (:func:`~qp_psdapf.qp.active_set_polish.polish`),
calling OSQP's C API by symbol (:mod:`~qp_psdapf.qp.osqp_c`): the same calls, in the
same order, as the Python bindings made, without Python between them.

**The active set kept.** From one tick to the next the rows that bind rarely change.
Before ADMM, the active set of the last certified answer (or of an answer found
elsewhere, DAQP's: :meth:`~.osqp_workspace.OsqpWorkspace.warm_start`) is tried on this
tick's problem (:func:`~qp_psdapf.qp.kept_set.answer_on_kept_set`): when its
equality problem's answer is a KKT point, it is the optimum (the QP is convex), and
OSQP does not run. Otherwise OSQP solves as above, warm-started from the last kept
answer when there was one since its last run. (The controller's assembly tries the
set in its own call, on the workspace's :class:`~qp_psdapf.qp.kept_set.KeptSet`: a
set that failed there is dropped, not tried again here.) On the benchmark's stream the kept set
answered 2788 of 2802 hard ticks, the answers the same to the bit as OSQP's every tick.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from . import osqp_c
from .active_set_polish import X, Y, is_kkt_point, polish
from .kept_set import KEPT_SIZE, WARM_PENDING, answer_on_kept_set

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: Codes of :func:`load_and_solve`'s first answer: OSQP solved this tick's values; it
#: refused them; the active set kept gave the optimum (OSQP did not run).
LOADED, REFUSED, KEPT = 0, 1, 2
#: OSQP's status value for a solved problem.
OSQP_SOLVED = 1

_STATUS_VAL, _STATUS_POLISH, _ITER = osqp_c.STATUS_VAL, osqp_c.STATUS_POLISH, osqp_c.ITER
_PRIM_RES, _DUAL_RES = osqp_c.PRIM_RES, osqp_c.DUAL_RES
_update_data_vec: Any = osqp_c.update_data_vec
_update_data_mat: Any = osqp_c.update_data_mat
_solve: Any = osqp_c.solve
_warm_start: Any = osqp_c.warm_start


@numba.njit(cache=True)
def gather(
    p_dense: FloatArray,
    a_dense: FloatArray,
    q: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    p_flat: npt.NDArray[np.intp],
    a_flat: npt.NDArray[np.intp],
    px: FloatArray,
    ax: FloatArray,
    q_out: FloatArray,
    lower_out: FloatArray,
    upper_out: FloatArray,
    n: int,
    m: int,
) -> None:
    """The stored entries of the dense ``P``, ``A`` (flat) and the first ``n``/``m`` of the vectors.

    ``px[i] = p_dense[p_flat[i]]`` (likewise ``ax``); entries past ``p_flat``'s length
    (the anchor's) are left as they are.
    """
    for i in range(p_flat.shape[0]):
        px[i] = p_dense[p_flat[i]]
    for i in range(a_flat.shape[0]):
        ax[i] = a_dense[a_flat[i]]
    for i in range(n):
        q_out[i] = q[i]
    for i in range(m):
        lower_out[i] = lower[i]
        upper_out[i] = upper[i]


@numba.njit(cache=True)
def load_and_solve(
    s: Any, load: bool, keep: bool, answer: FloatArray
) -> tuple[int, int, int, bool]:
    r"""Load (when ``load``), solve, polish: ``(code, status, iterations, exact)``.

    With ``keep``, a load first tries the active set kept (module docstring).

    Args:
        s: The workspace's :class:`~qp_psdapf.qp.osqp_state.OsqpState`, whose fields are:
            ``solver``, the ``OSQPSolver`` address
            (:attr:`~qp_psdapf.qp.osqp_c.CSolver.address`); ``P``, ``A``, ``q``,
            ``lower``, ``upper``, the QP's dense images (C-ordered); ``p_flat``,
            ``a_flat``, the flat positions in ``P`` and ``A`` of OSQP's stored entries
            (:func:`gather`); ``px``, ``ax``, OSQP's values of P and A (written);
            ``q_in``, ``lower_in``, ``upper_in``, the first ``n`` of ``q`` and the first
            ``m`` of the bounds (written; an anchor's entry behind them kept); ``n``,
            ``m``, the workspace's unknowns and rows (its anchor not counted);
            ``x_osqp``, ``y_osqp``, views of OSQP's solution and multipliers;
            ``info_ints``, ``info_floats``, OSQP's information as 32-bit integers and as
            doubles; ``polish_here``, whether to polish on the dense problem (else OSQP
            polished, or did not); ``matrices``, ``vectors``, ``indices``, the
            :class:`~qp_psdapf.qp.active_set_polish.PolishWork`; ``kkt_tolerance``, the
            residuals under which an answer is a KKT point; ``kept``, (2,) integers,
            entries ``KEPT_SIZE`` and ``WARM_PENDING`` (updated); ``warm_x``, ``warm_y``,
            OSQP's warm start when ``WARM_PENDING``: the kept answer (written) and the
            anchor's entry behind it.
        load: Whether to read this tick's values in first (not for a refinement,
            which goes on from the last solve).
        keep: Whether a load tries the active set kept first (with ``polish_here``).
        answer: Written (but when refused), (n + m,): the answer ``x`` then ``y``,
            polished when it could be. The caller makes it: an array a compiled call
            returns carries a dtype numba unpickles each time (about 0.5 µs an array).

    Returns:
        ``code`` :data:`REFUSED` when OSQP refused the data (it keeps the last tick's:
        nothing is solved), :data:`KEPT` when the active set kept gave the optimum (0
        iterations, status solved); OSQP's status value and iterations; whether the
        answer is a KKT point.
    """
    if load and keep and s.polish_here and answer_on_kept_set(s, answer):
        return KEPT, OSQP_SOLVED, 0, True
    P, A, q, lower, upper, n, m = s.P, s.A, s.q, s.lower, s.upper, s.n, s.m
    matrices, vectors, indices, kept = s.matrices, s.vectors, s.indices, s.kept
    kept[KEPT_SIZE] = -1
    solver, px, ax = s.solver, s.px, s.ax
    if load:
        q_in, lower_in, upper_in = s.q_in, s.lower_in, s.upper_in
        gather(P.reshape(P.size), A.reshape(A.size), q, lower, upper, s.p_flat, s.a_flat,
               px, ax, q_in, lower_in, upper_in, n, m)  # fmt: skip
        if _update_data_vec(solver, q_in.ctypes.data, lower_in.ctypes.data, upper_in.ctypes.data):
            return REFUSED, 0, 0, False
        if _update_data_mat(solver, px.ctypes.data, 0, px.shape[0], ax.ctypes.data, 0, ax.shape[0]):
            return REFUSED, 0, 0, False
        if kept[WARM_PENDING]:
            _warm_start(solver, s.warm_x.ctypes.data, s.warm_y.ctypes.data)
            kept[WARM_PENDING] = 0
    _solve(solver)
    info_ints, info_floats = s.info_ints, s.info_floats
    status = info_ints[_STATUS_VAL]
    iterations = info_ints[_ITER]
    solved = status in (1, 2)  # OSQP_SOLVED, OSQP_SOLVED_INACCURATE
    x_osqp, y_osqp, tolerance = s.x_osqp, s.y_osqp, s.kkt_tolerance
    if not s.polish_here:
        exact = (
            info_ints[_STATUS_POLISH] == 1
            and info_floats[_PRIM_RES] <= tolerance
            and info_floats[_DUAL_RES] <= tolerance
        )
        answer[:n], answer[n : n + m] = x_osqp[:n], y_osqp[:m]
        return LOADED, status, iterations, exact
    if solved:
        active = polish(P, q, A, lower, upper, x_osqp, y_osqp, n, m, matrices, vectors, indices)
        if is_kkt_point(active, vectors, tolerance):
            kept[KEPT_SIZE] = active
            answer[:n], answer[n : n + m] = vectors[X, :n], vectors[Y, :m]
            return LOADED, status, iterations, True
    answer[:n], answer[n : n + m] = x_osqp[:n], y_osqp[:m]
    return LOADED, status, iterations, False


__all__ = ["KEPT", "KEPT_SIZE", "LOADED", "REFUSED", "WARM_PENDING", "gather", "load_and_solve"]
