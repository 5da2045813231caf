r"""P-SDAPF, the paper's method: SDAPF with hand prediction and psychological safety."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ObservationError
from ..human.state import FaceState, HandState
from ..speed_step import SpeedAndStep
from .config import PsdapfConfig
from .points import FloatArray, hand_point, length
from .sdapf import Sdapf

SAME_POINT = 1e-3
"""A prediction within this distance of the current hand adds no obstacle [m]."""


class Psdapf(Sdapf):
    r"""The paper's method: SDAPF with motion prediction and psychological safety.

    - The hand's predicted position :math:`P_{pre}` and velocity :math:`V_{pre}`
      (filled into :class:`~qp_psdapf.human.HandState` by the caller) take the
      place of the current ones in :math:`f_d`, :math:`k_v`, :math:`F_{rev}` and
      :math:`F_{rep}`. By default the current hand, with its measured velocity,
      stays an obstacle too (``use_current_hand``), so the arm also keeps clear of
      where the hand is now. Without a prediction (or with one within 1 mm of the
      hand) P-SDAPF sees the same hand as SDAPF.
    - The speed setpoint follows :func:`~qp_psdapf.fields.psdapf_speed` (slows while
      the face is abnormal or turned, recovers when normal), between ``speed_min``
      and ``speed``.
    - The step follows :func:`~qp_psdapf.fields.psdapf_step_size` between
      ``step_min`` and ``step_max``; it caps the step of Eq. S, floored at
      ``step_min``.

    Args:
        config: The parameters; the defaults of :class:`PsdapfConfig` when ``None``.
    """

    name = "psdapf"

    def __init__(self, config: PsdapfConfig | None = None) -> None:
        cfg = config or PsdapfConfig()
        super().__init__(cfg)
        self.config: PsdapfConfig = cfg
        self._rules = SpeedAndStep(cfg)

    def reset(self, x0: npt.ArrayLike | None = None) -> None:
        """Forget the past, start from ``x0`` [m] at nominal speed and maximum step."""
        super().reset(x0)
        self._rules.reset()

    def _obstacles(self, hand: HandState) -> tuple[FloatArray, FloatArray]:
        """The predicted hand, and the current one unless ``use_current_hand`` is off."""
        x_o, v_o = hand_point(hand)
        pre_x = hand.predicted_position
        pre_v = hand.predicted_velocity
        x_p = x_o if pre_x is None else np.asarray(pre_x, dtype=float)
        v_p = v_o if pre_v is None else np.asarray(pre_v, dtype=float)
        if x_p.shape != (3,) or v_p.shape != (3,):
            raise ObservationError("hand.predicted_position/velocity must be 3-vectors")
        if not (math.isfinite(float(x_p @ x_p)) and math.isfinite(float(v_p @ v_p))):
            x_p, v_p = x_o, v_o  # an unusable prediction falls back to the measurement
        if not self.config.use_current_hand:
            return x_p[None, :], v_p[None, :]
        if length(x_p - x_o) <= SAME_POINT:
            return x_o[None, :], v_o[None, :]
        return np.array((x_o, x_p)), np.array((v_o, v_p))

    @property
    def speed_setpoint(self) -> float:
        """The adapted speed :math:`V` of the last period [m/s]."""
        return self._rules.speed

    def _speed_setpoint(self, face: FaceState | None, dt: float) -> float:
        """Advance the speed and step rules by one period; return the speed [m/s]."""
        if face is None:
            self._rules.advance(0, 0, 0.0, False, dt)
        else:
            self._rules.advance(face.e_x, face.attention, face.a_h, face.abnormal, dt)
        return self._rules.speed

    def _limit_step(self, step: float) -> float:
        """The psychological step caps the step of Eq. S, which is floored at ``step_min``."""
        return min(max(step, self.config.step_min), self._rules.step)


__all__ = ["SAME_POINT", "Psdapf"]
