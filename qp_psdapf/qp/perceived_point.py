r"""A tracked point of the person other than the hand (the head, the elbow), as perceived.

With a tracker configuration the point's measurements go through a tracker of their
own, the hand's filter (:class:`~qp_psdapf.human.tracking.HandTracker`), stepped with
the hand's (:func:`~.person_perception.perceive_person`), so the point is held to the
same worst plausible case as the hand: a measurement no person could have moved it to
is an outlier, a late one leaves room for the speed gained unseen, and a point no
longer measured (a lost track) may be anywhere in a set growing at :math:`v_{h,max}`:

.. math::

    u = r + \max(3\sigma - Z_d, 0),

with :math:`r` the track's room and :math:`\sigma` the measured noise, as for the hand
(:mod:`~qp_psdapf.qp.hand_perception`). Before the first measurement the point is at
its default (the scene's head) widened by its room (anywhere within it: unknown means
dangerous), or unknown. Without a tracker configuration the point is
believed as given (:meth:`PerceivedPoint.believe`): its last finite position, its
velocity (the successive positions' when none is given).

The point's state is a row of the person's arrays (layout in
:mod:`~.person_perception`), which the compiled call writes.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.vectors import finite_three_floats, three_floats
from . import person_perception as ppc
from .values import TrackedPoint

FloatArray = npt.NDArray[np.float64]

#: A measurement row (:func:`~.hand_perception.perceive_points`) of a point not given.
NOT_GIVEN = (math.inf, math.nan, math.nan, math.nan, 0.0)
_NAN3 = (math.nan, math.nan, math.nan)


def measurement_row(point: TrackedPoint | None) -> tuple[float, float, float, float, float]:
    """``(t, x, y, z, given)``: this tick's measurement of a point, for its tracker.

    A position that is not three numbers is NaN (not believed, as a non-finite one or
    one from after the tick: the tracker only ages); ``None`` is :data:`NOT_GIVEN`.
    The time was checked to be a number (:func:`~.values.checked_observation`).
    """
    if point is None:
        return NOT_GIVEN
    x, y, z = three_floats(point.position) or _NAN3
    return float(point.t), x, y, z, 1.0


class PerceivedPoint:
    """One observed point of the person (the head, the elbow) for the separation rows.

    Args:
        state: Its row of the person's arrays (``POINT_SIZE`` entries), kept as a view.
        default: Where the point is before it is seen [m] (the scene's head), or
            ``None`` (unknown until seen).
        room: How far from ``default`` the point may be before it is seen [m]: its
            uncertainty until then.
    """

    def __init__(self, state: FloatArray, default: FloatArray | None, room: float = 0.0) -> None:
        if state.shape != (ppc.POINT_SIZE,):
            raise ConfigError(f"a point's state has {ppc.POINT_SIZE} entries, got {state.shape}")
        if not (math.isfinite(room) and room >= 0.0):
            raise ConfigError(f"a point's room must be finite and >= 0, got {room!r}")
        self._state = state
        self._default = default
        self._room = float(room)
        self.reset()

    def reset(self) -> None:
        """Forget the point."""
        state = self._state
        state[:] = 0.0
        if self._default is not None:
            state[ppc.POSITION : ppc.POSITION + 3] = self._default
            state[ppc.KNOWN] = 1.0
            state[ppc.UNCERTAINTY] = self._room
        self._previous: tuple[float, FloatArray] | None = None

    @property
    def position(self) -> FloatArray | None:
        """Where the point is at the last tick [m], or ``None`` (never seen, no default)."""
        if self._state[ppc.KNOWN] == 0.0:
            return None
        return self._state[ppc.POSITION : ppc.POSITION + 3].copy()

    @property
    def velocity(self) -> FloatArray:
        """Its velocity [m/s] (zero while lost)."""
        return self._state[ppc.VELOCITY : ppc.VELOCITY + 3].copy()

    @property
    def uncertainty(self) -> float:
        """Its uncertainty [m] (the track's room, the reachable set once lost)."""
        return float(self._state[ppc.UNCERTAINTY])

    def believe(self, point: TrackedPoint | None, now: float) -> None:
        """Without a tracker: take this tick's measurement (``None``: none) as given.

        A measurement whose time or position is not finite, whose time is after ``now``
        [s] or before the one believed, is not believed. A velocity that is not given
        or not finite is the successive positions'.
        """
        if point is None:
            return
        t = float(point.t)
        position = finite_three_floats(point.position)
        previous = self._previous
        if position is None or not math.isfinite(t) or t > now + 1e-9:
            return
        if previous is not None and t < previous[0]:
            return  # older than the one believed
        at = np.array(position)
        velocity = believed_velocity(point, t, at, previous, self.velocity)
        state = self._state
        state[ppc.POSITION : ppc.POSITION + 3] = at
        state[ppc.VELOCITY : ppc.VELOCITY + 3] = velocity
        state[ppc.UNCERTAINTY] = 0.0  # believed as given
        state[ppc.KNOWN] = 1.0
        self._previous = (t, at)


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


__all__ = ["NOT_GIVEN", "PerceivedPoint", "believed_velocity", "measurement_row"]
