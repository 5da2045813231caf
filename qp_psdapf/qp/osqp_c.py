r"""OSQP's C API, reached from compiled code with no Python in between.

The ``osqp`` wheel's extension module exports OSQP's C functions (``osqp_setup``,
``osqp_update_data_vec``, ``osqp_update_data_mat``, ``osqp_solve``, ...). A
:class:`CSolver` sets one up through :mod:`ctypes` (once, at construction) and hands
out its address, so that a numba kernel (:mod:`~qp_psdapf.qp.osqp_tick`) can update
and solve it by symbol (numba ``ExternalFunction``; the cached kernel resolves the
symbols when it is loaded). The solution and the solver's information are read
through numpy views of OSQP's own memory; the offsets here are constants of the
numba-compiled kernels that read them.

Every call is OSQP's own code on the same data as through its Python bindings, so the
answers are the same to the bit (tested). The C types are those of
``osqp/codegen/codegen_src/inc/public/osqp_api_types.h`` (osqp 1.x): they are
checked when the library is loaded (the settings' layout against the Python
bindings' defaults, the integer and float types against the build's), and when they
do not match, :func:`c_api` says why and the workspace keeps the Python bindings.
"""

from __future__ import annotations

import ctypes
import functools
import weakref
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
from numba import types

from ..core.exceptions import SolverError

FloatArray = npt.NDArray[np.float64]

_INT = ctypes.c_int32
_FLOAT = ctypes.c_double
_FLOAT_P = ctypes.POINTER(_FLOAT)
_INT_P = ctypes.POINTER(_INT)


class CscMatrix(ctypes.Structure):
    """``OSQPCscMatrix``."""

    _fields_ = [
        ("m", _INT), ("n", _INT), ("p", _INT_P), ("i", _INT_P), ("x", _FLOAT_P),
        ("nzmax", _INT), ("nz", _INT), ("owned", _INT),
    ]  # fmt: skip


class Settings(ctypes.Structure):
    """``OSQPSettings`` (not packed; checked at load)."""

    _fields_ = [
        ("device", _INT), ("linsys_solver", _INT), ("allocate_solution", _INT),
        ("verbose", _INT), ("profiler_level", _INT), ("warm_starting", _INT),
        ("scaling", _INT), ("polishing", _INT),
        ("rho", _FLOAT), ("rho_is_vec", _INT), ("sigma", _FLOAT), ("alpha", _FLOAT),
        ("cg_max_iter", _INT), ("cg_tol_reduction", _INT), ("cg_tol_fraction", _FLOAT),
        ("cg_precond", _INT),
        ("adaptive_rho", _INT), ("adaptive_rho_interval", _INT),
        ("adaptive_rho_fraction", _FLOAT), ("adaptive_rho_tolerance", _FLOAT),
        ("max_iter", _INT), ("eps_abs", _FLOAT), ("eps_rel", _FLOAT),
        ("eps_prim_inf", _FLOAT), ("eps_dual_inf", _FLOAT), ("scaled_termination", _INT),
        ("check_termination", _INT), ("check_dualgap", _INT), ("time_limit", _FLOAT),
        ("delta", _FLOAT), ("polish_refine_iter", _INT),
        ("_spare", ctypes.c_char * 256),  # room, should a build's struct be longer
    ]  # fmt: skip


class Info(ctypes.Structure):
    """``OSQPInfo``."""

    _fields_ = [
        ("status", ctypes.c_char * 32), ("status_val", _INT), ("status_polish", _INT),
        ("obj_val", _FLOAT), ("dual_obj_val", _FLOAT), ("prim_res", _FLOAT),
        ("dual_res", _FLOAT), ("duality_gap", _FLOAT), ("iter", _INT), ("rho_updates", _INT),
        ("rho_estimate", _FLOAT), ("setup_time", _FLOAT), ("solve_time", _FLOAT),
        ("update_time", _FLOAT), ("polish_time", _FLOAT), ("run_time", _FLOAT),
        ("primdual_int", _FLOAT), ("rel_kkt_error", _FLOAT),
    ]  # fmt: skip


