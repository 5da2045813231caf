r"""The P-SDAPF speed and step rules, advanced one control period at a time.

The speed :math:`V` follows :func:`~qp_psdapf.fields.psdapf_speed` (it slows while
the face is abnormal or turned away, recovers when it is normal again) between
``speed_min`` and ``speed``; the step :math:`S` follows
:func:`~qp_psdapf.fields.psdapf_step_size` between ``step_min`` and ``step_max``.
One home for both, used by the task-space planner and by the QP controller.
"""

from __future__ import annotations

import math
from typing import Protocol

from .core.exceptions import ConfigError
from .fields.rules import speed_update, step_update


class SpeedStepRates(Protocol):
    """The parameters the rules read (:class:`~qp_psdapf.planners.PsdapfConfig` has them)."""

    @property
    def speed(self) -> float: ...  # noqa: D102

    @property
    def speed_min(self) -> float: ...  # noqa: D102

    @property
    def v_max(self) -> float: ...  # noqa: D102

    @property
    def v_b(self) -> float: ...  # noqa: D102

    @property
    def v_up(self) -> float: ...  # noqa: D102

    @property
    def step_min(self) -> float: ...  # noqa: D102

    @property
    def step_max(self) -> float: ...  # noqa: D102

    @property
    def step_decrement(self) -> float: ...  # noqa: D102

    @property
    def step_increment(self) -> float: ...  # noqa: D102


class SpeedAndStep:
    """The speed :math:`V` [m/s] and step :math:`S` [m] of the P-SDAPF rules.

    Args:
        config: The P-SDAPF parameters (rates per second, bounds).
    """

    def __init__(self, config: SpeedStepRates) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        """Nominal speed and the largest step."""
        self.speed = self.config.speed
        self.step = self.config.step_max

    def nominal(self) -> None:
        """No psychological scaling: nominal speed, largest step."""
        self.reset()

    def cautious(self) -> None:
        """The face is lost: the slowest speed and the smallest step, at once."""
        self.speed = self.config.speed_min
        self.step = self.config.step_min

    def advance(self, e_x: int, attention: int, a_h: float, abnormal: bool, dt: float) -> None:
        """One period of both rules, over ``dt`` [s].

        Args:
            e_x: Expression :math:`E_x` (1: abnormal).
            attention: Attention :math:`H` (1: turned away).
            a_h: Head or gaze turn :math:`A_h` [rad]; non-finite counts as the largest.
            abnormal: Whether the face is abnormal (the step rule).
            dt: The period [s].
        """
        c = self.config
        if not dt >= 0.0:
            raise ConfigError(f"SpeedAndStep.advance: dt must be >= 0, got {dt!r}")
        if not math.isfinite(a_h):
            a_h = math.pi / 2.0  # an unknown turn counts as the largest one
        # The rules' float paths (the rates were checked with the configuration).
        self.speed = speed_update(
            float(self.speed), c.v_max * dt, float(a_h), float(e_x), c.v_b * dt,
            float(attention), c.speed_min, c.speed, c.v_up * dt,
        )  # fmt: skip
        self.step = step_update(
            float(self.step), bool(abnormal), c.step_min, c.step_max,
            c.step_decrement * dt, c.step_increment * dt,
        )  # fmt: skip


__all__ = ["SpeedAndStep", "SpeedStepRates"]
