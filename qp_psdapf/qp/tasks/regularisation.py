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
from .term_parameters import DAMPING, POSTURE, Slot, TermParameter, row_layout

FloatArray = npt.NDArray[np.float64]


def _check_cost(model: mujoco.MjModel, cost: npt.ArrayLike, name: str) -> None:
    weights = np.asarray(cost, dtype=float)
    if not np.all(np.isfinite(weights) & (weights >= 0.0)):
        raise ConfigError(f"{name} cost must be finite and >= 0, got {cost!r}")


#: The posture's (and the damping's) row (:func:`~.term_parameters.row_layout`), as
#: :func:`posture_row` and :func:`damping_row` read it; ``target_set`` says whether
#: ``target_q`` is set (mink's ``None``).
POSTURE_ROW = (("gain", 0), ("lm_damping", 0), ("target_set", 0))
_V = len(POSTURE_ROW)  # where the vectors start: cost, mask, target (nv each here)


def _posture_row(model: mujoco.MjModel) -> tuple[dict[str, Slot], npt.NDArray[np.float64]]:
    slots = (*POSTURE_ROW, ("cost", model.nv), ("_mask", model.nv), ("target_q", model.nq))
    layout, size = row_layout(slots, flags={"target_q": "target_set"})
    return layout, np.zeros(size)


class _PostureRow:
    """The posture's and the damping's parameters, kept in the task's row.

    mink's ``cost``, ``gain``, ``lm_damping`` and ``target_q``, and the joint mask.
    """

    cost = TermParameter()
    gain = TermParameter()
    lm_damping = TermParameter()
    target_q = TermParameter()
    _mask = TermParameter()


class PostureTask(_PostureRow, mink.PostureTask, ObjectiveTerm):
    """:class:`mink.PostureTask` that also adds itself to a preallocated objective.

    Its ``cost``, ``gain``, ``lm_damping``, ``target_q`` and joint mask are kept in
    :attr:`row`.
    """

    row_kind = POSTURE

    def __init__(
        self, model: mujoco.MjModel, cost: npt.ArrayLike, gain: float = 1.0, lm_damping: float = 0.0
    ) -> None:
        _check_cost(model, cost, "PostureTask")
        self.row_layout, self.row = _posture_row(model)
        super().__init__(model, cost, gain=gain, lm_damping=lm_damping)
        self._mask = diagonal_mask(self, mink.Configuration(model))

    @property
    def has_target(self) -> bool:
        """Whether :attr:`target_q` is set (its flag read: no view made, as reading it does)."""
        return bool(self.row[self.row_layout["target_q"].flag] != 0.0)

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


class DampingTask(_PostureRow, mink.DampingTask, ObjectiveTerm):
    """:class:`mink.DampingTask` that also adds itself to a preallocated objective.

    Its parameters are kept in :attr:`row`, laid out as the posture's.
    """

    row_kind = DAMPING

    def __init__(self, model: mujoco.MjModel, cost: npt.ArrayLike) -> None:
        _check_cost(model, cost, "DampingTask")
        self.row_layout, self.row = _posture_row(model)
        super().__init__(model, cost)
        self._mask = diagonal_mask(self, mink.Configuration(model))

    def add_to_objective(self, configuration: mink.Configuration, parts: ObjectiveParts) -> None:
        r""":math:`w_j \mathrel{+}= W^2` (no pull: the damping task's error is zero)."""
        damping_row(parts.buffer, self.row)


@numba.njit(cache=True)
def posture_row(buffer: FloatArray, row: FloatArray, q: FloatArray) -> bool:
    """:func:`posture_parts` with the parameters of a posture row (hinges and slides).

    Returns:
        ``False``, adding nothing, for a pull (gain > 0) with no target: mink's
        error is not defined then, and the task's own method raises.
    """
    nv = (buffer.shape[0] - 6) // 2
    gain, lm_damping, target_set = row[0], row[1], row[2]
    if gain > 0.0 and target_set == 0.0:
        return False
    cost, mask = row[_V : _V + nv], row[_V + nv : _V + 2 * nv]
    target = row[_V + 2 * nv : _V + 3 * nv] if target_set != 0.0 else q
    posture_parts(buffer, cost, mask, gain, q, target, lm_damping)
    return True


@numba.njit(cache=True)
def damping_row(buffer: FloatArray, row: FloatArray) -> None:
    """:func:`damping_parts` with the parameters of a damping (posture) row."""
    nv = (buffer.shape[0] - 6) // 2
    damping_parts(buffer, row[_V : _V + nv], row[_V + nv : _V + 2 * nv])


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


__all__ = [
    "POSTURE_ROW",
    "DampingTask",
    "PostureTask",
    "damping_parts",
    "damping_row",
    "posture_parts",
    "posture_row",
]
