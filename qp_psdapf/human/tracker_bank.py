"""Several hand trackers whose filters live in rows of shared arrays.

The controller tracks the hand, the elbow and the head with one filter each
(:class:`~qp_psdapf.human.tracking.HandTracker`). Kept as rows of stacked arrays, all
of them are stepped by one compiled call a tick
(:func:`~qp_psdapf.qp.hand_perception.perceive_points`) instead of one call each; each
tracker remains a :class:`HandTracker` for every other use.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from . import hand_delay, hand_filter
from .tracking import HandTracker, TrackerConfig

FloatArray = npt.NDArray[np.float64]


class TrackerBank:
    """``count`` trackers with the same configuration, their arrays stacked.

    Args:
        config: The trackers' parameters.
        count: How many (>= 1).

    Attributes:
        trackers: The trackers, each on its row of :attr:`arrays`.
    """

    def __init__(self, config: TrackerConfig, count: int) -> None:
        window = config.noise_window
        self._arrays = (
            np.zeros((count, hand_filter.STATE_SIZE)),
            np.zeros((count, window)),
            np.zeros((count, window)),
            np.zeros((count, hand_filter.PARAMS_SIZE)),
            np.zeros((count, hand_delay.DELAY_CAPACITY, 2)),
        )
        self.trackers = [
            HandTracker(config, storage=tuple(a[i] for a in self._arrays)) for i in range(count)
        ]

    @property
    def arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(states, rings, ordered, params, ages)``: each tracker's arrays, one row each."""
        return self._arrays


__all__ = ["TrackerBank"]
