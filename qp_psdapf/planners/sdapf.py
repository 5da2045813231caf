r"""SDAPF, the paper's previous method: :math:`F_{att} + F_{rep} + F_{rev}`, the step of Eq. S."""

from __future__ import annotations

import math

import numpy as np

from ..fields import (
    attractive_force,
    repulsive_force,
    sdapf_step_size,
    velocity_repulsive_force,
    velocity_repulsive_force_safe,
)
from ..human.state import FaceState, HandState
from .base import Move, TaskSpacePlanner, Tick
from .config import SdapfConfig
from .points import FloatArray, direction, hand_point, length, total


class Sdapf(TaskSpacePlanner):
    r"""The paper's previous method: :math:`F_{att} + F_{rep} + F_{rev}` with the step of Eq. S.

    The hand is the moving obstacle at its current position and velocity
    (a prediction in :class:`~qp_psdapf.human.HandState` is ignored). The robot
    velocity :math:`v_r` in :math:`F_{rev}` and :math:`k_v` is the measured one
    (from successive ``x_ee``); the :math:`|v_r|` in the step :math:`v_r \Delta t_m`
    is the speed setpoint, so that a robot at rest does not get a zero step.

    Args:
        config: The parameters; the defaults of :class:`SdapfConfig` when ``None``.
    """

    name = "sdapf"

    def __init__(self, config: SdapfConfig | None = None) -> None:
        super().__init__()
        self.config: SdapfConfig = config or SdapfConfig()

    def _obstacles(self, hand: HandState) -> tuple[FloatArray, FloatArray]:
        """Hand points that repel: positions and velocities, each of shape (k, 3)."""
        x_o, v_o = hand_point(hand)
        return x_o[None, :], v_o[None, :]

    def _speed_setpoint(self, face: FaceState | None, dt: float) -> float:
        """Speed setpoint for this tick [m/s] (SDAPF: constant; P-SDAPF: adapted)."""
        return self.config.speed

    def _limit_step(self, step: float) -> float:
        """Final step size from the step of Eq. S [m] (SDAPF: unchanged)."""
        return step

    def _move(self, tick: Tick) -> Move:
        """The three forces from the hand points, the step of Eq. S, the speed setpoint."""
        c = self.config
        x, goal, v_r, hand, face, dt = tick
        speed = self._speed_setpoint(face, dt)
        f_att = attractive_force(x, goal, c.k_att)
        if hand is None:
            f_rep = f_rev = np.zeros(3)
            # No hand: the distance is infinite and "receding", Eq. S gives toGoal.
            p, p_rate = math.inf, math.inf
            self._p_prev = None
        else:
            x_o, v_o = self._obstacles(hand)
            rev = (
                velocity_repulsive_force_safe if c.rev_form == "safe" else velocity_repulsive_force
            )
            f_rep = total(repulsive_force(x, goal, x_o, c.k_rep, c.p0, c.n))
            f_rev = total(rev(x, v_r, x_o, v_o, c.k_ro, c.p_min, c.p_max, c.gamma))
            p = min(length(row - x) for row in x_o)
            p_rate = self._rate(p, dt)

        # Eq. S's "toGoal" (outside p_d, hand receding) needs no direction of its own:
        # p_d >= p0, p_max, so there the field is pure attraction, straight at the goal.
        heading = direction(f_att + f_rep + f_rev)
        step = sdapf_step_size(p, p_rate, speed * heading, c.t_m, c.d0, c.p_d, length(goal - x))
        return Move(heading, speed, self._limit_step(float(step)), (f_att, f_rep, f_rev), p)


__all__ = ["Sdapf"]
