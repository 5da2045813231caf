r"""The URDF joint velocity limits, scaled by the P-SDAPF velocity law."""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from .base import checked_period

FloatArray = npt.NDArray[np.float64]


class ScaledVelocityLimit(mink.Limit):
    r"""Joint velocity limits scaled by the P-SDAPF velocity law.

    .. math::

        -s\, \dot q_{max} \Delta t \le \Delta q \le s\, \dot q_{max} \Delta t

    with :math:`\dot q_{max}` the URDF velocity limits (``jnt_user[:, 0]`` of the
    models built by :mod:`qp_psdapf.robot`) and :math:`s \in (0, 1]` the velocity
    scale, set each tick from the person's expression and attention.

    Attributes:
        velocity: :math:`\dot q_{max}` per degree of freedom [rad/s or m/s].
        scale: :math:`s` [-].
    """

    def __init__(self, model: mujoco.MjModel, velocity: npt.ArrayLike | None = None) -> None:
        """Build the limit.

        Args:
            model: MuJoCo model; its ``jnt_user[:, 0]`` holds the velocity limits
                unless ``velocity`` is given.
            velocity: Velocity limit per degree of freedom [rad/s or m/s].
        """
        if velocity is None:
            if model.nuser_jnt < 1:
                raise ConfigError("model has no jnt_user column with velocity limits")
            velocity = np.zeros(model.nv)
            for j in range(model.njnt):
                velocity[model.jnt_dofadr[j]] = model.jnt_user[j, 0]
        self.velocity = np.asarray(velocity, dtype=float).copy()
        if self.velocity.shape != (model.nv,) or not np.all(self.velocity > 0):
            raise ConfigError(f"velocity limits must be {model.nv} positive numbers")
        self.model = model
        self.scale = 1.0

    def set_scale(self, scale: float) -> None:
        r"""Set the velocity scale :math:`s \in (0, 1]`."""
        if not 0.0 < scale <= 1.0:
            raise ConfigError(f"velocity scale must be in (0, 1], got {scale!r}")
        self.scale = float(scale)

    def bound(self, dt: float) -> FloatArray:
        r"""Largest displacement per degree of freedom, :math:`s \dot q_{max} \Delta t`."""
        return np.asarray(self.scale * dt * self.velocity)

    def compute_qp_inequalities(
        self, configuration: mink.Configuration, dt: float
    ) -> mink.Constraint:
        """The box as ``[I; -I] dq <= [b; b]``."""
        del configuration
        nv = self.model.nv
        b = self.bound(checked_period(dt))
        return mink.Constraint(G=np.vstack([np.eye(nv), -np.eye(nv)]), h=np.concatenate([b, b]))


__all__ = ["ScaledVelocityLimit"]
