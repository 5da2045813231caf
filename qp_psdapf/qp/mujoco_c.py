r"""MuJoCo's kinematics, reached from compiled code with no Python in between.

mink's :meth:`~mink.Configuration.update` is ``data.qpos = q``, ``mj_kinematics`` and
``mj_comPos``; the QP then asks ``mj_jacSite`` for the gripper's Jacobian. Each of
those is a call through MuJoCo's Python bindings. The same C functions are exported
by the ``libmujoco`` the bindings load; a numba kernel calls them by symbol (numba
``ExternalFunction``, resolved when the cached kernel is loaded, as
:mod:`~qp_psdapf.qp.osqp_c` does for OSQP) on the addresses of the bindings' own
``mjModel`` and ``mjData`` (:func:`kinematics`): the same code on the same memory, so
the same numbers to the bit (checked when the library is loaded, :func:`c_kinematics`).

When the library cannot be found, loaded or checked, or the model has equality
constraints (mink also calls ``mj_makeConstraint`` then), :func:`c_kinematics` says
why and the caller updates the configuration through mink.
"""

from __future__ import annotations

import functools
import glob
import os
from typing import Any

import mujoco
import numba
import numpy as np
import numpy.typing as npt
from numba import types

FloatArray = npt.NDArray[np.float64]

# MuJoCo's functions as the kernels call them; pointers are passed as addresses
# (``intp``: the same registers as a pointer in the x86-64 and AArch64 C ABIs).
_ADDRESS = types.intp
_mj_kinematics: Any = types.ExternalFunction("mj_kinematics", types.void(_ADDRESS, _ADDRESS))
_mj_com_pos: Any = types.ExternalFunction("mj_comPos", types.void(_ADDRESS, _ADDRESS))
_mj_jac_site: Any = types.ExternalFunction(
    "mj_jacSite", types.void(_ADDRESS, _ADDRESS, _ADDRESS, _ADDRESS, types.int32)
)


@numba.njit(cache=True)
def kinematics(
    model: int, data: int, qpos: FloatArray, q: FloatArray, jac: FloatArray, site: int
) -> None:
    """Mink's ``Configuration.update(q)``, then the translational Jacobian of ``site``.

    Args:
        model: The ``mjModel``'s address (:func:`addresses`).
        data: The ``mjData``'s address.
        qpos: ``data.qpos`` (a view of the same memory), written with ``q``.
        q: The joints, (nq,).
        jac: Written: the site's translational Jacobian, C-ordered (3, nv).
        site: The site's id.
    """
    qpos[:] = q
    _mj_kinematics(model, data)
    _mj_com_pos(model, data)
    _mj_jac_site(model, data, jac.ctypes.data, 0, site)


def addresses(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[int, int]:
    """The addresses of the bindings' ``mjModel`` and ``mjData``."""
    return int(model._address), int(data._address)


def c_kinematics(model: mujoco.MjModel, site: int) -> str:
    """Why :func:`kinematics` cannot stand in for mink's update of ``model``, or ``""``.

    It can when the library is loaded for the kernels and, on a copy of ``model``'s
    data at a configuration away from its reference, gives every frame, centre of
    mass and Jacobian entry to the bit as the bindings do.
    """
    if model.neq > 0:
        return "the model has equality constraints (mink calls mj_makeConstraint)"
    reason = _load_library()
    if reason:
        return reason
    try:
        theirs, mine = mujoco.MjData(model), mujoco.MjData(model)
        q = model.qpos0 + 0.1 * np.sin(np.arange(model.nq) + 1.0)
        jac_theirs, jac_mine = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        theirs.qpos[:] = q
        mujoco.mj_kinematics(model, theirs)
        mujoco.mj_comPos(model, theirs)
        mujoco.mj_jacSite(model, theirs, jac_theirs, None, site)
        kinematics(*addresses(model, mine), mine.qpos, q, jac_mine, site)
    except (AttributeError, TypeError, ValueError, numba.core.errors.NumbaError) as error:
        return f"MuJoCo's kinematics are not callable from compiled code: {error}"
    for name in ("xpos", "xmat", "xanchor", "xaxis", "geom_xpos", "geom_xmat", "site_xpos"):
        if not np.array_equal(getattr(mine, name), getattr(theirs, name)):
            return f"the compiled call's data.{name} is not the bindings'"
    if not (np.array_equal(mine.cdof, theirs.cdof) and np.array_equal(jac_mine, jac_theirs)):
        return "the compiled call's Jacobian is not the bindings'"
    return ""


@functools.cache
def _load_library() -> str:
    """Load the bindings' ``libmujoco`` for the compiled kernels; why not, or ``""``."""
    import llvmlite.binding as llvm

    folder = os.path.dirname(mujoco.__file__)
    found = sorted(glob.glob(os.path.join(folder, f"libmujoco.so.{mujoco.__version__}")))
    found += sorted(glob.glob(os.path.join(folder, "libmujoco*.dylib")))
    if not found:
        return f"no libmujoco.so.{mujoco.__version__} beside the bindings in {folder}"
    try:
        llvm.load_library_permanently(found[0])
    except RuntimeError as error:
        return f"LLVM does not load MuJoCo's library: {error}"
    return ""


__all__ = ["addresses", "c_kinematics", "kinematics"]
