r"""The rows of the human-separation limit, compiled, and the record of one row.

:func:`separation_rows` writes, for each chosen robot–part pair, the damper row of
:class:`~qp_psdapf.qp.limits.HumanSeparationLimit` (its docstring has the equation):
the protective distance from the part's approach speed, the evasion room its witness
point has along the normal, the part's uncertainty, and the closing-only coefficient.

The arm's measured closing speed past its command (the carry-on) counts at most
:data:`FASTEST_BODY_SPEED` too, and a reading that gives no number counts as that.

A part said to move faster than the largest human speed :math:`v_{max}` the limit is
built for moves in no way a person does: its velocity is not believed, and it is kept
from as if coming straight at the robot at :math:`\max(v_{max}, -n^\top v_h)` (at most
:data:`FASTEST_BODY_SPEED`), never as leaving. Believed as given, a velocity of a
thousand metres a second away from the arm would let the row's gap close by ten
metres a tick.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
import numpy.typing as npt

from ...human.bodies import PREDICTED
from ..separation import approach_lag, evasion_room

FloatArray = npt.NDArray[np.float64]

#: The approach speed a part whose velocity is not believed is kept from at most [m/s]:
#: the fastest a person's limb moves (a trained punch, about 10 m/s). It keeps the
#: rows' numbers in a range the solvers take.
FASTEST_BODY_SPEED = 10.0


class HumanSeparationRow(NamedTuple):
    """One active row of :class:`HumanSeparationLimit`, for reporting and tests.

    Attributes:
        robot_geom: Robot geom id.
        part: Index of the body part in the :class:`HumanBodies` value.
        kind: The part's kind (``"measured"``, ``"predicted"`` or ``"path"``).
        distance: Surface distance [m] (negative: penetration).
        bound: The protective distance the row keeps, without the robot-speed share [m].
        robot_point: Witness point on the robot [m].
        human_point: Witness point on the part [m].
        normal: Unit vector from the robot point towards the part.
    """

    robot_geom: int
    part: int
    kind: str
    distance: float
    bound: float
    robot_point: FloatArray
    human_point: FloatArray
    normal: FloatArray


@numba.njit(cache=True, inline="always")
def separation_rows(
    distance: FloatArray,
    normal: FloatArray,
    part: npt.NDArray[np.intp],
    gradient: FloatArray,
    velocity: FloatArray,
    kind: npt.NDArray[np.intp],
    uncertainty: FloatArray,
    acceleration: FloatArray,
    robot_velocity: FloatArray,
    params: FloatArray,
    G: FloatArray,
    h: FloatArray,
    bound: FloatArray,
) -> None:
    r"""The rows of :class:`HumanSeparationLimit` for the chosen pairs (its docstring).

    Args:
        distance: Surface distance of each chosen pair [m], (k,).
        normal: Unit normal from the robot towards the part, (k, 3).
        part: Part of each pair, (k,).
        gradient: :math:`\partial d / \partial q` of each pair, (k, nv).
        velocity: Velocity of each part [m/s], (P, 3).
        kind: Kind of each part (index in ``PART_KINDS``), (P,).
        uncertainty: Uncertainty of each part [m], (P,).
        acceleration: Acceleration limit of each degree of freedom [rad/s², m/s²], (nv,).
        robot_velocity: The joints' measured velocity and the last command's [rad/s,
            m/s], (2, nv).
        params: ``(T_r + T_s, C + Z_d + Z_r, floor, min human speed, unseen speed,
            evasion share, evasion cap, gain, gain (T_r + T_s/2)/dt, dt, v_max, lag
            speed, T_r + T_s/2)``, the last without the perception's extra delay (the
            arm's carry-on: the robot's share for the measured closing speed past the
            commanded one, ``robot_velocity``); a part faster than ``v_max`` [m/s] (or
            of no number speed) is taken as coming at the robot (the module
            docstring); one approaching may be the lag speed [m/s] faster than tracked
            (:func:`~qp_psdapf.qp.separation.approach_lag`).
        G: Written, (k, nv).
        h: Written, (k,).
        bound: Written: the protective distance of each row [m], (k,).
    """
    k_human, constant, floor, speed_floor = params[0], params[1], params[2], params[3]
    unseen, share, cap, gain = params[4], params[5], params[6], params[7]
    robot_coefficient, dt, believable, lag = params[8], params[9], params[10], params[11]
    nv = gradient.shape[1]
    carry_time = params[12]
    for row in range(distance.shape[0]):
        j = part[row]
        closing = 0.0  # > 0: moving away; a predicted part is where it will be: still
        if kind[j] != PREDICTED:
            v0, v1, v2 = velocity[j, 0], velocity[j, 1], velocity[j, 2]
            closing = normal[row, 0] * v0 + normal[row, 1] * v1 + normal[row, 2] * v2
            if not v0 * v0 + v1 * v1 + v2 * v2 <= believable * believable:
                coming = -closing if -closing <= FASTEST_BODY_SPEED else FASTEST_BODY_SPEED
                closing = -coming if coming >= believable else -believable
        approach = max(-closing, speed_floor) + unseen + approach_lag(-closing, lag)
        reach = 0.0  # the acceleration the witness point can reach along the normal
        measured = 0.0  # the witness point's approach, measured and commanded [m/s]
        commanded = 0.0
        for dof in range(nv):
            reach += abs(gradient[row, dof]) * acceleration[dof]
            measured -= gradient[row, dof] * robot_velocity[0, dof]
            commanded -= gradient[row, dof] * robot_velocity[1, dof]
        carry = measured - max(commanded, 0.0)
        if not carry <= FASTEST_BODY_SPEED:  # no arm is faster; NaN: unknown, the worst
            carry = FASTEST_BODY_SPEED
        b = k_human * approach + constant + evasion_room(approach, reach, share, cap)
        if carry > 0.0:
            b += carry * carry_time
        b = max(b, floor) + uncertainty[j]
        bound[row] = b
        h_row = gain * (distance[row] - b) + closing * dt
        h[row] = h_row
        # Only the robot's closing speed enlarges the bound.
        coefficient = -1.0 - robot_coefficient if h_row >= 0.0 else -1.0
        for dof in range(nv):
            G[row, dof] = coefficient * gradient[row, dof]


__all__ = ["FASTEST_BODY_SPEED", "HumanSeparationRow", "separation_rows"]