class Solution(ctypes.Structure):
    """``OSQPSolution``."""

    _fields_ = [("x", _FLOAT_P), ("y", _FLOAT_P), ("prim_inf_cert", _FLOAT_P),
                ("dual_inf_cert", _FLOAT_P)]  # fmt: skip


class Solver(ctypes.Structure):
    """``OSQPSolver``."""

    _fields_ = [
        ("settings", ctypes.POINTER(Settings)), ("solution", ctypes.POINTER(Solution)),
        ("info", ctypes.POINTER(Info)), ("work", ctypes.c_void_p),
    ]  # fmt: skip


#: Where the kernels read the information: ``info_ints[...]`` and ``info_floats[...]``.
STATUS_VAL = Info.status_val.offset // 4
STATUS_POLISH = Info.status_polish.offset // 4
ITER = Info.iter.offset // 4
PRIM_RES = Info.prim_res.offset // 8
DUAL_RES = Info.dual_res.offset // 8

# OSQP's functions as the kernels call them; pointers are passed as addresses
# (``intp``: the same registers as a pointer in the x86-64 and AArch64 C ABIs).
_ADDRESS = types.intp
update_data_vec = types.ExternalFunction(
    "osqp_update_data_vec", types.int32(_ADDRESS, _ADDRESS, _ADDRESS, _ADDRESS)
)
update_data_mat = types.ExternalFunction(
    "osqp_update_data_mat",
    types.int32(_ADDRESS, _ADDRESS, _ADDRESS, types.int32, _ADDRESS, _ADDRESS, types.int32),
)
solve = types.ExternalFunction("osqp_solve", types.int32(_ADDRESS))
warm_start = types.ExternalFunction("osqp_warm_start", types.int32(_ADDRESS, _ADDRESS, _ADDRESS))


@functools.cache
def c_api() -> tuple[ctypes.CDLL | None, str]:
    """OSQP's library, loaded for ctypes and for compiled kernels, or why it is not usable.

    Usable when its C types are the ones known here: the settings' layout (against the
    Python bindings' defaults), and the solution's and information's (a small QP solved
    both ways must give the same status, iterations, residuals and answer, to the bit).
    """
    library, reason = _load_library()
    if library is None:
        return None, reason
    reason = _disagreement_with_bindings()
    if reason:
        return None, reason
    import llvmlite.binding as llvm
    import osqp.ext_builtin as ext

    try:
        llvm.load_library_permanently(ext.__file__)
    except RuntimeError as error:  # the compiled kernels could not find OSQP's symbols
        return None, f"LLVM does not load osqp's library: {error}"
    return library, ""


@functools.cache
def _load_library() -> tuple[ctypes.CDLL | None, str]:
    """OSQP's library through ctypes, if its settings are laid out as known here."""
    try:
        import osqp.ext_builtin as ext
    except ImportError as error:  # pragma: no cover - osqp is a dependency
        return None, f"osqp's extension is not importable: {error}"
    if int(ext.OSQP_USE_LONG) != 0 or int(ext.OSQP_USE_FLOAT) != 0:
        return None, "this osqp build uses long integers or single floats"
    try:
        library = ctypes.CDLL(ext.__file__)
        library.osqp_setup  # noqa: B018 - the symbols are there
        library.osqp_update_data_mat  # noqa: B018
    except (OSError, AttributeError) as error:
        return None, f"osqp's extension does not export its C API: {error}"
    mine, theirs = Settings(), ext.OSQPSettings()
    library.osqp_set_default_settings(ctypes.byref(mine))
    ext.osqp_set_default_settings(theirs)
    for name in _PUBLIC_SETTINGS:
        if float(getattr(mine, name)) != float(getattr(theirs, name)):
            return None, f"OSQPSettings.{name} is not where this osqp has it"
    return library, ""


