r"""The arm's joint limits in one place: position, velocity, effort and acceleration.

The URDF gives TIAGo's position, velocity and effort limits (the models built by
:mod:`qp_psdapf.robot` carry them: ``jnt_range``, ``jnt_user[:, 0]``,
``jnt_actfrcrange``). It gives no acceleration limits, so they are derived from
the effort limits and the link inertias: the acceleration each joint's motor can
give on its own, in the configuration where that joint is hardest to move,

.. math::

    \ddot q_{max, j} = \frac{\tau_{max, j}}{\max_q M_{jj}(q)}

(:math:`M` the joint-space inertia matrix with the rotor armature, gravity
compensated as TIAGo's controllers do), taken over 256 configurations drawn
uniformly in the joint ranges. Every user of an acceleration limit (the
controller's evasion distance, the evasion oracle's escape motions) reads it here.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from .chain import CONTROLLED_JOINTS

FloatArray = npt.NDArray[np.float64]

#: Configurations sampled for the worst-case inertia.
_INERTIA_SAMPLES = 256


@dataclass(frozen=True, eq=False)
class ArmLimits:
    """Limits of the controlled joints (``torso_lift_joint``, ``arm_1_joint`` … ``arm_7_joint``).

    Attributes:
        names: Joint names.
        dofs: Their degree-of-freedom indices in the model.
        lower: Lower position limits [m or rad].
        upper: Upper position limits [m or rad].
        velocity: Velocity limits [m/s or rad/s].
        effort: Effort limits [N or N m].
        acceleration: Acceleration limits [m/s² or rad/s²] (see the module docstring).
    """

    names: tuple[str, ...]
    dofs: npt.NDArray[np.intp]
    lower: FloatArray
    upper: FloatArray
    velocity: FloatArray
    effort: FloatArray
    acceleration: FloatArray

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> ArmLimits:
        """Read (and derive) the limits of a model built by :mod:`qp_psdapf.robot` (cached)."""
        return _limits(model)

    def clip(self, q: npt.ArrayLike) -> FloatArray:
        """``q`` clipped into the position limits."""
        return np.clip(np.asarray(q, dtype=float), self.lower, self.upper)


@functools.lru_cache(maxsize=8)
def _limits(model: mujoco.MjModel) -> ArmLimits:
    ids = []
    for name in CONTROLLED_JOINTS:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise ConfigError(f"model has no joint {name!r}")
        ids.append(j)
    if model.nuser_jnt < 1:
        raise ConfigError("model has no jnt_user column with velocity limits")
    dofs = np.array([model.jnt_dofadr[j] for j in ids], dtype=np.intp)
    lower = np.array([model.jnt_range[j, 0] for j in ids])
    upper = np.array([model.jnt_range[j, 1] for j in ids])
    velocity = np.array([model.jnt_user[j, 0] for j in ids])
    effort = np.array(
        [model.jnt_actfrcrange[j, 1] if model.jnt_actfrclimited[j] else math.inf for j in ids]
    )
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    inertia = np.zeros(len(ids))
    mass = np.zeros((model.nv, model.nv))
    qpos_adr = [model.jnt_qposadr[j] for j in ids]
    for _ in range(_INERTIA_SAMPLES):
        data.qpos[qpos_adr] = rng.uniform(lower, upper)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_crb(model, data)
        mujoco.mj_fullM(model, data, mass)
        inertia = np.maximum(inertia, np.diag(mass)[dofs])
    acceleration = np.where(np.isfinite(effort), effort / inertia, 100.0)
    for array in (dofs, lower, upper, velocity, effort, acceleration):
        array.setflags(write=False)
    return ArmLimits(tuple(CONTROLLED_JOINTS), dofs, lower, upper, velocity, effort, acceleration)


def dof_accelerations(model: mujoco.MjModel, given: npt.ArrayLike | None = None) -> FloatArray:
    """Each dof's acceleration limit [rad/s², m/s²]: ``given``, else :class:`ArmLimits`'.

    A dof no :class:`ArmLimits` covers (another model) gets 0.

    Raises:
        ConfigError: ``given`` is not ``nv`` numbers >= 0.
    """
    if given is None:
        accel = np.zeros(model.nv)
        try:
            limits = ArmLimits.from_model(model)
            accel[limits.dofs] = limits.acceleration
        except ConfigError:
            pass
        return accel
    accel = np.asarray(given, dtype=float)
    if accel.shape != (model.nv,) or not np.all(accel >= 0.0):
        raise ConfigError(f"acceleration limits must be {model.nv} numbers >= 0")
    return accel


__all__ = ["ArmLimits", "dof_accelerations"]
