r"""The protective separation distance of ISO/TS 15066 speed and separation monitoring.

.. math::

    S_p = S_h + S_r + S_s + C + Z_d + Z_r

with, for a human approaching at speed :math:`v_h` and the robot approaching at
:math:`v_r` (both along the line between them),

.. math::

    S_h = v_h (T_r + T_s), \qquad S_r = v_r T_r, \qquad S_s = v_r T_s / 2,

:math:`T_r` the reaction time of the whole system (perception latency plus one
control period), :math:`T_s` the robot's stopping time (constant deceleration),
:math:`C` the intrusion distance, :math:`Z_d` and :math:`Z_r` the position
uncertainties of the human (sensing) and of the robot. The hard floor
:math:`d_{min}` applies to the *true* separation, so the bound on a *measured*
distance is never below :math:`d_{min} + Z_d + Z_r` (:attr:`ProtectiveSeparation.floor`):

.. math::

    S = \max(S_p,\ d_{min} + Z_d + Z_r)

The robot's share :math:`S_r + S_s = (T_r + T_s/2)\, v_r` is linear in the robot's
approach speed, so :class:`~qp_psdapf.qp.limits.HumanSeparationLimit` keeps it as
part of the constraint (the faster the robot closes, the farther it must stay)
instead of fixing :math:`v_r` in advance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError

FloatArray = npt.NDArray[np.float64]


#: The tracked approach speeds [m/s] over which a part comes to count as approaching,
#: and so as possibly faster than tracked (:func:`approach_lag`): from none at the
#: first to all at the second (a resting hand's tracked speed is noise below 0.1).
LAG_FROM, LAG_TO = 0.1, 0.3


@numba.njit(cache=True)
def approach_lag(approach: float, lag_speed: float) -> float:
    r"""How much faster than tracked a part approaching at ``approach`` may be [m/s].

    A tracked velocity lags a hand speeding up (the frames' age, the filter's
    smoothing): a part coming at the robot may be :math:`a_{h,max} \tau_{lag}` faster
    (``lag_speed``) than tracked. A part at rest, or leaving, is not taken as faster
    (its start is the hand's path's to cover); between :data:`LAG_FROM` and
    :data:`LAG_TO` the lag ramps in, so the bound is continuous in the speed.
    """
    if approach <= LAG_FROM or lag_speed <= 0.0:
        return 0.0
    if approach >= LAG_TO:
        return lag_speed
    return lag_speed * (approach - LAG_FROM) / (LAG_TO - LAG_FROM)


@numba.njit(cache=True)
def evasion_room(speed: float, acceleration: float, share: float, cap: float) -> float:
    r"""The evasion term :math:`\min(v^2 / (2 \eta a_n), cap)`, 0 for :math:`v \le 0` [m].

    The one home of the formula: :meth:`ProtectiveSeparation.evasion_term` and the
    compiled separation rows both call it.
    """
    if speed <= 0.0:
        return 0.0
    room = share * acceleration
    if room <= 0.0:
        return cap
    return min(speed * speed / (2.0 * room), cap)


@dataclass(frozen=True)
class ProtectiveSeparation:
    r"""Parameters of the protective separation distance, with units.

    The defaults describe TIAGo tracking a hand with an RGB-D camera at 30 Hz and a
    100 Hz controller.

    Attributes:
        reaction_time: :math:`T_r`, perception latency plus one control period [s].
            0.05 s: a 33 ms camera frame and a 10 ms control tick, rounded up.
        stopping_time: :math:`T_s`, the time the arm takes to stop from the speeds
            this controller commands (at most 0.3 m/s at the tool) [s]. 0.15 s.
        intrusion: :math:`C`, how far a body part can reach past the tracked point
            before detection [m]. 0: the hand itself is tracked and modelled as a
            sphere, the forearm as a capsule.
        human_uncertainty: :math:`Z_d`, hand position uncertainty [m]. 0.02 m.
        robot_uncertainty: :math:`Z_r`, tool position uncertainty (joint encoders,
            link flexibility, the fitted capsules' fit) [m]. 0.005 m.
        d_min: The hard floor of the true separation [m]; the bound on a measured
            distance is never below ``d_min + human_uncertainty + robot_uncertainty``
            (:attr:`floor`). 0.05 m.
        min_human_speed: Floor on the human approach speed used in :math:`S_h` [m/s];
            0 uses the measured approach speed only.
        max_human_speed: Largest hand speed the controller is built for [m/s]; sets
            the detection distance. 2.0 m/s, the ISO 13855 hand-approach speed.
        evasion_share: Share of a witness point's acceleration capability the
            evasion term counts on [-] (the other joints are busy with the task and
            with the other rows). 0.5.
        evasion_cap: Largest evasion term [m]: a pair whose witness point can hardly
            accelerate along its normal (the torso lift, sideways) cannot evade
            anyway. 0.15 m.
        velocity_lag: :math:`\tau_{lag}`, how long a tracked approach speed lags a
            hand speeding up [s]: a part approaching faster than 0.3 m/s is kept
            from as if :math:`a_{h,max} \tau_{lag}` faster (:func:`approach_lag`).
            0 (the default): as tracked. In a 2 m/s strike (19 m/s² at its peak) the
            tracked speed ran 0.5-0.65 m/s behind the hand's. Measured (docs/results.md,
            2026-12-25): 0.1 s took the strikes judged avoidable from 6 to 3 of 2800
            and those below d_min from 83 to 65, but the arm no longer reached its goal
            in ``head_turn`` and Monte Carlo success fell from 0.933 to 0.921; 0.05 s
            kept ``head_turn`` but let one two-handed strike through.
    """

    reaction_time: float = 0.05
    stopping_time: float = 0.15
    intrusion: float = 0.0
    human_uncertainty: float = 0.02
    robot_uncertainty: float = 0.005
    d_min: float = 0.05
    min_human_speed: float = 0.0
    max_human_speed: float = 2.0
    evasion_share: float = 0.5
    evasion_cap: float = 0.15
    velocity_lag: float = 0.0

    def __post_init__(self) -> None:
        for name in (
            "reaction_time",
            "stopping_time",
            "intrusion",
            "human_uncertainty",
            "robot_uncertainty",
            "min_human_speed",
            "velocity_lag",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"ProtectiveSeparation.{name} must be >= 0, got {value!r}")
        if not (math.isfinite(self.d_min) and self.d_min > 0.0):
            raise ConfigError(f"ProtectiveSeparation.d_min must be > 0, got {self.d_min!r}")
        if not (0.0 < self.evasion_share <= 1.0):
            raise ConfigError(
                f"ProtectiveSeparation.evasion_share must be in (0, 1], got {self.evasion_share!r}"
            )
        if not (math.isfinite(self.evasion_cap) and self.evasion_cap >= 0.0):
            raise ConfigError(
                f"ProtectiveSeparation.evasion_cap must be >= 0, got {self.evasion_cap!r}"
            )
        if not (self.max_human_speed > 0.0 and self.max_human_speed >= self.min_human_speed):
            raise ConfigError(
                "ProtectiveSeparation.max_human_speed must be > 0 and >= min_human_speed"
            )

    @property
    def floor(self) -> float:
        r"""The smallest bound on a measured distance, :math:`d_{min} + Z_d + Z_r` [m].

        With only :math:`d_{min}` the position uncertainties would be spent inside the
        floor: a hand 3 mm noisier or 1.5 cm later than measured would put the true
        separation below :math:`d_{min}` (we saw 4.6 cm with a 5 cm floor before).
        """
        return self.d_min + self.human_uncertainty + self.robot_uncertainty

    @property
    def robot_speed_coefficient(self) -> float:
        r""":math:`(S_r + S_s) / v_r = T_r + T_s / 2` [s]."""
        return self.reaction_time + 0.5 * self.stopping_time

    def human_term(self, human_approach_speed: float) -> float:
        """:math:`S_h` for a hand approaching at this speed (negative: receding) [m]."""
        v_h = max(human_approach_speed, self.min_human_speed, 0.0)
        return v_h * (self.reaction_time + self.stopping_time)

    def evasion_term(self, human_approach_speed: float, acceleration: float) -> float:
        r"""The room the robot needs to reach the approach speed, :math:`v^2 / (2 \eta a_n)` [m].

        Args:
            human_approach_speed: :math:`v`, speed of the body towards the robot [m/s].
            acceleration: :math:`a_n`, the acceleration the robot's witness point can
                reach along the pair's normal [m/s²].

        Returns:
            At most :attr:`evasion_cap`; 0 for a receding body.
        """
        return float(
            evasion_room(human_approach_speed, acceleration, self.evasion_share, self.evasion_cap)
        )

    def static_part(self, human_approach_speed: float) -> float:
        r"""The part of :math:`S_p` that does not depend on the robot's speed [m].

        :math:`\max(d_{min} + Z_d + Z_r,\ S_h + C + Z_d + Z_r)`.
        """
        return max(
            self.floor,
            self.human_term(human_approach_speed)
            + self.intrusion
            + self.human_uncertainty
            + self.robot_uncertainty,
        )

    def static_part_array(self, human_approach_speed: npt.ArrayLike) -> FloatArray:
        """:meth:`static_part` for an array of approach speeds [m]."""
        v_h = np.maximum(
            np.asarray(human_approach_speed, dtype=float), max(self.min_human_speed, 0.0)
        )
        constant = self.intrusion + self.human_uncertainty + self.robot_uncertainty
        return np.asarray(
            np.maximum(self.floor, v_h * (self.reaction_time + self.stopping_time) + constant)
        )

    def distance(self, human_approach_speed: float, robot_approach_speed: float) -> float:
        """The protective separation distance :math:`S_p` [m], never below :attr:`floor`.

        Args:
            human_approach_speed: Speed of the hand towards the robot [m/s].
            robot_approach_speed: Speed of the robot towards the hand [m/s].
        """
        robot = max(robot_approach_speed, 0.0) * self.robot_speed_coefficient
        return max(self.floor, self.static_part(human_approach_speed) + robot)

    def detection_distance(self, dt: float, robot_speed: float) -> float:
        """Distance beyond which a robot-human pair can be ignored for one tick [m].

        The bound at the largest hand and robot speeds plus what both can travel in
        one tick: a pair farther apart than this cannot reach its bound before the
        next tick sees it.

        Args:
            dt: Control period [s].
            robot_speed: Largest speed of any robot point [m/s].
        """
        reach = self.distance(self.max_human_speed, robot_speed)
        return reach + (self.max_human_speed + robot_speed) * dt
