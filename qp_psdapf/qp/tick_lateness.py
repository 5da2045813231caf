r"""How much later than the control period the ticks come.

The protective distance counts one control period :math:`\Delta t` in its reaction
time :math:`T_r`. A tick that comes later leaves the arm holding its last target while
the person moves on, as a late perception does, so the ticks' lateness lengthens
:math:`T_r` as the perception's does (``HumanBodies.extra_delay``). Which tick comes
late next is not known: the lateness is that of the latest tick over the last
``window``,

.. math::

    \delta = \min\big(\max_{k \in \text{window}} (t_k - t_{k-1}) - \Delta t,\ \delta_{max}\big)^+,

rounded up to the millisecond (so that ticks on time, whose periods differ from
:math:`\Delta t` by rounding only, leave it at zero, and the rows' constants are not
recomputed for a jitter of microseconds).
"""

from __future__ import annotations

import math
from collections import deque

#: The most the ticks' lateness lengthens the reaction time by [s] (the perception's cap).
MAX_TICK_LATENESS = 0.5
#: Lateness is counted in steps of [s]; periods within a microsecond of ``dt`` are on time.
_STEP, _ON_TIME = 1e-3, 1e-6


class TickLateness:
    """The lateness of the recent ticks, for the reaction time.

    Args:
        dt: The configured control period [s].
        window: How long a late tick is remembered [s]; 1 s.
    """

    def __init__(self, dt: float, window: float = 1.0) -> None:
        self.dt = float(dt)
        self.window = float(window)
        self.reset()

    def reset(self) -> None:
        """Forget the ticks."""
        self._previous: float | None = None
        self._late: deque[tuple[float, float]] = deque()  # (tick time, lateness), decreasing
        self.lateness = 0.0

    def see(self, now: float) -> float:
        r"""Take the tick at ``now`` [s]; return the lateness :math:`\delta` [s]."""
        previous, self._previous = self._previous, now
        late = self._late
        if previous is not None:
            excess = now - previous - self.dt - _ON_TIME
            if excess > 0.0:
                step = min(math.ceil(excess / _STEP) * _STEP, MAX_TICK_LATENESS)
                while late and late[-1][1] <= step:
                    late.pop()  # a smaller lateness before a larger one never counts again
                late.append((now, step))
        while late and now - late[0][0] > self.window:
            late.popleft()
        self.lateness = late[0][1] if late else 0.0
        return self.lateness


__all__ = ["MAX_TICK_LATENESS", "TickLateness"]
