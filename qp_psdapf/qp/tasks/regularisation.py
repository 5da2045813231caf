r"""mink's posture and damping tasks, with the objective's fast path.

Both are diagonal: :math:`H = W^2` on the degrees of freedom they act on, and for the
posture :math:`c = \alpha W^2 (q \ominus q^*)` (the pull back to the target posture,
:math:`\alpha` its gain); the damping task has no pull.
"""

from __future__ import annotations

import mink
import mujoco
import numba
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
        if self.gain <= 0.0 or (self.target_q is not None and self._v_ids is None):
            # Hinges and slides (the fast path's joints): q - q* is mj_differentiatePos's.
            target = self.target_q if self.target_q is not None else configuration.q
            posture_parts(
                parts.buffer, self.cost, self._mask, self.gain, configuration.q, target,
                self.lm_damping,
            )  # fmt: skip
            return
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
        damping_parts(parts.buffer, self.cost, self._mask)


@numba.njit(cache=True)
def posture_parts(
    buffer: FloatArray,
    cost: FloatArray,
    mask: FloatArray,
    gain: float,
    q: FloatArray,
    target: FloatArray,
    lm_damping: float,
) -> None:
    r"""The posture's parts added to an :class:`ObjectiveParts` buffer (hinges, slides).

    With :math:`w = W \odot m`: :math:`w_j \mathrel{+}= w^2`; with a gain
    :math:`\alpha > 0`, :math:`c_j \mathrel{+}= w (w \alpha (q - q^*))` and mink's
    Levenberg-Marquardt term :math:`\mu |w \alpha (q - q^*)|^2` on every joint weight.
    """
    nv = (buffer.shape[0] - 6) // 2
    squared = 0.0
    for j in range(nv):
        w = cost[j] * mask[j]
        buffer[6 + j] += w * w
        if gain > 0.0:
            weighted_error = w * (gain * (q[j] - target[j]))
            buffer[6 + nv + j] += w * weighted_error
            squared += weighted_error * weighted_error
    if gain > 0.0 and lm_damping > 0.0:
        for j in range(nv):
            buffer[6 + j] += lm_damping * squared


@numba.njit(cache=True)
def damping_parts(buffer: FloatArray, cost: FloatArray, mask: FloatArray) -> None:
    r""":math:`w_j \mathrel{+}= W^2 \odot m` in an :class:`ObjectiveParts` buffer."""
    for j in range(cost.shape[0]):
        buffer[6 + j] += cost[j] * cost[j] * mask[j]


__all__ = ["DampingTask", "PostureTask", "damping_parts", "posture_parts"]