def _disagreement_with_bindings() -> str:
    """What differs between a small QP solved by the bindings and through the C API."""
    import osqp

    P = sp.csc_matrix(np.array([[4.0, 1.0], [0.0, 2.0]]))
    A = sp.csc_matrix(np.array([[1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]))
    q, lower, upper = np.array([1.0, 1.0]), np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.7, 0.7])
    reference = osqp.OSQP()
    reference.setup(P=P, q=q, A=A, l=lower, u=upper, verbose=False, polishing=True)
    solver = CSolver(P, q, A, lower, upper, reference.settings)
    solver.solve()
    result = reference.solve(raise_error=False)
    info, ints, floats = result.info, solver.info_ints, solver.info_floats
    read = {
        "status_val": (int(ints[STATUS_VAL]), int(info.status_val)),
        "status_polish": (int(ints[STATUS_POLISH]), int(info.status_polish)),
        "iter": (int(ints[ITER]), int(info.iter)),
        "prim_res": (float(floats[PRIM_RES]), float(info.prim_res)),
        "dual_res": (float(floats[DUAL_RES]), float(info.dual_res)),
        "status": (solver.status(int(ints[STATUS_VAL])), str(info.status)),
        "x": (solver.x.tolist(), np.asarray(result.x).tolist()),
        "y": (solver.y.tolist(), np.asarray(result.y).tolist()),
    }
    wrong = [name for name, (mine, theirs) in read.items() if mine != theirs]
    return f"OSQP's C answer differs from its bindings' in {', '.join(wrong)}" if wrong else ""


_SETTING_TYPES: dict[str, Any] = {field[0]: field[1] for field in Settings._fields_}
_PUBLIC_SETTINGS = tuple(
    name for name in _SETTING_TYPES
    if name not in ("allocate_solution", "profiler_level") and not name.startswith("_")
)  # fmt: skip


