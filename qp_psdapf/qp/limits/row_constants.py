r"""The person's rows' constants: their parameters and the detection distance.

:class:`~.human_separation.HumanSeparationLimit` recomputes them only on change: the
parameters when the perception's extra delay or the period change, the detection
distance when the fastest part's speed leaves the window it was computed for.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import numpy.typing as npt

from ..separation import ProtectiveSeparation, approach_lag

FloatArray = npt.NDArray[np.float64]

#: The fastest part's speed keeps the detection distance within [-0.1, +0.01] m/s of
#: the speed it was computed for (its 0.05 m/s margin covers the rise).
WINDOW_BELOW, WINDOW_ABOVE, DETECTION_MARGIN = 0.1, 0.01, 0.05


class RowConstants:
    r"""The rows' parameters and detection distance, with what they were computed for.

    Args:
        separation: The ISO/TS 15066 parameters.
        gain: The damper gain :math:`\xi` [-].
        max_robot_speed: The largest robot point speed [m/s].
        speed_margin: Added to the fastest part's speed [m/s].
        human_acceleration: :math:`a_{h,max}` [m/s²].

    Attributes:
        key: ``(delay [s], dt [s])`` :attr:`params` were computed for.
        params: The rows' parameters (:func:`~.fused_rows.human_rows`' ``params``).
        detection: The detection distance [m].
        detection_speed: The fastest part's speed it was computed for [m/s] (NaN:
            none yet).
    """

    def __init__(
        self,
        separation: ProtectiveSeparation,
        gain: float,
        max_robot_speed: float,
        speed_margin: float,
        human_acceleration: float,
    ) -> None:
        self.separation, self.gain = separation, gain
        self.max_robot_speed, self.speed_margin = max_robot_speed, speed_margin
        self.human_acceleration = human_acceleration
        self.key: tuple[float, float] = (math.nan, math.nan)
        self.params = np.zeros(13)
        self.detection = 0.0
        self.detection_speed = math.nan
        self._delayed: tuple[float, ProtectiveSeparation | None] = (0.0, None)

    def detection_distance(self, human_speed: float, dt: float, delay: float) -> float:
        r"""Distance beyond which a pair cannot bind within a tick [m].

        A row can only bind when the robot may close its gap by more than the row
        allows: :math:`d < S_{static}(v) + \eta_{cap} + ((1 + \xi c_r/\Delta t) v_r
        \Delta t + v \Delta t)/\xi` for the fastest part :math:`v` (plus the margin,
        and the lag of a part approaching that fast,
        :func:`~qp_psdapf.qp.separation.approach_lag`) and the largest robot point
        speed :math:`v_r`; never less than what a part
        at the separation's largest speed needs to reach its bound in one tick.
        ``delay``: the perception's extra delay [s].
        """
        sep = self.effective_separation(delay)
        lag = self.human_acceleration * sep.velocity_lag
        v = human_speed + self.speed_margin + float(approach_lag(human_speed, lag))
        robot_step = (
            (1.0 + self.gain * sep.robot_speed_coefficient / dt) * self.max_robot_speed * dt
        )
        binding = sep.static_part(v) + sep.evasion_cap + (robot_step + v * dt) / self.gain
        v_max = sep.max_human_speed
        literal = sep.static_part(v_max) + sep.evasion_cap + (v_max + self.max_robot_speed) * dt
        return max(binding, literal if human_speed >= v_max else 0.0, sep.floor)

    def effective_separation(self, delay: float) -> ProtectiveSeparation:
        """The separation with the reaction time lengthened by ``delay`` [s]."""
        if delay <= 0.0:
            return self.separation
        cached_delay, cached = self._delayed
        if cached_delay != delay or cached is None:
            cached = dataclasses.replace(
                self.separation, reaction_time=self.separation.reaction_time + delay
            )
            self._delayed = (delay, cached)
        return cached

    def at(self, fastest: float, dt: float, delay: float) -> tuple[FloatArray, float]:
        """``(params, detection)`` for the fastest part ``fastest`` [m/s], recomputed on change."""
        if self.key != (delay, dt):
            sep = self.effective_separation(delay)
            self.params = np.array(
                (
                    sep.reaction_time + sep.stopping_time,
                    sep.intrusion + sep.human_uncertainty + sep.robot_uncertainty,
                    sep.floor,
                    max(sep.min_human_speed, 0.0),
                    self.human_acceleration * delay,
                    sep.evasion_share,
                    sep.evasion_cap,
                    self.gain,
                    self.gain * sep.robot_speed_coefficient / dt,
                    dt,
                    sep.max_human_speed,
                    self.human_acceleration * sep.velocity_lag,
                    self.separation.robot_speed_coefficient,
                )
            )
            self.key = (delay, dt)
            self.detection_speed = math.nan
        seen = self.detection_speed
        if not (seen - WINDOW_BELOW <= fastest <= seen + WINDOW_ABOVE):
            self.detection = self.detection_distance(fastest + DETECTION_MARGIN, dt, delay)
            self.detection_speed = fastest
        return self.params, self.detection


__all__ = ["DETECTION_MARGIN", "WINDOW_ABOVE", "WINDOW_BELOW", "RowConstants"]
