r"""The tick's motion as the command gives it, in one compiled call.

.. math::

    \Delta q = \min(\max(\Delta q_{QP}, \underline{b}), \overline{b}), \qquad
    \dot q = \Delta q / \Delta t, \qquad q_{target} = q + \Delta q

The solver's tolerance may leave a joint a hair past the box it solved in
(:math:`[\underline{b}, \overline{b}]`, the joint box of the tick); a fall-back motion
(holding still, the retreat) is taken as it is.
"""

from __future__ import annotations

import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@numba.njit(cache=True)
def tick_motion(
    dq: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    clamp: bool,
    q: FloatArray,
    dt: float,
    out: FloatArray,
) -> None:
    r"""``(dq, qdot, q_target)`` of the tick into the rows of ``out``.

    The caller makes ``out``: an array a compiled call returns carries a dtype numba
    unpickles each time (about 0.5 µs an array), not numpy's own.

    Args:
        dq: The tick's :math:`\Delta q` [rad, m].
        lower: The joint box's lower side :math:`\underline{b}` (read when ``clamp``).
        upper: Its upper side :math:`\overline{b}`.
        clamp: Whether ``dq`` is the QP's answer, to be kept inside the box.
        q: The joints at the tick [rad, m].
        dt: The control period [s].
        out: Written, (3, n): the motion, its rate [rad/s, m/s] and the target [rad, m].
    """
    motion, qdot, target = out[0], out[1], out[2]
    for j in range(dq.shape[0]):
        value = dq[j]
        if clamp:
            value = max(value, lower[j])  # np.maximum's, for finite values
            value = min(value, upper[j])
        motion[j] = value
        qdot[j] = value / dt
        target[j] = q[j] + value


__all__ = ["tick_motion"]
