r"""A tick of a persistent OSQP workspace in one compiled call.

:func:`load_and_solve` reads this tick's values out of the QP's dense images
(:func:`gather`), hands them to OSQP
(``osqp_update_data_vec``, ``osqp_update_data_mat``), runs ``osqp_solve`` and polishes
the answer on the dense problem (:func:`~qp_psdapf.qp.active_set_polish.polish`),
calling OSQP's C API by symbol (:mod:`~qp_psdapf.qp.osqp_c`): the same calls, in the
same order, as the Python bindings made, without Python between them.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from . import osqp_c
from .active_set_polish import X, Y, is_kkt_point, polish

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: Codes of :func:`load_and_solve`'s first answer.
LOADED, REFUSED = 0, 1

_STATUS_VAL, _STATUS_POLISH, _ITER = osqp_c.STATUS_VAL, osqp_c.STATUS_POLISH, osqp_c.ITER
_PRIM_RES, _DUAL_RES = osqp_c.PRIM_RES, osqp_c.DUAL_RES
_update_data_vec: Any = osqp_c.update_data_vec
_update_data_mat: Any = osqp_c.update_data_mat
_solve: Any = osqp_c.solve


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
    load: bool,
    solver: int,
    P: FloatArray,
    A: FloatArray,
    q: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    p_flat: IntArray,
    a_flat: IntArray,
    px: FloatArray,
    ax: FloatArray,
    q_in: FloatArray,
    lower_in: FloatArray,
    upper_in: FloatArray,
    n: int,
    m: int,
    x_osqp: FloatArray,
    y_osqp: FloatArray,
    info_ints: npt.NDArray[np.int32],
    info_floats: FloatArray,
    polish_here: bool,
    matrices: FloatArray,
    vectors: FloatArray,
    indices: IntArray,
    kkt_tolerance: float,
) -> tuple[int, int, int, bool, FloatArray, FloatArray]:
    r"""Load (when ``load``), solve, polish: ``(code, status, iterations, exact, x, y)``.

    Args:
        load: Whether to read this tick's values in first (not for a refinement,
            which goes on from the last solve).
        solver: The ``OSQPSolver`` address (:attr:`~qp_psdapf.qp.osqp_c.CSolver.address`).
        P: The QP's dense cost matrix (C-ordered, as are the others).
        A: Its dense constraint matrix.
        q: Its linear cost.
        lower: Its rows' lower bounds.
        upper: Its rows' upper bounds.
        p_flat: Flat positions in ``P`` of OSQP's stored entries of P (:func:`gather`).
        a_flat: Likewise in ``A``.
        px: OSQP's values of P, written.
        ax: OSQP's values of A, written.
        q_in: The first ``n`` of ``q``, written (an anchor's entry behind them kept).
        lower_in: The first ``m`` of ``lower``, written.
        upper_in: The first ``m`` of ``upper``, written.
        n: The workspace's unknowns (its anchor not counted).
        m: Its rows (likewise).
        x_osqp: A view of OSQP's primal solution.
        y_osqp: A view of OSQP's multipliers.
        info_ints: OSQP's information as 32-bit integers.
        info_floats: OSQP's information as doubles.
        polish_here: Polish on the dense problem (else OSQP polished, or did not).
        matrices: :attr:`~qp_psdapf.qp.active_set_polish.PolishWork.matrices`.
        vectors: :attr:`~qp_psdapf.qp.active_set_polish.PolishWork.vectors`.
        indices: :attr:`~qp_psdapf.qp.active_set_polish.PolishWork.indices`.
        kkt_tolerance: The residuals under which an answer is a KKT point.

    Returns:
        ``code`` :data:`REFUSED` when OSQP refused the data (it keeps the last tick's:
        nothing is solved); OSQP's status value and iterations; whether the answer is
        a KKT point; copies of the answer ``(x, y)``, polished when it could be.
    """
    empty = np.zeros(0)
    if load:
        gather(P.reshape(P.size), A.reshape(A.size), q, lower, upper, p_flat, a_flat,
               px, ax, q_in, lower_in, upper_in, n, m)  # fmt: skip
        if _update_data_vec(solver, q_in.ctypes.data, lower_in.ctypes.data, upper_in.ctypes.data):
            return REFUSED, 0, 0, False, empty, empty
        if _update_data_mat(solver, px.ctypes.data, 0, px.shape[0], ax.ctypes.data, 0, ax.shape[0]):
            return REFUSED, 0, 0, False, empty, empty
    _solve(solver)
    status = info_ints[_STATUS_VAL]
    iterations = info_ints[_ITER]
    solved = status in (1, 2)  # OSQP_SOLVED, OSQP_SOLVED_INACCURATE
    if not polish_here:
        exact = (
            info_ints[_STATUS_POLISH] == 1
            and info_floats[_PRIM_RES] <= kkt_tolerance
            and info_floats[_DUAL_RES] <= kkt_tolerance
        )
        return LOADED, status, iterations, exact, x_osqp.copy(), y_osqp.copy()
    if solved:
        active = polish(P, q, A, lower, upper, x_osqp, y_osqp, n, m, matrices, vectors, indices)
        if is_kkt_point(active, vectors, kkt_tolerance):
            return LOADED, status, iterations, True, vectors[X, :n].copy(), vectors[Y, :m].copy()
    return LOADED, status, iterations, False, x_osqp.copy(), y_osqp.copy()


__all__ = ["LOADED", "REFUSED", "gather", "load_and_solve"]
