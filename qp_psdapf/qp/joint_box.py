r"""The joint box: positions and speeds fused into bounds on :math:`\Delta q`.

With it, the cost that brings a joint read outside its range back.

.. math::

    \operatorname{clip}(k (q_{min} - q), -\bar v \Delta t, 0) \le \Delta q
        \le \operatorname{clip}(k (q_{max} - q), 0, \bar v \Delta t)

Both ends stay within the velocity limit, and standing still is always in the box:
a joint read outside its range may not go further out, but is not forced back (that
would make the QP infeasible against the other rows); the range-recovery cost
:math:`\tfrac12 w_r (\Delta q_j - r_j)^2`, with
:math:`r_j = \operatorname{clip}(k (q_{lim} - q_j), \pm \bar v_j \Delta t)` towards the
violated limit, brings it back at most at its (scaled) speed limit, as fast as the
hard rows allow.
"""

from __future__ import annotations

import mink
import mujoco
import numba
import numpy as np
import numpy.typing as npt

from .limits import NO_BOUND

FloatArray = npt.NDArray[np.float64]


class JointBox:
    """mink's ``ConfigurationLimit`` and the scaled velocities as one box, per dof.

    Args:
        model: The MuJoCo model.
        configuration_limit: mink's joint position limit (its gain :math:`k` and ranges).
        range_recovery_cost: :math:`w_r` [1/rad²]; 10, ten times the attraction's weight.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        configuration_limit: mink.ConfigurationLimit,
        range_recovery_cost: float = 10.0,
    ) -> None:
        nv = model.nv
        qpos_of_dof = np.zeros(nv, dtype=int)
        for j in range(model.njnt):
            qpos_of_dof[model.jnt_dofadr[j]] = model.jnt_qposadr[j]
        limit = configuration_limit
        self.gain = float(limit.gain)
        self.lower = np.full(nv, -NO_BOUND)
        self.upper = np.full(nv, NO_BOUND)
        if limit.indices.size:
            qpos = qpos_of_dof[limit.indices]
            self.lower[limit.indices] = limit.lower[qpos]
            self.upper[limit.indices] = limit.upper[qpos]
        self.range_recovery_cost = float(range_recovery_cost)
        #: Whether a joint was out of its range at the last :meth:`write`.
        self.out_of_range = False

    def write(
        self, q: FloatArray, speed: FloatArray, factor: float, lo: FloatArray, hi: FloatArray
    ) -> None:
        r"""The box for joints at ``q`` into ``lo``, ``hi``.

        Args:
            q: The joints [rad, m].
            speed: The joints' speed limits :math:`\bar v` [rad/s, m/s].
            factor: What makes them per-tick displacements: the period times the
                speed scale [s].
            lo: Written, the lower bounds.
            hi: Written, the upper bounds.
        """
        self.out_of_range = box_bounds(self.lower, self.upper, self.gain, q, speed, factor, lo, hi)

    def add_recovery(
        self, q: FloatArray, velocity: FloatArray, scale: float, P: FloatArray, c: FloatArray
    ) -> None:
        """Add the range-recovery cost (times ``scale``) of every joint out of range.

        Call after :meth:`write` for the same ``q``.
        """
        if not self.out_of_range:
            return
        below = q < self.lower
        above = q > self.upper
        if not (below.any() or above.any()):
            return
        w = self.range_recovery_cost * scale
        for j in np.flatnonzero(below | above).tolist():
            limit = self.lower[j] if below[j] else self.upper[j]
            target = min(max(self.gain * (limit - q[j]), -velocity[j]), velocity[j])
            P[j, j] += w
            c[j] -= w * target


@numba.njit(cache=True)
def box_bounds(
    lower: FloatArray,
    upper: FloatArray,
    gain: float,
    q: FloatArray,
    speed: FloatArray,
    factor: float,
    lo: FloatArray,
    hi: FloatArray,
) -> bool:
    r"""The box of the module docstring into ``lo`` and ``hi``, :math:`\bar v \Delta t = f \bar v`.

    Args:
        lower: :math:`q_{min}` per dof [rad, m].
        upper: :math:`q_{max}` per dof [rad, m].
        gain: :math:`k`, mink's configuration-limit gain.
        q: The joints [rad, m].
        speed: :math:`\bar v` per dof [rad/s, m/s].
        factor: :math:`f`, the period times the speed scale [s].
        lo: Written, the lower bounds.
        hi: Written, the upper bounds.

    Returns:
        Whether some joint is out of its range.
    """
    outside = False
    for j in range(q.shape[0]):
        velocity = factor * speed[j]
        lo[j] = min(max((lower[j] - q[j]) * gain, -velocity), 0.0)
        hi[j] = min(max((upper[j] - q[j]) * gain, 0.0), velocity)
        outside = outside or q[j] < lower[j] or q[j] > upper[j]
    return outside


__all__ = ["JointBox", "box_bounds"]
