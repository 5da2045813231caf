"""Joint acceleration regulariser: the step stays close to the previous one."""

from __future__ import annotations

import mink
import mujoco
import numba
import numpy as np
import numpy.typing as npt
from mink.tasks import BaseTask

from ...core.exceptions import ConfigError
from .objective_term import ObjectiveParts, ObjectiveTerm
from .term_parameters import SMOOTHING, TermParameter, row_layout

FloatArray = npt.NDArray[np.float64]


class SmoothingTask(BaseTask, ObjectiveTerm):
    r"""Keeps this tick's joint motion close to the last tick's (a joint acceleration cost).

    .. math::

        \tfrac12 \lVert W (\Delta q - \Delta q_{prev}) \rVert^2, \qquad
        H = W^2, \quad c = -W^2 \Delta q_{prev}

    with :math:`W` diagonal. The hard rows switch on and off as robot–human pairs
    come within reach, and without this term the arm follows them at once: the
    tool turns sharply and the elbow jerks. With it, a change of motion spreads
    over a few ticks. In steady motion (:math:`\Delta q = \Delta q_{prev}`) it
    costs nothing; from rest it acts as extra damping, so it stays small next to
    the attraction (with the controller's default the unconstrained tool step
    keeps a cosine above 0.95 with the P-SDAPF net force, tested).

    Attributes:
        cost: Per-joint weights :math:`W`, shape (nv,) [1/rad].
        previous: :math:`\Delta q_{prev}` [rad], set by :meth:`set_previous`.

    Both are kept in :attr:`row`.
    """

    row_kind = SMOOTHING
    cost = TermParameter()
    previous = TermParameter()

    def __init__(self, model: mujoco.MjModel, cost: npt.ArrayLike) -> None:
        """Build the task (``cost`` >= 0: one weight for every joint, or one each)."""
        weights = np.asarray(cost, dtype=float)
        if weights.ndim > 1 or (weights.ndim == 1 and weights.shape != (model.nv,)):
            raise ConfigError(f"SmoothingTask cost must be a scalar or shape ({model.nv},)")
        weights = np.broadcast_to(weights, (model.nv,)).copy()
        if not np.all(np.isfinite(weights) & (weights >= 0.0)):
            raise ConfigError(f"SmoothingTask cost must be finite and >= 0, got {cost!r}")
        self.model = model
        self.row_layout, size = row_layout((("cost", model.nv), ("previous", model.nv)))
        self.row = np.zeros(size)
        self.cost = weights

    def set_previous(self, dq: npt.ArrayLike | None) -> None:
        r"""Set :math:`\Delta q_{prev}` [rad] (``None``: start from rest)."""
        self.previous = 0.0 if dq is None else dq

    def add_to_objective(self, configuration: mink.Configuration, parts: ObjectiveParts) -> None:
        r""":math:`w_j \mathrel{+}= W^2`, :math:`c_j \mathrel{-}= W^2 \Delta q_{prev}`."""
        smoothing_row(parts.buffer, self.row)

    def compute_qp_objective(self, configuration: mink.Configuration) -> mink.Objective:
        r""":math:`(H, c) = (W^2, -W^2 \Delta q_{prev})`."""
        w2 = self.cost * self.cost
        return mink.Objective(np.diag(w2), -w2 * self.previous)


@numba.njit(cache=True)
def smoothing_row(buffer: FloatArray, row: FloatArray) -> None:
    """:func:`smoothing_parts` with the parameters of a smoothing row (``cost``, ``previous``)."""
    nv = (buffer.shape[0] - 6) // 2
    smoothing_parts(buffer, row[:nv], row[nv : 2 * nv])


@numba.njit(cache=True)
def smoothing_parts(buffer: FloatArray, cost: FloatArray, previous: FloatArray) -> None:
    r""":math:`w_j \mathrel{+}= W^2`, :math:`c_j \mathrel{-}= W^2 \Delta q_{prev}` (a buffer)."""
    nv = cost.shape[0]
    for j in range(nv):
        w2 = cost[j] * cost[j]
        buffer[6 + j] += w2
        buffer[6 + nv + j] -= w2 * previous[j]


__all__ = ["SmoothingTask", "smoothing_parts", "smoothing_row"]
