r"""What every task-space planner shares: its tick, its result, its bookkeeping.

:meth:`TaskSpacePlanner.plan` checks the inputs, asks the planner for this tick's
:class:`Move` (direction, speed setpoint, step size, forces) and advances the end
effector along the direction by :math:`\min(v, S / t_m)\,dt`, never past the
goal. Subclasses implement :meth:`TaskSpacePlanner._move`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ObservationError
from ..human.state import FaceState, HandState
from .points import FloatArray, checked_point, length


class PlannerStep(NamedTuple):
    """One tick of a task-space planner.

    Attributes:
        waypoint: Next end-effector position, to be reached ``dt`` later [m], (3,).
        velocity: ``(waypoint - x_ee) / dt`` [m/s], (3,).
        speed: ``|velocity|`` [m/s].
        step_size: The paper's step size :math:`S` for this tick [m].
        f_att: Attractive force [force], (3,).
        f_rep: Repulsive force (summed over the hand obstacles) [force], (3,).
        f_rev: Velocity repulsive force (summed likewise) [force], (3,).
        hand_distance: Distance from the end effector to the nearest hand point the
            planner considers (current or predicted) [m]; ``inf`` without a hand.
        reached: Whether ``waypoint`` is within the goal tolerance.
    """

    waypoint: FloatArray
    velocity: FloatArray
    speed: float
    step_size: float
    f_att: FloatArray
    f_rep: FloatArray
    f_rev: FloatArray
    hand_distance: float
    reached: bool


class Tick(NamedTuple):
    """The checked inputs of one control tick.

    Attributes:
        x: End-effector position [m], (3,).
        goal: Goal position [m], (3,).
        v_r: Measured end-effector velocity [m/s], (3,) (zero on the first tick).
        hand: The tracked hand, or ``None``.
        face: The person's face, or ``None``.
        dt: Control period [s] (> 0).
    """

    x: FloatArray
    goal: FloatArray
    v_r: FloatArray
    hand: HandState | None
    face: FaceState | None
    dt: float


class Move(NamedTuple):
    """What a planner decides for one tick, before the end effector is advanced.

    Attributes:
        direction: Unit direction of motion [-], (3,); zero to hold still.
        speed: Speed setpoint :math:`v` [m/s].
        step: Step size :math:`S` [m].
        forces: ``(f_att, f_rep, f_rev)`` [force], each (3,).
        hand_distance: Distance to the nearest hand point considered [m]; ``inf`` without one.
    """

    direction: FloatArray
    speed: float
    step: float
    forces: tuple[FloatArray, FloatArray, FloatArray]
    hand_distance: float


class PlannerSettings(Protocol):
    """The parameters the base planner reads (every planner's config has them)."""

    @property
    def speed(self) -> float:
        """Speed setpoint [m/s]."""

    @property
    def t_m(self) -> float:
        """Duration of one planning step [s]."""

    @property
    def goal_tolerance(self) -> float:
        """Distance at which the goal counts as reached [m]."""


class TaskSpacePlanner(ABC):
    """A planner that gives the next end-effector waypoint each control tick.

    Subclasses keep their own state (previous position for the measured velocity,
    previous hand distance for its rate, and for P-SDAPF the adapted speed and
    step); :meth:`reset` clears it.
    """

    name: ClassVar[str]
    config: PlannerSettings

    def __init__(self) -> None:
        self._x_prev: FloatArray | None = None
        self._p_prev: float | None = None

    @property
    def speed_setpoint(self) -> float:
        """The speed the planner is currently steering at [m/s] (its configured speed)."""
        return float(self.config.speed)

    def reset(self, x0: npt.ArrayLike | None = None) -> None:
        """Forget the past and start from end-effector position ``x0`` [m] (at rest)."""
        self._x_prev = None if x0 is None else checked_point("x0", x0)
        self._p_prev = None

    def plan(
        self,
        x_ee: npt.ArrayLike,
        x_goal: npt.ArrayLike,
        hand: HandState | None = None,
        face: FaceState | None = None,
        dt: float = 0.01,
    ) -> PlannerStep:
        """Plan one control tick.

        Args:
            x_ee: End-effector position [m], (3,).
            x_goal: Goal position [m], (3,).
            hand: The tracked hand, or ``None`` when there is none.
            face: The person's face (used by P-SDAPF only); ``None`` counts as a
                normal, attentive face.
            dt: Control period [s] (> 0).

        Returns:
            The next waypoint and the terms that produced it; finite for any finite input.

        Raises:
            ObservationError: On a non-finite or mis-shaped position or hand state,
                or a non-positive ``dt``.
        """
        tick = self._begin(x_ee, x_goal, hand, face, dt)
        return self._advance(tick, self._move(tick))

    @abstractmethod
    def _move(self, tick: Tick) -> Move:
        """This tick's direction, speed setpoint, step and forces."""

    def _begin(
        self,
        x_ee: npt.ArrayLike,
        x_goal: npt.ArrayLike,
        hand: HandState | None,
        face: FaceState | None,
        dt: float,
    ) -> Tick:
        """Check the positions and ``dt``; measure the end-effector velocity."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ObservationError(f"dt must be a finite time > 0 [s], got {dt!r}")
        x = checked_point("x_ee", x_ee)
        goal = checked_point("x_goal", x_goal)
        v_r = np.zeros(3) if self._x_prev is None else (x - self._x_prev) / dt
        self._x_prev = x
        return Tick(x, goal, v_r, hand, face, dt)

    def _rate(self, p: float, dt: float) -> float:
        """Time derivative of the hand distance from the previous tick [m/s] (0 at first)."""
        prev, self._p_prev = self._p_prev, p
        return 0.0 if prev is None else (p - prev) / dt

    def _advance(self, tick: Tick, move: Move) -> PlannerStep:
        """Move along the direction at ``min(speed, step / t_m)``, never past the goal."""
        c = self.config
        x, goal, dt = tick.x, tick.goal, tick.dt
        distance = min(min(move.speed, move.step / c.t_m) * dt, length(goal - x))
        waypoint = x + distance * move.direction
        velocity = (waypoint - x) / dt
        return PlannerStep(
            waypoint=waypoint,
            velocity=velocity,
            speed=length(velocity),
            step_size=float(move.step),
            f_att=move.forces[0],
            f_rep=move.forces[1],
            f_rev=move.forces[2],
            hand_distance=move.hand_distance,
            reached=length(goal - waypoint) <= c.goal_tolerance,
        )


__all__ = ["Move", "PlannerSettings", "PlannerStep", "TaskSpacePlanner", "Tick"]
