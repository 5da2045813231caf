r"""The person's head as the controller perceives it: where, how fast, and how unsure.

With a tracker configuration the head's measurements go through a tracker of their own,
the hand's filter (:class:`~qp_psdapf.human.tracking.HandTracker`), so the head is held
to the same worst plausible case as the hand: a measurement no head could have reached
is an outlier, a late one leaves room for the speed gained unseen, and a head no longer
measured (a lost track) may be anywhere in a set growing at :math:`v_{h,max}`:

.. math::

    u_{head} = r + \max(3\sigma - Z_d, 0),

with :math:`r` the track's room and :math:`\sigma` the measured noise, as for the hand
(:mod:`~qp_psdapf.qp.hand_perception`). Before the first measurement the head is where
the scene puts it. Without a tracker configuration the head is believed as given: its
last finite position, its velocity (the successive positions' when none is given).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..core.vectors import three_floats
from ..human import hand_filter
from ..human.tracking import HandTracker
from . import hand_perception as hp
from .config import ControllerConfig
from .hand_perception import perceive_hand
from .values import TrackedPoint

FloatArray = npt.NDArray[np.float64]


class PerceivedHead:
    """Tracks the observed head for the separation rows.

    Args:
        config: The controller's parameters (its tracker configuration).
        constants: :func:`~qp_psdapf.qp.hand_perception.perceive_hand`'s constants
            (the separation's :math:`Z_d`, the tracker's nominal age, the delay window).
        default: Where the scene puts the head [m], or ``None`` (no head until seen).

    Attributes:
        position: Where the head is at the last :meth:`see` [m], or ``None``.
        velocity: Its velocity [m/s] (zero while lost).
        uncertainty: Its uncertainty [m] (the track's room, the reachable set once lost).
    """

    def __init__(
        self, config: ControllerConfig, constants: FloatArray, default: FloatArray | None
    ) -> None:
        self.tracker = HandTracker(config.tracker) if config.tracker is not None else None
        self._constants = constants
        self._default = default
        self._out = np.zeros(hp.OUT_SIZE)
        self.reset()

    def reset(self) -> None:
        """Forget the head."""
        if self.tracker is not None:
            self.tracker.reset()
        self.position = self._default
        self.velocity = np.zeros(3)
        self.uncertainty = 0.0
        self._previous: tuple[float, FloatArray] | None = None

    def see(self, head: TrackedPoint | None, now: float) -> None:
        """Take this tick's head measurement (``None``: none) and estimate the head at ``now`` [s].

        A measurement whose time or position is not finite, or whose time is after
        ``now``, is not believed.
        """
        t, position = math.inf, None
        if head is not None:
            t = float(head.t)
            position = three_floats(head.position)
        if position is None or not math.isfinite(position[0] + position[1] + position[2] + t):
            t, position = math.inf, None  # not believed: the track only ages
        if self.tracker is None:
            self._believe(head, t, position, now)
            return
        x, y, z = (math.nan,) * 3 if position is None else position
        out = self._out
        code = perceive_hand(*self.tracker.arrays, t, x, y, z, now, self._constants, out)
        if code == hand_filter.NONE:
            return
        values = out.tolist()
        self.position = np.array(values[0:3])
        self.velocity = np.array(values[3:6])
        self.uncertainty = values[hp.HAND_UNCERTAINTY]

    def _believe(
        self,
        head: TrackedPoint | None,
        t: float,
        position: tuple[float, float, float] | None,
        now: float,
    ) -> None:
        """Without a tracker: the measurement as given.

        A velocity that is not given or not finite is the successive positions'.
        """
        previous = self._previous
        if head is None or position is None or t > now + 1e-9:
            return
        if previous is not None and t < previous[0]:
            return  # older than the one believed
        at = np.array(position)
        given = three_floats(head.velocity) if head.velocity is not None else None
        if given is not None and math.isfinite(given[0] + given[1] + given[2]):
            self.velocity = np.array(given)
        elif previous is not None and t > previous[0]:
            self.velocity = (at - previous[1]) * (1.0 / (t - previous[0]))
        self.position = at
        self._previous = (t, at)


__all__ = ["PerceivedHead"]
