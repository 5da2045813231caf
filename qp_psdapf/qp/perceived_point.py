r"""A tracked point of the person other than the hand (the head, the elbow), as perceived.

With a tracker configuration the point's measurements go through a tracker of their
own, the hand's filter (:class:`~qp_psdapf.human.tracking.HandTracker`), so the point
is held to the same worst plausible case as the hand: a measurement no person could
have moved it to is an outlier, a late one leaves room for the speed gained unseen, and
a point no longer measured (a lost track) may be anywhere in a set growing at
:math:`v_{h,max}`:

.. math::

    u = r + \max(3\sigma - Z_d, 0),

with :math:`r` the track's room and :math:`\sigma` the measured noise, as for the hand
(:mod:`~qp_psdapf.qp.hand_perception`). Before the first measurement the point is at
its default (the scene's head), or unknown. Without a tracker configuration the point is
believed as given: its last finite position, its velocity (the successive positions'
when none is given).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..core.vectors import finite_three_floats
from ..human import hand_filter
from ..human.tracking import HandTracker
from . import hand_perception as hp
from .config import ControllerConfig
from .hand_perception import perceive_hand
from .values import TrackedPoint

FloatArray = npt.NDArray[np.float64]


class PerceivedPoint:
    """Tracks one observed point of the person (the head, the elbow) for the separation rows.

    Args:
        config: The controller's parameters (its tracker configuration).
        constants: :func:`~qp_psdapf.qp.hand_perception.perceive_hand`'s constants
            (the separation's :math:`Z_d`, the tracker's nominal age, the delay window).
        default: Where the point is before it is seen [m] (the scene's head), or
            ``None`` (unknown until seen).
        tracker: The tracker to use (a row of the person's
            :class:`~qp_psdapf.human.tracker_bank.TrackerBank`); default one of its own
            when the configuration has a tracker.

    Attributes:
        position: Where the point is at the last :meth:`see` [m], or ``None``.
        velocity: Its velocity [m/s] (zero while lost).
        uncertainty: Its uncertainty [m] (the track's room, the reachable set once lost).
    """

    def __init__(
        self,
        config: ControllerConfig,
        constants: FloatArray,
        default: FloatArray | None,
        tracker: HandTracker | None = None,
    ) -> None:
        if tracker is None and config.tracker is not None:
            tracker = HandTracker(config.tracker)
        self.tracker = tracker
        self._constants = constants
        self._default = default
        self._out = np.zeros(hp.OUT_SIZE)
        self.reset()

    def reset(self) -> None:
        """Forget the point."""
        if self.tracker is not None:
            self.tracker.reset()
        self.position = self._default
        self.velocity = np.zeros(3)
        self.uncertainty = 0.0
        self._previous: tuple[float, FloatArray] | None = None
        self._seen = False

    def see(self, point: TrackedPoint | None, now: float) -> None:
        """Take this tick's measurement (``None``: none) and estimate the point at ``now`` [s].

        A measurement whose time or position is not finite, or whose time is after
        ``now``, is not believed.
        """
        measured = self._measured(point)
        if measured is None:
            return  # never measured: nothing to age
        t, position = measured
        if self.tracker is None:
            self._believe(point, t, position, now)
            return
        x, y, z = (math.nan,) * 3 if position is None else position
        out = self._out
        self.take(perceive_hand(*self.tracker.arrays, t, x, y, z, now, self._constants, out), out)

    def measurement(self, point: TrackedPoint | None) -> tuple[float, float, float, float] | None:
        """``(t, x, y, z)`` for the tracker from this tick's ``point``, or ``None`` (nothing to do).

        For a caller that steps the tracker itself (:meth:`see` does it all): a point not
        believed is ``(inf, nan, nan, nan)`` (the track only ages); then :meth:`take`.
        """
        measured = self._measured(point)
        if measured is None:
            return None
        t, position = measured
        x, y, z = (math.nan,) * 3 if position is None else position
        return t, x, y, z

    def take(self, code: int, out: FloatArray) -> None:
        """The tracker's estimate: ``code`` its state, ``out`` :func:`perceive_hand`'s."""
        if code in (hand_filter.NONE, hp.NOT_STEPPED):
            return
        self._seen = True
        values = out.tolist()
        self.position = np.array(values[0:3])
        self.velocity = np.array(values[3:6])
        self.uncertainty = values[hp.HAND_UNCERTAINTY]

    def _measured(
        self, point: TrackedPoint | None
    ) -> tuple[float, tuple[float, float, float] | None] | None:
        """``(t, position)`` of ``point`` (``(inf, None)`` when not believed), or ``None``."""
        if point is None and not self._seen:
            return None
        t, position = math.inf, None
        if point is not None:
            t = float(point.t)
            position = finite_three_floats(point.position)
        if position is None or not math.isfinite(t):
            t, position = math.inf, None  # not believed: the track only ages
        return t, position

    def _believe(
        self,
        point: TrackedPoint | None,
        t: float,
        position: tuple[float, float, float] | None,
        now: float,
    ) -> None:
        """Without a tracker: the measurement as given.

        A velocity that is not given or not finite is the successive positions'.
        """
        previous = self._previous
        if point is None or position is None or t > now + 1e-9:
            return
        if previous is not None and t < previous[0]:
            return  # older than the one believed
        at = np.array(position)
        self.velocity = believed_velocity(point, t, at, previous, self.velocity)
        self.position = at
        self._previous = (t, at)
        self._seen = True


def believed_velocity(
    point: TrackedPoint,
    t: float,
    position: FloatArray,
    previous: tuple[float, FloatArray] | None,
    last: FloatArray,
) -> FloatArray:
    """A point's velocity without a tracker [m/s].

    The given one when it is finite, else the successive positions' (``previous``: the
    last believed ``(t, position)``), else ``last``.
    """
    given = finite_three_floats(point.velocity) if point.velocity is not None else None
    if given is not None:
        return np.array(given)
    if previous is not None and t > previous[0]:
        return (position - previous[1]) * (1.0 / (t - previous[0]))
    return last


__all__ = ["PerceivedPoint", "believed_velocity"]