class CSolver:
    """One OSQP solver set up through the C API.

    Args:
        P: The cost matrix, upper triangle, CSC (float values).
        q: The linear cost.
        A: The constraint matrix, CSC.
        lower: The constraints' lower bounds (clipped to OSQP's infinity, as its
            Python interface does).
        upper: Their upper bounds.
        settings: The Python bindings' ``OSQPSettings`` to copy (``osqp.OSQP().settings``
            after its ``setup``: the same validation and defaults).
        rho: An ADMM step to set after setup (as the Python interface does for ``rho``).

    Raises:
        SolverError: If OSQP's library is not usable or its setup fails.
    """

    def __init__(
        self,
        P: sp.csc_matrix,
        q: FloatArray,
        A: sp.csc_matrix,
        lower: FloatArray,
        upper: FloatArray,
        settings: Any,
        rho: float | None = None,
    ) -> None:
        library, reason = _load_library()
        if library is None:
            raise SolverError(reason)
        self._library = library
        self.settings = Settings()
        library.osqp_set_default_settings(ctypes.byref(self.settings))
        for name in _PUBLIC_SETTINGS:
            setattr(self.settings, name, int(getattr(settings, name)) if _is_int(name)
                    else float(getattr(settings, name)))  # fmt: skip
        infinity = 1e30
        self._data: list[npt.NDArray[Any]] = [
            np.ascontiguousarray(q, dtype=np.float64),
            np.ascontiguousarray(np.maximum(lower, -infinity), dtype=np.float64),
            np.ascontiguousarray(np.minimum(upper, infinity), dtype=np.float64),
        ]
        p_matrix, a_matrix = self._csc(P), self._csc(A)
        pointer = ctypes.c_void_p()
        code = library.osqp_setup(
            ctypes.byref(pointer), ctypes.byref(p_matrix), self._pointer(self._data[0]),
            ctypes.byref(a_matrix), self._pointer(self._data[1]), self._pointer(self._data[2]),
            _INT(A.shape[0]), _INT(A.shape[1]), ctypes.byref(self.settings),
        )  # fmt: skip
        if code != 0 or not pointer.value:
            raise SolverError(f"osqp_setup failed (code {code})")
        #: The solver's address, for the kernels.
        self.address = int(pointer.value)
        #: Frees OSQP's memory with this object (or at exit).
        self.finalizer = weakref.finalize(self, library.osqp_cleanup, ctypes.c_void_p(self.address))
        if rho is not None:
            library.osqp_update_rho(ctypes.c_void_p(self.address), _FLOAT(rho))
        solver = Solver.from_address(self.address)
        n, m = A.shape[1], A.shape[0]
        #: Views of OSQP's solution (overwritten by every solve).
        self.x = np.ctypeslib.as_array(solver.solution.contents.x, shape=(n,))
        self.y = np.ctypeslib.as_array(solver.solution.contents.y, shape=(m,))
        info_address = ctypes.addressof(solver.info.contents)
        self._info = solver.info.contents
        size = ctypes.sizeof(Info)
        #: The information as 32-bit integers and as doubles (index with the constants).
        self.info_ints = np.ctypeslib.as_array((_INT * (size // 4)).from_address(info_address))
        self.info_floats = np.ctypeslib.as_array((_FLOAT * (size // 8)).from_address(info_address))
        self._statuses: dict[int, str] = {}

    @staticmethod
    def _pointer(array: FloatArray) -> Any:
        return array.ctypes.data_as(_FLOAT_P)

    def _csc(self, matrix: sp.csc_matrix) -> CscMatrix:
        """``matrix`` as an ``OSQPCscMatrix`` over arrays kept alive here."""
        p = np.ascontiguousarray(matrix.indptr, dtype=np.int32)
        i = np.ascontiguousarray(matrix.indices, dtype=np.int32)
        x = np.ascontiguousarray(matrix.data, dtype=np.float64)
        self._data += [p, i, x]
        rows, cols = matrix.shape
        return CscMatrix(
            rows, cols, p.ctypes.data_as(_INT_P), i.ctypes.data_as(_INT_P), self._pointer(x),
            len(x), -1, 0,
        )  # fmt: skip

    def status(self, status_val: int) -> str:
        """OSQP's status text for ``status_val`` (read from its information once)."""
        text = self._statuses.get(status_val)
        if text is None:
            text = self._info.status.decode()
            self._statuses[status_val] = text
        return text

    def solve(self) -> None:
        """``osqp_solve`` through ctypes (the tick's solve is compiled: ``osqp_tick``)."""
        self._library.osqp_solve(ctypes.c_void_p(self.address))

    def update_settings(self, values: Mapping[str, float]) -> None:
        """Change some settings (``osqp_update_settings``: tolerances, ``max_iter``)."""
        for name, value in values.items():
            setattr(self.settings, name, int(value) if _is_int(name) else float(value))
        code = self._library.osqp_update_settings(
            ctypes.c_void_p(self.address), ctypes.byref(self.settings)
        )
        if code != 0:
            raise SolverError(f"osqp_update_settings failed (code {code})")

    @property
    def rho(self) -> float:
        """The ADMM step the solver runs at now (OSQP's own settings: it adapts the step)."""
        return float(Solver.from_address(self.address).settings.contents.rho)

    def update_rho(self, rho: float) -> None:
        """Set the ADMM step (``osqp_update_rho``: the KKT matrix is factorised again)."""
        code = self._library.osqp_update_rho(ctypes.c_void_p(self.address), _FLOAT(rho))
        if code != 0:
            raise SolverError(f"osqp_update_rho failed (code {code})")

    def warm_start(self, x: FloatArray, y: FloatArray) -> None:
        """Start the next solve from ``(x, y)``."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        y = np.ascontiguousarray(y, dtype=np.float64)
        self._library.osqp_warm_start(
            ctypes.c_void_p(self.address), self._pointer(x), self._pointer(y)
        )


def _is_int(name: str) -> bool:
    return bool(_SETTING_TYPES[name] is _INT)


__all__ = ["CSolver", "c_api"]
