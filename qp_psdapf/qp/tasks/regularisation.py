r"""mink's posture and damping tasks, with the objective's fast path.

Both are diagonal: :math:`H = W^2` on the degrees of freedom they act on, and for the
posture :math:`c = \alpha W^2 (q \ominus q^*)` (the pull back to the target posture,
:math:`\alpha` its gain); the damping task has no pull.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from .objective_term import ObjectiveParts, ObjectiveTerm, diagonal_mask

FloatArray = npt.NDArray[np.float64]


def _check_cost(model: mujoco.MjModel, cost: npt.ArrayLike, name: str) -> None:
    weights = np.asarray(cost, dtype=float)
    if not np.all(np.isfinite(weights) & (weights >= 0.0)):
        raise ConfigError(f"{name} cost must be finite and >= 0, got {cost!r}")


class PostureTask(mink.PostureTask, ObjectiveTerm):
    """:class:`mink.PostureTask` that also adds itself to a preallocated objective."""

    def __init__(
        self, model: mujoco.MjModel, cost: npt.ArrayLike, gain: float = 1.0, lm_damping: float = 0.0
    ) -> None:
        _check_cost(model, cost, "PostureTask")
        super().__init__(model, cost, gain=gain, lm_damping=lm_damping)
        self._mask = diagonal_mask(self, mink.Configuration(model))

    def add_to_objective(self, configuration: mink.Configuration, parts: ObjectiveParts) -> None:
        r""":math:`w_j \mathrel{+}= W^2`, :math:`c_j \mathrel{+}= \alpha W^2 (q \ominus q^*)`."""
        w = self.cost * self._mask
        joint_weight = parts.joint_weight
        joint_weight += w * w
        if self.gain > 0.0:
            weighted_error = w * (self.gain * self.compute_error(configuration))
            joint_linear = parts.joint_linear
            joint_linear += w * weighted_error
            if self.lm_damping > 0.0:  # mink's Levenberg-Marquardt term
                joint_weight += self.lm_damping * float(weighted_error @ weighted_error)


class DampingTask(mink.DampingTask, ObjectiveTerm):
    """:class:`mink.DampingTask` that also adds itself to a preallocated objective."""

    def __init__(self, model: mujoco.MjModel, cost: npt.ArrayLike) -> None:
        _check_cost(model, cost, "DampingTask")
        super().__init__(model, cost)
        self._mask = diagonal_mask(self, mink.Configuration(model))

    def add_to_objective(self, configuration: mink.Configuration, parts: ObjectiveParts) -> None:
        r""":math:`w_j \mathrel{+}= W^2` (no pull: the damping task's error is zero)."""
        joint_weight = parts.joint_weight
        joint_weight += self.cost * self.cost * self._mask


__all__ = ["DampingTask", "PostureTask"]
