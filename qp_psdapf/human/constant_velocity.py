r"""Constant-velocity hand prediction: the baseline the head-turn model is compared with.

.. math::

    \hat P(t + \tau) = P_t + v_t \tau

with :math:`v_t` the hand's current velocity (measured, or a backward finite
difference of its positions).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError, DataError
from .state import HandState

FloatArray = npt.NDArray[np.float64]


def backward_velocity(
    positions: npt.ArrayLike, times: npt.ArrayLike, window: int = 2
) -> FloatArray:
    r"""Velocity by backward difference over ``window`` samples.

    .. math::

        v_k = \frac{P_k - P_{k-w}}{t_k - t_{k-w}}

    Args:
        positions: Shape (T, 3) [m].
        times: Shape (T,) [s], strictly increasing.
        window: :math:`w` (>= 1).

    Returns:
        Shape (T, 3) [m/s]; NaN for the first ``window`` samples.

    Raises:
        ConfigError: If ``window`` < 1.
        DataError: If the shapes do not match or the times do not increase.
    """
    p = np.asarray(positions, dtype=float)
    t = np.asarray(times, dtype=float)
    if window < 1:
        raise ConfigError(f"backward_velocity: window must be >= 1, got {window}")
    if p.ndim != 2 or t.shape != (p.shape[0],):
        raise DataError(
            f"backward_velocity: positions (T, 3) and times (T,), got {p.shape}, {t.shape}"
        )
    v = np.full_like(p, np.nan)
    if p.shape[0] > window:
        dt = t[window:] - t[:-window]
        if np.any(dt <= 0.0):
            raise DataError("backward_velocity: times must increase")
        v[window:] = (p[window:] - p[:-window]) / dt[:, None]
    return v


@dataclass(frozen=True)
class ConstantVelocityPredictor:
    r"""Predict the hand a fixed time ahead by holding its velocity.

    Attributes:
        horizon: :math:`\tau`, how far ahead to predict [s] (> 0).
    """

    horizon: float = 0.5

    def __post_init__(self) -> None:
        if not (np.isfinite(self.horizon) and self.horizon > 0.0):
            raise ConfigError(
                f"ConstantVelocityPredictor: horizon must be > 0 s, got {self.horizon!r}"
            )

    def predicted_hand_position(
        self, p_hand: npt.ArrayLike, v_hand: npt.ArrayLike, horizon: float | None = None
    ) -> FloatArray:
        r""":math:`P_t + v_t \tau`, shape (..., 3) [m]."""
        tau = self.horizon if horizon is None else horizon
        return np.asarray(np.asarray(p_hand, dtype=float) + np.asarray(v_hand, dtype=float) * tau)

    def extrapolate(
        self, positions: npt.ArrayLike, times: npt.ArrayLike, window: int = 2
    ) -> FloatArray:
        """Predictions ``horizon`` ahead from every sample of a trajectory.

        Args:
            positions: Shape (T, 3) [m].
            times: Shape (T,) [s].
            window: Samples of the backward difference giving the velocity.

        Returns:
            Shape (T, 3) [m]; NaN where the velocity is not yet known.
        """
        v = backward_velocity(positions, times, window)
        return self.predicted_hand_position(positions, v)

    def predict(self, hand: HandState) -> HandState:
        """``hand`` with ``predicted_position`` / ``predicted_velocity`` filled in."""
        return dataclasses.replace(
            hand,
            predicted_position=self.predicted_hand_position(hand.position, hand.velocity),
            predicted_velocity=np.array(hand.velocity, dtype=float),
        )
