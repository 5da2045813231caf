r"""Task-space planners of the paper: plain APF, SDAPF and P-SDAPF.

Each planner takes the end-effector position, the goal, the tracked hand (and,
for P-SDAPF, the face) and returns the next end-effector waypoint, one control
tick ``dt`` ahead. They are the baselines the QP controller is compared with:

- :class:`PlainApf`: Khatib's attraction plus classic repulsion, fixed step.
- :class:`Sdapf`: the paper's previous method, :math:`F_{att} + F_{rep} + F_{rev}`
  with the adaptive step of Eq. S.
- :class:`Psdapf`: the paper's method: SDAPF with the hand's predicted position
  and velocity, and speed and step adapted to expression and attention.

All three move the same way. The net force gives the direction :math:`\hat F`
(zero force, zero motion); the step size :math:`S` is the length of one planning step, traversed in
:math:`t_m`; the end effector advances along the direction by
:math:`\min(v, S / t_m)\,dt`, never past the goal, where :math:`v` is the
planner's speed setpoint. So a shorter step or a lower speed both slow the arm,
as in the paper's figures, and the planners work at any control rate
(``docs/interpretation.md`` explains each reading). A point end effector
follows a planner with ``x = step.waypoint``.

Example::

    planner = Psdapf()
    planner.reset(x_ee)
    for _ in range(2000):
        step = planner.plan(x_ee, goal, hand, face, dt=0.01)
        x_ee = step.waypoint  # a robot hands step.waypoint or step.velocity to its IK
        if step.reached:
            break
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, Literal, NamedTuple

import numpy as np
import numpy.typing as npt

from . import fields as eq
from .core.exceptions import ConfigError, ObservationError
from .human.state import FaceState, HandState
from .speed_step import SpeedAndStep

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "PlainApf",
    "PlainApfConfig",
    "PlannerStep",
    "Psdapf",
    "PsdapfConfig",
    "Sdapf",
    "SdapfConfig",
    "TaskSpacePlanner",
]

_FORCE_EPS = 1e-12
"""Net forces below this norm give no direction (the end effector holds still)."""

_SAME_POINT = 1e-3
"""A prediction within this distance of the current hand adds no obstacle [m]."""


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


def _positive(config: object, *names: str) -> None:
    for name in names:
        value = getattr(config, name)
        if not (math.isfinite(value) and value > 0.0):
            raise ConfigError(f"{type(config).__name__}.{name} must be > 0, got {value!r}")


def _non_negative(config: object, *names: str) -> None:
    for name in names:
        value = getattr(config, name)
        if not (math.isfinite(value) and value >= 0.0):
            raise ConfigError(f"{type(config).__name__}.{name} must be >= 0, got {value!r}")


@dataclass(frozen=True)
class PlainApfConfig:
    """Parameters of :class:`PlainApf` (Khatib's APF with a fixed step).

    The defaults suit a TIAGo end effector reaching across a 0.8 m table beside a
    person's hand (see each attribute); forces are in the field's own units.

    Attributes:
        k_att: Attractive gain :math:`k_{att}` [force/m]. Sets the force scale: 1
            gives a force of 0.8 at the far side of the table.
        k_rep: Repulsive gain :math:`k_{rep}` [force·m²]. 0.01 makes the repulsion
            equal to the attraction of a goal 0.4 m away at about 18 cm from the hand
            centre, three times it at 15 cm and 7.5 times it at 12 cm.
        p0: Influence radius :math:`p_0` of the hand [m]. 0.25 m: a 5 cm hand radius,
            the gripper's own size, and 15 cm of warning.
        speed: Speed setpoint [m/s]. 0.2 m/s: below the 0.25 m/s "reduced speed" of
            ISO 10218-1, and in the range of the paper's figures (0.1–0.3 m/s).
        step: Fixed step size :math:`S` [m]. 0.04 m: one planning step of
            ``speed * t_m``.
        t_m: Duration of one planning step [s]; the end effector advances at most
            ``step / t_m`` per second. 0.2 s.
        goal_tolerance: Distance at which the goal counts as reached [m]. 2 mm.
    """

    k_att: float = 1.0
    k_rep: float = 0.01
    p0: float = 0.25
    speed: float = 0.2
    step: float = 0.04
    t_m: float = 0.2
    goal_tolerance: float = 0.002

    def __post_init__(self) -> None:
        _positive(self, "k_att", "p0", "speed", "step", "t_m", "goal_tolerance")
        _non_negative(self, "k_rep")


@dataclass(frozen=True)
class SdapfConfig:
    r"""Parameters of :class:`Sdapf`, the paper's previous method.

    Attributes:
        k_att: Attractive gain :math:`k_{att}` [force/m]; 1 as for the plain APF.
        k_rep: Repulsive gain :math:`k_r` of :math:`F_{rep}` [force·m^(2-n)]. With
            ``n = 2`` the repulsion is scaled by the squared goal distance; 0.05 makes
            :math:`F_{rep1}` equal to the attraction at about 17.5 cm from a hand 0.4 m
            from the goal (a static hand on the path is passed 15–20 cm from its centre).
        p0: Influence radius :math:`p_0` of :math:`F_{rep}` [m]; 0.25 m as for the APF.
        n: Goal-distance exponent :math:`n` [-]. 2: both repulsion terms vanish at
            the goal, so the goal is always an equilibrium.
        k_ro: Scale factor :math:`k_{ro}` of :math:`F_{rev}` [force·s/m]. 2: at
            :math:`p_{min}` and 0.2 m/s of closing speed it is 0.4, the attraction of a
            goal 0.4 m away.
        p_min: Minimum influence radius :math:`p_{min}` [m], where :math:`f_d = 1`.
            0.1 m: hand radius plus gripper radius, i.e. contact.
        p_max: Maximum influence radius :math:`p_{max}` [m], where :math:`f_d` starts.
            0.3 m: a hand moving at 1 m/s covers it in 0.2 s.
        gamma: Speed scale factor :math:`\gamma` [-]. 1: the hand counts as fast
            (:math:`k_v > 0`) when it moves faster than the end effector.
        speed: Speed setpoint [m/s]; 0.2 m/s as for the APF.
        t_m: The paper's :math:`\Delta t_m`, the time one planning step lasts [s].
            0.2 s, so the step far from the hand is ``speed * t_m`` = 4 cm.
        d0: The step :math:`d_0` within :math:`p_d` of the hand [m]. 0.03 m, which
            caps the speed near the hand at ``d0 / t_m`` = 0.15 m/s.
        p_d: Distance :math:`p_d` below which the step is ``d0`` [m]. 0.3 m; must be
            at least ``p_max`` (paper) and ``p0`` (so the uncapped "toGoal" step is
            only taken where no repulsion acts).
        rev_form: Which :math:`F_{rev}` to use: ``"safe"`` (default,
            :func:`~qp_psdapf.fields.velocity_repulsive_force_safe`, always away from
            the hand) or ``"literal"`` (the printed equation, which pulls towards it).
        goal_tolerance: Distance at which the goal counts as reached [m]. 2 mm.
    """

    k_att: float = 1.0
    k_rep: float = 0.05
    p0: float = 0.25
    n: float = 2.0
    k_ro: float = 2.0
    p_min: float = 0.1
    p_max: float = 0.3
    gamma: float = 1.0
    speed: float = 0.2
    t_m: float = 0.2
    d0: float = 0.03
    p_d: float = 0.3
    rev_form: Literal["safe", "literal"] = "safe"
    goal_tolerance: float = 0.002

    def __post_init__(self) -> None:
        _positive(self, "k_att", "p0", "n", "p_min", "p_max", "speed", "t_m", "d0", "p_d")
        _positive(self, "goal_tolerance")
        _non_negative(self, "k_rep", "k_ro", "gamma")
        name = type(self).__name__
        if not self.p_min < self.p_max:
            raise ConfigError(
                f"{name}: need p_min < p_max, got p_min={self.p_min!r}, p_max={self.p_max!r}"
            )
        if self.p_d < max(self.p_max, self.p0):
            raise ConfigError(
                f"{name}.p_d must be >= p_max and >= p0 (got p_d={self.p_d!r}, "
                f"p_max={self.p_max!r}, p0={self.p0!r})"
            )
        if self.rev_form not in ("safe", "literal"):
            raise ConfigError(f"{name}.rev_form must be 'safe' or 'literal', got {self.rev_form!r}")


@dataclass(frozen=True)
class PsdapfConfig(SdapfConfig):
    r"""Parameters of :class:`Psdapf`: those of SDAPF plus the psychological rules.

    Rates are per second; the planner applies ``rate * dt`` per tick, so the
    behaviour does not depend on the control rate.

    Attributes:
        speed: Nominal speed, the ceiling of the speed rule [m/s]; 0.2 m/s.
        speed_min: Floor of the speed rule [m/s]. 0.05 m/s: slow enough to be
            unthreatening, fast enough to keep progressing.
        v_b: The paper's :math:`V_b` as a rate: speed lost per second while the face
            is abnormal [m/s²]. 0.5: from 0.2 to 0.05 m/s in 0.3 s.
        v_max: The paper's :math:`V_{max}` as a rate: speed lost per second for a
            quarter turn of head/gaze (scaled by :math:`A_h / (\pi/2)`) [m/s²]; 0.5.
        v_up: Speed regained per second once the face is normal again [m/s²].
            0.25: back to nominal in 0.6 s, gentler than the slowing.
        step_min: Floor of the step rule [m]; 0.02 m as in the paper (a speed cap of
            ``step_min / t_m`` = 0.1 m/s).
        step_max: Ceiling and initial value of the step rule [m]. 0.05 m, above every
            SDAPF step away from the goal, so a normal face leaves SDAPF unchanged.
        step_decrement: Step lost per second while abnormal [m/s]. 0.1: to the floor
            in 0.3 s.
        step_increment: Step regained per second while normal [m/s]. 0.05.
        use_current_hand: Keep the current hand as an obstacle besides the predicted
            one (default). ``False`` is the paper's literal substitution, in which
            only the prediction repels.
    """

    speed_min: float = 0.05
    v_b: float = 0.5
    v_max: float = 0.5
    v_up: float = 0.25
    step_min: float = 0.02
    step_max: float = 0.05
    step_decrement: float = 0.1
    step_increment: float = 0.05
    use_current_hand: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        _positive(self, "speed_min", "step_min", "step_max")
        _non_negative(self, "v_b", "v_max", "v_up", "step_decrement", "step_increment")
        name = type(self).__name__
        if self.speed_min > self.speed:
            raise ConfigError(
                f"{name}: need speed_min <= speed, got {self.speed_min!r} > {self.speed!r}"
            )
        if self.step_min > self.step_max:
            raise ConfigError(
                f"{name}: need step_min <= step_max, got {self.step_min!r} > {self.step_max!r}"
            )


def _point(name: str, value: npt.ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    # v @ v is finite iff every component is (short of 1e154 m), and is cheaper than isfinite.
    if arr.shape != (3,) or not math.isfinite(float(arr @ arr)):
        raise ObservationError(f"{name} must be a finite 3-vector, got {value!r}")
    return arr


def _length(v: FloatArray) -> float:
    return math.sqrt(float(v @ v))


def _unit(v: FloatArray) -> FloatArray:
    n = _length(v)
    return v / n if n > _FORCE_EPS else np.zeros(3)


def _total(rows: FloatArray) -> FloatArray:
    """Sum the per-obstacle forces, shape (k, 3) -> (3,)."""
    return rows[0] if len(rows) == 1 else rows.sum(axis=0)


class TaskSpacePlanner(ABC):
    """A planner that gives the next end-effector waypoint each control tick.

    Subclasses keep their own state (previous position for the measured velocity,
    previous hand distance for its rate, and for P-SDAPF the adapted speed and
    step); :meth:`reset` clears it.
    """

    name: ClassVar[str]

    def __init__(self) -> None:
        self._x_prev: FloatArray | None = None
        self._p_prev: float | None = None

    @property
    def speed_setpoint(self) -> float:
        """The speed the planner is currently steering at [m/s] (its configured speed)."""
        return float(self.config.speed)  # type: ignore[attr-defined]

    def reset(self, x0: npt.ArrayLike | None = None) -> None:
        """Forget the past and start from end-effector position ``x0`` [m] (at rest)."""
        self._x_prev = None if x0 is None else _point("x0", x0)
        self._p_prev = None

    @abstractmethod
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

    def _begin(
        self, x_ee: npt.ArrayLike, x_goal: npt.ArrayLike, dt: float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Check the inputs; return (x, goal, measured end-effector velocity)."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ObservationError(f"dt must be a finite time > 0 [s], got {dt!r}")
        x = _point("x_ee", x_ee)
        goal = _point("x_goal", x_goal)
        v_r = np.zeros(3) if self._x_prev is None else (x - self._x_prev) / dt
        self._x_prev = x
        return x, goal, v_r

    def _rate(self, p: float, dt: float) -> float:
        """Time derivative of the hand distance from the previous tick [m/s] (0 at first)."""
        prev, self._p_prev = self._p_prev, p
        return 0.0 if prev is None else (p - prev) / dt

    @staticmethod
    def _advance(
        x: FloatArray,
        goal: FloatArray,
        direction: FloatArray,
        *,
        speed: float,
        step: float,
        t_m: float,
        dt: float,
        tolerance: float,
        forces: tuple[FloatArray, FloatArray, FloatArray],
        hand_distance: float,
    ) -> PlannerStep:
        """Move along ``direction`` at ``min(speed, step / t_m)``, never past the goal."""
        length = min(min(speed, step / t_m) * dt, _length(goal - x))
        waypoint = x + length * direction
        velocity = (waypoint - x) / dt
        return PlannerStep(
            waypoint=waypoint,
            velocity=velocity,
            speed=_length(velocity),
            step_size=float(step),
            f_att=forces[0],
            f_rep=forces[1],
            f_rev=forces[2],
            hand_distance=hand_distance,
            reached=_length(goal - waypoint) <= tolerance,
        )


def _hand(hand: HandState) -> tuple[FloatArray, FloatArray]:
    return _point("hand.position", hand.position), _point("hand.velocity", hand.velocity)


class PlainApf(TaskSpacePlanner):
    """Khatib's artificial potential field with a fixed step (the paper's "APF").

    The hand is a static point obstacle at its current position (its velocity is
    ignored); the force is attraction plus
    :func:`~qp_psdapf.fields.classic_repulsive_force`.
    """

    name = "apf"

    def __init__(self, config: PlainApfConfig | None = None) -> None:
        super().__init__()
        self.config = config or PlainApfConfig()

    def plan(  # noqa: D102 (documented on the base class)
        self,
        x_ee: npt.ArrayLike,
        x_goal: npt.ArrayLike,
        hand: HandState | None = None,
        face: FaceState | None = None,
        dt: float = 0.01,
    ) -> PlannerStep:
        c = self.config
        x, goal, _ = self._begin(x_ee, x_goal, dt)
        f_att = eq.attractive_force(x, goal, c.k_att)
        f_rep = np.zeros(3)
        p = math.inf
        if hand is not None:
            x_o, _ = _hand(hand)
            f_rep = eq.classic_repulsive_force(x, x_o, c.k_rep, c.p0)
            p = _length(x - x_o)
        return self._advance(
            x,
            goal,
            _unit(f_att + f_rep),
            speed=c.speed,
            step=c.step,
            t_m=c.t_m,
            dt=dt,
            tolerance=c.goal_tolerance,
            forces=(f_att, f_rep, np.zeros(3)),
            hand_distance=p,
        )


class Sdapf(TaskSpacePlanner):
    r"""The paper's previous method: :math:`F_{att} + F_{rep} + F_{rev}` with the step of Eq. S.

    The hand is the moving obstacle at its current position and velocity
    (a prediction in :class:`~qp_psdapf.human.HandState` is ignored). The robot
    velocity :math:`v_r` in :math:`F_{rev}` and :math:`k_v` is the measured one
    (from successive ``x_ee``); the :math:`|v_r|` in the step :math:`v_r \Delta t_m`
    is the speed setpoint, so that a robot at rest does not get a zero step.
    """

    name = "sdapf"

    def __init__(self, config: SdapfConfig | None = None) -> None:
        super().__init__()
        self.config: SdapfConfig = config or SdapfConfig()

    def _obstacles(self, hand: HandState) -> tuple[FloatArray, FloatArray]:
        """Hand points that repel: positions and velocities, each of shape (k, 3)."""
        x_o, v_o = _hand(hand)
        return x_o[None, :], v_o[None, :]

    def _speed_setpoint(self, face: FaceState | None, dt: float) -> float:
        """Speed setpoint for this tick [m/s] (SDAPF: constant; P-SDAPF: adapted)."""
        return self.config.speed

    def _limit_step(self, step: float) -> float:
        """Final step size from the step of Eq. S [m] (SDAPF: unchanged)."""
        return step

    def plan(  # noqa: D102 (documented on the base class)
        self,
        x_ee: npt.ArrayLike,
        x_goal: npt.ArrayLike,
        hand: HandState | None = None,
        face: FaceState | None = None,
        dt: float = 0.01,
    ) -> PlannerStep:
        c = self.config
        x, goal, v_r = self._begin(x_ee, x_goal, dt)
        speed = self._speed_setpoint(face, dt)
        f_att = eq.attractive_force(x, goal, c.k_att)
        if hand is None:
            f_rep = f_rev = np.zeros(3)
            # No hand: the distance is infinite and "receding", Eq. S gives toGoal.
            p, p_rate = math.inf, math.inf
            self._p_prev = None
        else:
            x_o, v_o = self._obstacles(hand)
            rev = (
                eq.velocity_repulsive_force_safe
                if c.rev_form == "safe"
                else eq.velocity_repulsive_force
            )
            f_rep = _total(eq.repulsive_force(x, goal, x_o, c.k_rep, c.p0, c.n))
            f_rev = _total(rev(x, v_r, x_o, v_o, c.k_ro, c.p_min, c.p_max, c.gamma))
            p = min(_length(row - x) for row in x_o)
            p_rate = self._rate(p, dt)

        # Eq. S's "toGoal" (outside p_d, hand receding) needs no direction of its own:
        # p_d >= p0, p_max, so there the field is pure attraction, straight at the goal.
        direction = _unit(f_att + f_rep + f_rev)
        step = eq.sdapf_step_size(
            p, p_rate, speed * direction, c.t_m, c.d0, c.p_d, _length(goal - x)
        )
        return self._advance(
            x,
            goal,
            direction,
            speed=speed,
            step=self._limit_step(float(step)),
            t_m=c.t_m,
            dt=dt,
            tolerance=c.goal_tolerance,
            forces=(f_att, f_rep, f_rev),
            hand_distance=p,
        )


class Psdapf(Sdapf):
    r"""The paper's method: SDAPF with motion prediction and psychological safety.

    - The hand's predicted position :math:`P_{pre}` and velocity :math:`V_{pre}`
      (filled into :class:`~qp_psdapf.human.HandState` by the caller) take the
      place of the current ones in :math:`f_d`, :math:`k_v`, :math:`F_{rev}` and
      :math:`F_{rep}`. By default the current hand, with its measured velocity,
      stays an obstacle too (``use_current_hand``), so the arm also keeps clear of
      where the hand is now. Without a prediction (or with one within 1 mm of the
      hand) P-SDAPF sees the same hand as SDAPF.
    - The speed setpoint follows :func:`~qp_psdapf.fields.psdapf_speed` (slows while
      the face is abnormal or turned, recovers when normal), between ``speed_min``
      and ``speed``.
    - The step follows :func:`~qp_psdapf.fields.psdapf_step_size` between
      ``step_min`` and ``step_max``; it caps the step of Eq. S, floored at
      ``step_min``.
    """

    name = "psdapf"

    def __init__(self, config: PsdapfConfig | None = None) -> None:
        cfg = config or PsdapfConfig()
        super().__init__(cfg)
        self.config: PsdapfConfig = cfg
        self._rules = SpeedAndStep(cfg)

    def reset(self, x0: npt.ArrayLike | None = None) -> None:
        """Forget the past, start from ``x0`` [m] at nominal speed and maximum step."""
        super().reset(x0)
        self._rules.reset()

    def _obstacles(self, hand: HandState) -> tuple[FloatArray, FloatArray]:
        """The predicted hand, and the current one unless ``use_current_hand`` is off."""
        x_o, v_o = _hand(hand)
        pre_x = hand.predicted_position
        pre_v = hand.predicted_velocity
        x_p = x_o if pre_x is None else np.asarray(pre_x, dtype=float)
        v_p = v_o if pre_v is None else np.asarray(pre_v, dtype=float)
        if x_p.shape != (3,) or v_p.shape != (3,):
            raise ObservationError("hand.predicted_position/velocity must be 3-vectors")
        if not (math.isfinite(float(x_p @ x_p)) and math.isfinite(float(v_p @ v_p))):
            x_p, v_p = x_o, v_o  # an unusable prediction falls back to the measurement
        if not self.config.use_current_hand:
            return x_p[None, :], v_p[None, :]
        if _length(x_p - x_o) <= _SAME_POINT:
            return x_o[None, :], v_o[None, :]
        return np.array((x_o, x_p)), np.array((v_o, v_p))

    @property
    def speed_setpoint(self) -> float:
        """The adapted speed :math:`V` of the last period [m/s]."""
        return self._rules.speed

    def _speed_setpoint(self, face: FaceState | None, dt: float) -> float:
        """Advance the speed and step rules by one period; return the speed [m/s]."""
        if face is None:
            self._rules.advance(0, 0, 0.0, False, dt)
        else:
            self._rules.advance(face.e_x, face.attention, face.a_h, face.abnormal, dt)
        return self._rules.speed

    def _limit_step(self, step: float) -> float:
        """The psychological step caps the step of Eq. S, which is floored at ``step_min``."""
        return min(max(step, self.config.step_min), self._rules.step)
