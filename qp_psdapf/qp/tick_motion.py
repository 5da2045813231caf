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
) -> tuple[FloatArray, FloatArray, FloatArray]:
    r"""``(dq, qdot, q_target)`` of the tick, fresh arrays.

    Args:
        dq: The tick's :math:`\Delta q` [rad, m].
        lower: The joint box's lower side :math:`\underline{b}` (read when ``clamp``).
        upper: Its upper side :math:`\overline{b}`.
        clamp: Whether ``dq`` is the QP's answer, to be kept inside the box.
        q: The joints at the tick [rad, m].
        dt: The control period [s].
    """
    n = dq.shape[0]
    motion, qdot, target = np.empty(n), np.empty(n), np.empty(n)
    for j in range(n):
        value = dq[j]
        if clamp:
            value = max(value, lower[j])  # np.maximum's, for finite values
            value = min(value, upper[j])
        motion[j] = value
        qdot[j] = value / dt
        target[j] = q[j] + value
    return motion, qdot, target


__all__ = ["tick_motion"]
