r"""The simulated person: a scripted hand, head and face, sampled on the simulation clock.

A :class:`Person` is a pure function of time: :meth:`Person.sample` returns the
true state at ``t`` as a :class:`PersonSample` (hand, elbow, head pose, the true
expression and attention, and the gaze and head angles a face synthesiser turns
into OpenFace readings, :mod:`qp_psdapf.sim.face`).

**Frames and signs.** World frame of ``models/table.xml``: x forward from the
robot, y to the robot's left, z up [m]. The person stands at x = 1.48 facing the
robot (world :math:`-x`), so *their* left is world :math:`-y`
(:data:`~qp_psdapf.human.DEFAULT_HUMAN_FRAME`). Turning angles are the person's,
as in :mod:`qp_psdapf.human.attention`: horizontal :math:`h` positive to the
person's left, vertical :math:`v` positive up [rad]. In OpenFace's camera
convention (unmirrored camera facing the person) the same turn reads

.. math::

    (\text{gaze\_angle\_x}, \text{gaze\_angle\_y}) = (h_{gaze}, -v_{gaze}), \qquad
    (\text{pose\_Rx}, \text{pose\_Ry}, \text{pose\_Rz}) = (-v_{head}, -h_{head}, 0),

where the gaze is the eyes' direction in the camera frame (head turn plus eye
turn) and the head angles the head's alone. The ``human_head`` mocap body's
local +x is the face direction:
:math:`q = R_z(\pi + h_{head})\,R_y(-v_{head})`, so the face points along
:math:`(-\cos h \cos v, -\sin h \cos v, \sin v)`.

**Reaches** (:class:`MinimumJerkReach`): the hand follows the minimum-jerk
profile :math:`s(\tau) = 10\tau^3 - 15\tau^4 + 6\tau^5`,
:math:`\tau = (t - t_0)/T`, whose peak speed is :math:`1.875\,A/T` at
:math:`\tau = 1/2`. Reaches that overlap in time *superpose* (Flash and Henis,
1991): each adds its displacement from the previous reach's target, so the hand
always ends at the latest target and its velocity stays continuous; reaches that
do not overlap simply move the hand from where it is to the target.

**Head turns** (:class:`HeadTurn`): out over ``duration``, held for ``hold``, back
over ``back``, each leg with the same minimum-jerk profile. ``gaze_only`` turns
move the eyes and leave the head still (the paper's sub-22° turns).

**Random episodes** (:func:`random_person`): see its docstring and
``docs/simulation.md`` for the ranges.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.rotations import head_turn, x_axis_turn
from ..core.vectors import Vec3Like, vec3
from ..human.attention import HEAD_TURN_THRESHOLD
from ..human.frame import DEFAULT_HUMAN_FRAME
from ..human.prediction import ArmMotionModel
from ..human.state import Expression

FloatArray = npt.NDArray[np.float64]

DEFAULT_HAND: tuple[float, float, float] = (1.05, 0.10, 0.82)
"""Initial hand centre of ``models/table.xml`` (``human_hand`` body) [m]."""
DEFAULT_HEAD: tuple[float, float, float] = (1.48, 0.0, 1.58)
"""Head centre of ``models/table.xml`` (``human_head`` body) [m]."""
FOREARM_LENGTH = 0.26
"""Hand centre to elbow [m] (adult forearm ≈ 0.146 of body height + half a hand)."""
DEFAULT_ELBOW_OFFSET: tuple[float, float, float] = (FOREARM_LENGTH, 0.0, 0.0)
"""Elbow minus hand centre [m]: the forearm points back toward the person (+x world)."""
FACING_QUAT: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
"""``human_head`` orientation (w, x, y, z) when the person faces the robot: local +x = world -x."""

REACH_BOX: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] = (
    (0.70, 1.25),
    (-0.50, 0.50),
    (0.78, 1.10),
)
"""Hand centres a person standing at x = 1.48 reaches over the table: x, y, z ranges [m]."""

MIN_MOVE_TIME = 0.3
"""Shortest reach :func:`random_person` draws, before ``hand_speed`` scaling [s]."""

MIN_JERK_PEAK = 1.875
"""Peak of :math:`ds/d\\tau` of the minimum-jerk profile (at :math:`\\tau = 1/2`) [-]."""


def _frozen(values: Sequence[float]) -> FloatArray:
    a = np.array(values, dtype=float)
    a.flags.writeable = False
    return a


_ZERO3 = _frozen((0.0, 0.0, 0.0))
_IDENTITY_QUAT = _frozen((1.0, 0.0, 0.0, 0.0))


def min_jerk(tau: float) -> tuple[float, float, float]:
    r"""The minimum-jerk profile and its first two derivatives with respect to :math:`\tau`.

    .. math::

        s = 10\tau^3 - 15\tau^4 + 6\tau^5, \quad
        s' = 30\tau^2 (1 - \tau)^2, \quad
        s'' = 60\tau (1 - \tau)(1 - 2\tau)

    Args:
        tau: Normalised time :math:`(t - t_0)/T` [-]; clamped to [0, 1].

    Returns:
        ``(s, ds/dtau, d2s/dtau2)`` [-].
    """
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    t2 = tau * tau
    u = 1.0 - tau
    return (
        t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau)),
        30.0 * t2 * u * u,
        60.0 * tau * u * (1.0 - 2.0 * tau),
    )


class PersonSample(NamedTuple):
    """The person's true state at one instant (world frame, SI units).

    Attributes:
        t: Time [s].
        hand: Hand centre [m], shape (3,).
        elbow: Elbow [m], shape (3,).
        head: Head centre [m], shape (3,).
        head_quat: Orientation (w, x, y, z) of the ``human_head`` mocap body; its
            local +x is where the face points, shape (4,).
        expression: The true (scripted) expression.
        attentive: False while the combined head/gaze turn is at or past the
            attention threshold (default 22°), else True.
        turn_angle: True signed horizontal turn of the gaze (head plus eyes) [rad],
            + = the person's left, as :mod:`qp_psdapf.human.attention` reports it.
        gaze_angle: True ``(gaze_angle_x, gaze_angle_y)`` in OpenFace's convention
            [rad] (x + = the person's left, y + = down), shape (2,).
        head_rotation: True ``(pose_Rx, pose_Ry, pose_Rz)`` = (pitch, yaw, roll) in
            OpenFace's convention [rad] (yaw + = the person's right, pitch + =
            down), shape (3,).
        hand_velocity: True hand velocity [m/s], shape (3,).
        hand_quat: Orientation (w, x, y, z) of the ``human_hand`` mocap body, whose
            local +x runs along the forearm from the hand to the elbow, shape (4,).
        second_hand: A second hand's centre [m], shape (3,), or ``None`` (one hand).
    """

    t: float
    hand: FloatArray
    elbow: FloatArray
    head: FloatArray
    head_quat: FloatArray
    expression: Expression
    attentive: bool
    turn_angle: float
    gaze_angle: FloatArray
    head_rotation: FloatArray
    hand_velocity: FloatArray = _ZERO3
    hand_quat: FloatArray = _IDENTITY_QUAT
    second_hand: FloatArray | None = None


class Person(Protocol):
    """Anything the closed-loop runner can move: a pure function of time.

    Attributes:
        duration: Length of the scripted or recorded behaviour [s]; sampling past
            it is allowed (the person holds still).
    """

    duration: float

    def sample(self, t: float) -> PersonSample:
        """The true state at time ``t`` [s]."""
        ...


class TwoHandedPerson(Person):
    """Two hands at once: ``primary``'s person, and ``second``'s hand as the second hand.

    Args:
        primary: The person (head, face, first hand and forearm).
        second: A person whose hand is the second hand (the rest of it is ignored).
    """

    def __init__(self, primary: Person, second: Person) -> None:
        self.primary = primary
        self.second = second
        self.duration = max(primary.duration, second.duration)

    def sample(self, t: float) -> PersonSample:
        """The primary's sample, with the second's hand as ``second_hand``."""
        return self.primary.sample(t)._replace(second_hand=self.second.sample(t).hand)


@dataclass(frozen=True)
class MinimumJerkReach:
    """One minimum-jerk hand movement.

    Attributes:
        start: Start time [s].
        duration: Movement time :math:`T` [s] (> 0).
        target: Hand centre at the end [m], world frame; or, when ``relative``, the
            displacement from where the hand is at ``start`` [m]. Stored as a tuple.
        relative: ``target`` is a displacement rather than a position.
    """

    start: float
    duration: float
    target: Vec3Like
    relative: bool = False

    def __post_init__(self) -> None:
        if not math.isfinite(self.start):
            raise ConfigError(f"MinimumJerkReach: start must be finite, got {self.start!r}")
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ConfigError(f"MinimumJerkReach: duration must be > 0 s, got {self.duration!r}")
        object.__setattr__(self, "target", vec3("MinimumJerkReach: target", self.target))

    @property
    def end(self) -> float:
        """Time the movement ends [s]."""
        return self.start + self.duration


@dataclass(frozen=True)
class HeadTurn:
    """One head (or eyes-only) turn: out, hold, back.

    Attributes:
        start: Time the turn starts [s].
        duration: Time to turn out [s] (> 0).
        hold: Time held at the full turn [s] (>= 0; ``math.inf`` never turns back).
        back: Time to turn back to facing the robot [s] (> 0).
        yaw: Horizontal turn [rad], + = the person's left (world -y); |yaw| < 90°.
        pitch: Vertical turn [rad], + = up; |pitch| < 90°.
        gaze_only: Only the eyes turn, the head stays facing the robot (the
            paper's turns below 22°).
    """

    start: float
    duration: float
    hold: float
    back: float
    yaw: float
    pitch: float = 0.0
    gaze_only: bool = False

    def __post_init__(self) -> None:
        if not math.isfinite(self.start):
            raise ConfigError(f"HeadTurn: start must be finite, got {self.start!r}")
        for name in ("duration", "back"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"HeadTurn: {name} must be > 0 s, got {value!r}")
        if not self.hold >= 0.0:
            raise ConfigError(f"HeadTurn: hold must be >= 0 s, got {self.hold!r}")
        for name in ("yaw", "pitch"):
            value = getattr(self, name)
            if not (math.isfinite(value) and abs(value) < 0.5 * math.pi):
                raise ConfigError(f"HeadTurn: {name} must be finite and within ±90°")

    @property
    def magnitude(self) -> float:
        r"""Combined turn :math:`\sqrt{yaw^2 + pitch^2}` [rad]."""
        return math.hypot(self.yaw, self.pitch)

    @property
    def end(self) -> float:
        """Time the head faces the robot again [s] (``inf`` when held forever)."""
        return self.start + self.duration + self.hold + self.back

    def fraction(self, t: float) -> float:
        """Fraction of the full turn reached at ``t`` [-], in [0, 1]."""
        return _turn_fraction(
            t, self.start, self.duration, self.start + self.duration + self.hold, self.back
        )


def _turn_fraction(t: float, t0: float, out: float, t_back: float, back: float) -> float:
    if t <= t0:
        return 0.0
    if t < t0 + out:
        return min_jerk((t - t0) / out)[0]
    if t <= t_back:
        return 1.0
    if t < t_back + back:
        return 1.0 - min_jerk((t - t_back) / back)[0]
    return 0.0


def reach_after_turn(
    turn: HeadTurn,
    lead: float,
    amplitude: float,
    direction_world: Vec3Like,
    duration: float,
    *,
    origin: Vec3Like | None = None,
) -> MinimumJerkReach:
    """A reach that follows a head turn: people look before they reach.

    Args:
        turn: The head turn.
        lead: Delay from the turn's start to the reach's start [s] (>= 0).
        amplitude: Reach length [m] (>= 0).
        direction_world: Direction of the reach in the world frame (non-zero;
            normalised here), e.g. ``DEFAULT_HUMAN_FRAME.to_world((1, 0))`` for a
            reach to the person's left.
        duration: Movement time [s] (> 0).
        origin: Hand centre at the reach's start [m]; given, the reach's target is
            absolute (``origin + amplitude * direction``); otherwise it is a
            ``relative`` displacement from wherever the hand is then.

    Returns:
        The reach, starting at ``turn.start + lead``.
    """
    if not (math.isfinite(lead) and lead >= 0.0):
        raise ConfigError(f"reach_after_turn: lead must be >= 0 s, got {lead!r}")
    if not (math.isfinite(amplitude) and amplitude >= 0.0):
        raise ConfigError(f"reach_after_turn: amplitude must be >= 0 m, got {amplitude!r}")
    d = np.asarray(vec3("reach_after_turn: direction_world", direction_world))
    n = float(np.linalg.norm(d))
    if n < 1e-12:
        raise ConfigError("reach_after_turn: direction_world must be non-zero")
    step = d * (amplitude / n)
    if origin is None:
        return MinimumJerkReach(turn.start + lead, duration, tuple(step), relative=True)
    target = np.asarray(vec3("reach_after_turn: origin", origin)) + step
    return MinimumJerkReach(turn.start + lead, duration, tuple(target))


class _Compiled(NamedTuple):
    """A :class:`ScriptedPerson`'s script as plain floats, for a cheap :meth:`sample`."""

    hand0: tuple[float, float, float]
    offset: tuple[float, float, float]
    # (start, end, 1/T, dx, dy, dz), d = this reach's target minus the previous target
    reaches: tuple[tuple[float, float, float, float, float, float], ...]
    # (start, out, back_start, back, yaw, pitch, gaze_only, end)
    turns: tuple[tuple[float, float, float, float, float, float, bool, float], ...]
    expr_t: list[float]
    expr: list[Expression]
    head: FloatArray
    hand_quat: FloatArray
    threshold: float


@dataclass
class ScriptedPerson(Person):
    """A person following a script of reaches, head turns and expressions.

    :meth:`sample` is a pure function of ``t``: the script is compiled into plain
    float tuples at construction (and again whenever a field is assigned), so a
    sample costs a few microseconds.

    Attributes:
        hand: Initial hand centre [m].
        elbow_offset: Elbow minus hand centre [m], constant (default: the forearm
            points 0.26 m back toward the person, +x world).
        head: Head centre [m] (the head rotates in place).
        reaches: Hand movements (any order; overlapping ones superpose).
        turns: Head and eye turns (overlapping ones add).
        expressions: ``[(t_start, Expression), ...]``: the expression from each
            ``t_start`` until the next entry; neutral before the first.
        duration: Length of the script [s].
        attention_threshold: Combined turn at or past which the person is not
            attentive [rad] (the paper's 22°).
    """

    hand: Vec3Like = DEFAULT_HAND
    elbow_offset: Vec3Like = DEFAULT_ELBOW_OFFSET
    head: Vec3Like = DEFAULT_HEAD
    reaches: Sequence[MinimumJerkReach] = ()
    turns: Sequence[HeadTurn] = ()
    expressions: Sequence[tuple[float, Expression]] = ()
    duration: float = 10.0
    attention_threshold: float = HEAD_TURN_THRESHOLD
    _c: _Compiled = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._c = self._compile()

    def __setattr__(self, name: str, value: Any) -> None:
        super().__setattr__(name, value)
        if name != "_c" and "_c" in self.__dict__:
            self._c = self._compile()

    def _compile(self) -> _Compiled:
        hand = vec3("ScriptedPerson: hand", self.hand)
        offset = vec3("ScriptedPerson: elbow_offset", self.elbow_offset)
        head = vec3("ScriptedPerson: head", self.head)
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ConfigError(f"ScriptedPerson: duration must be > 0 s, got {self.duration!r}")
        if not (math.isfinite(self.attention_threshold) and self.attention_threshold > 0.0):
            raise ConfigError("ScriptedPerson: attention_threshold must be > 0 rad")
        for r in self.reaches:
            if not isinstance(r, MinimumJerkReach):
                raise ConfigError(f"ScriptedPerson: reaches must be MinimumJerkReach, got {r!r}")
        reaches = []
        gx, gy, gz = hand  # the previous reach's target
        for r in sorted(self.reaches, key=lambda r: r.start):
            tx, ty, tz = r.target
            d = (tx, ty, tz) if r.relative else (tx - gx, ty - gy, tz - gz)
            gx, gy, gz = gx + d[0], gy + d[1], gz + d[2]
            reaches.append((r.start, r.start + r.duration, 1.0 / r.duration, *d))
        turns = []
        for h in self.turns:
            if not isinstance(h, HeadTurn):
                raise ConfigError(f"ScriptedPerson: turns must be HeadTurn, got {h!r}")
            back_start = h.start + h.duration + h.hold
            turns.append(
                (h.start, h.duration, back_start, h.back, h.yaw, h.pitch, h.gaze_only, h.end)
            )
        script = sorted(
            ((float(t), Expression(e)) for t, e in self.expressions), key=lambda p: p[0]
        )
        if any(not math.isfinite(t) for t, _ in script):
            raise ConfigError("ScriptedPerson: expression times must be finite")
        return _Compiled(
            hand0=hand,
            offset=offset,
            reaches=tuple(reaches),
            turns=tuple(turns),
            expr_t=[t for t, _ in script],
            expr=[e for _, e in script],
            head=_frozen(head),
            hand_quat=_frozen(x_axis_turn(*offset)),
            threshold=float(self.attention_threshold),
        )

    def hand_at(self, t: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Hand centre [m] and velocity [m/s] at ``t`` as plain float tuples."""
        x, y, z = self._c.hand0
        vx = vy = vz = 0.0
        for start, end, inv, dx, dy, dz in self._c.reaches:
            if t <= start:
                continue
            if t >= end:
                x += dx
                y += dy
                z += dz
                continue
            s, ds, _ = min_jerk((t - start) * inv)
            x += dx * s
            y += dy * s
            z += dz * s
            ds *= inv
            vx += dx * ds
            vy += dy * ds
            vz += dz * ds
        return (x, y, z), (vx, vy, vz)

    def turn_at(self, t: float) -> tuple[float, float, float, float]:
        """``(h_head, v_head, h_eyes, v_eyes)`` at ``t`` [rad]: head turn and eye-in-head turn."""
        hh = vh = he = ve = 0.0
        for t0, out, t_back, back, yaw, pitch, gaze_only, end in self._c.turns:
            if t <= t0 or t >= end:
                continue
            f = _turn_fraction(t, t0, out, t_back, back)
            if gaze_only:
                he += f * yaw
                ve += f * pitch
            else:
                hh += f * yaw
                vh += f * pitch
        return hh, vh, he, ve

    def expression_at(self, t: float) -> Expression:
        """The scripted expression at ``t``."""
        c = self._c
        k = bisect.bisect_right(c.expr_t, t)
        return c.expr[k - 1] if k else Expression.NEUTRAL

    def sample(self, t: float) -> PersonSample:
        """The true state at ``t`` [s] (see :class:`PersonSample`)."""
        c = self._c
        (x, y, z), (vx, vy, vz) = self.hand_at(t)
        ox, oy, oz = c.offset
        hh, vh, he, ve = self.turn_at(t)
        gh = hh + he
        gv = vh + ve
        return PersonSample(
            t,
            np.array((x, y, z)),
            np.array((x + ox, y + oy, z + oz)),
            c.head,
            np.array(head_turn(hh, vh)),
            self.expression_at(t),
            math.hypot(gh, gv) < c.threshold,
            gh,
            np.array((gh, -gv)),
            np.array((-vh, -hh, 0.0)),
            np.array((vx, vy, vz)),
            c.hand_quat,
        )


def _clip_box(p: FloatArray, box: Sequence[tuple[float, float]]) -> FloatArray:
    return np.array([min(max(float(p[i]), box[i][0]), box[i][1]) for i in range(3)])


def random_person(
    rng: np.random.Generator | int | None,
    *,
    hand_speed: float = 1.0,
    duration: float = 12.0,
    turns: tuple[int, int] = (1, 3),
    yaw_range: tuple[float, float] = (math.radians(10.0), math.radians(45.0)),
    pitch_range: tuple[float, float] = (math.radians(-5.0), math.radians(5.0)),
    lead_range: tuple[float, float] = (0.2, 0.6),
    turn_time_range: tuple[float, float] = (0.25, 0.5),
    hold_range: tuple[float, float] = (0.8, 2.0),
    back_time_range: tuple[float, float] = (0.3, 0.6),
    amplitude_spread: float = 0.3,
    peak_speed_range: tuple[float, float] = (0.5, 1.0),
    return_probability: float = 0.5,
    expression_changes: tuple[int, int] = (0, 2),
    expression_duration: tuple[float, float] = (1.0, 4.0),
    arm_model: ArmMotionModel | None = None,
    box: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] = REACH_BOX,
    attention_threshold: float = HEAD_TURN_THRESHOLD,
) -> ScriptedPerson:
    r"""A random scripted person for Monte Carlo episodes (deterministic per ``rng`` seed).

    - **Start**: hand uniform in x 0.95–1.15, y −0.20–0.20, z 0.80–0.90 m (clipped
      to ``box``); head at :data:`DEFAULT_HEAD`.
    - **Head turns**: ``turns`` (1–3) of them, one per equal slot of [0.5 s,
      ``duration`` − 1 s], each placed uniformly within its slot; yaw magnitude
      uniform in ``yaw_range`` (10–45°) with a random side, pitch uniform in
      ``pitch_range``; out / hold / back times uniform in ``turn_time_range``,
      ``hold_range``, ``back_time_range`` (shortened if the slot is short). A turn
      whose combined magnitude is below ``attention_threshold`` (22°) is
      ``gaze_only``: the eyes turn, the head does not.
    - **Reaches**: after each turn, a lead time uniform in ``lead_range``
      (0.2–0.6 s), a minimum-jerk reach of amplitude
      :math:`D_{arm}(A) \cdot U(1 - \sigma, 1 + \sigma)` (``arm_model``'s
      displacement, default :class:`~qp_psdapf.human.ArmMotionModel`,
      :math:`\sigma` = ``amplitude_spread`` = 30 %) in the world direction the turn
      maps to (``DEFAULT_HUMAN_FRAME.to_world`` of the unit (yaw, pitch)), its
      target clipped to ``box`` (:data:`REACH_BOX`). Movement time
      :math:`T = 1.875\,A / v_{peak}` with :math:`v_{peak}` uniform in
      ``peak_speed_range`` (0.5–1 m/s), at least 0.3 s, then divided by
      ``hand_speed``. With probability ``return_probability`` the hand goes back to
      where it started the reach, ``lead`` after the head starts turning back (not
      before the reach ends), if that return is over before the next turn's slot;
      otherwise it stays and the next reach starts from there. Reach starts are
      made strictly increasing.
    - **Expressions**: ``expression_changes`` (0–2) episodes of happy, sad or
      surprise (uniform), one per equal slot of the episode, lasting uniform
      ``expression_duration`` (1–4 s); neutral otherwise.

    Args:
        rng: A generator, or a seed for :func:`numpy.random.default_rng`.
        hand_speed: Speed factor of every reach (durations ∝ 1/``hand_speed``);
            1.0 = natural reaching (peak 0.5–1 m/s) [-] (> 0).
        duration: Episode length [s] (>= 3).
        turns: Inclusive range of the number of head turns.
        yaw_range: Range of the turn's yaw magnitude [rad].
        pitch_range: Range of the turn's pitch [rad].
        lead_range: Range of the delay from turn start to reach start [s].
        turn_time_range: Range of the turn-out time [s].
        hold_range: Range of the hold time [s].
        back_time_range: Range of the turn-back time [s].
        amplitude_spread: Relative spread of the reach amplitude [-] (in [0, 1)).
        peak_speed_range: Range of the natural peak hand speed [m/s].
        return_probability: Probability that the hand returns after a turn [-].
        expression_changes: Inclusive range of the number of abnormal-expression
            episodes.
        expression_duration: Range of an expression episode's length [s].
        arm_model: Source of :math:`D_{arm}` (default ``ArmMotionModel()``).
        box: Reachable hand-centre box ``((x0, x1), (y0, y1), (z0, z1))`` [m].
        attention_threshold: Gaze-only below, head turn at or above [rad].

    Returns:
        The scripted person.
    """
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    if not (math.isfinite(hand_speed) and hand_speed > 0.0):
        raise ConfigError(f"random_person: hand_speed must be > 0, got {hand_speed!r}")
    if not (math.isfinite(duration) and duration >= 3.0):
        raise ConfigError(f"random_person: duration must be >= 3 s, got {duration!r}")
    if not 0.0 <= amplitude_spread < 1.0:
        raise ConfigError("random_person: amplitude_spread must be in [0, 1)")
    if not (1 <= turns[0] <= turns[1]):
        raise ConfigError(f"random_person: turns must be 1 <= lo <= hi, got {turns!r}")
    model = arm_model or ArmMotionModel()

    def uniform(r: tuple[float, float]) -> float:
        return float(gen.uniform(r[0], r[1])) if r[1] > r[0] else float(r[0])

    hand0 = _clip_box(
        np.array([uniform((0.95, 1.15)), uniform((-0.20, 0.20)), uniform((0.80, 0.90))]), box
    )
    n_turns = int(gen.integers(turns[0], turns[1] + 1))
    t_lo, t_hi = 0.5, duration - 1.0
    slot = (t_hi - t_lo) / n_turns
    head_turns: list[HeadTurn] = []
    reaches: list[MinimumJerkReach] = []
    hand = hand0.copy()
    last_start = -math.inf
    for k in range(n_turns):
        yaw = uniform(yaw_range) * (1.0 if gen.random() < 0.5 else -1.0)
        pitch = uniform(pitch_range)
        out, hold, back = uniform(turn_time_range), uniform(hold_range), uniform(back_time_range)
        lead = uniform(lead_range)
        spread = uniform((1.0 - amplitude_spread, 1.0 + amplitude_spread))
        peak = uniform(peak_speed_range)
        peak_back = uniform(peak_speed_range)
        returns = gen.random() < return_probability
        length = out + hold + back
        if length > 0.9 * slot:  # shorten the hold (then everything) to fit the slot
            hold = max(0.0, 0.9 * slot - out - back)
            length = out + hold + back
            if length > 0.9 * slot:
                scale = 0.9 * slot / length
                out, hold, back = out * scale, hold * scale, back * scale
                length = 0.9 * slot
        start = t_lo + k * slot + uniform((0.0, max(0.0, slot - length)))
        turn = HeadTurn(
            start,
            out,
            hold,
            back,
            yaw,
            pitch,
            gaze_only=math.hypot(yaw, pitch) < attention_threshold,
        )
        head_turns.append(turn)
        mag = turn.magnitude
        direction = DEFAULT_HUMAN_FRAME.to_world((yaw / mag, pitch / mag))
        amplitude = float(model.displacement(mag)) * spread
        target = _clip_box(hand + amplitude * direction, box)
        actual = float(np.linalg.norm(target - hand))
        if actual <= 1e-3:
            continue
        # starts strictly increase, so the superposition order is the creation order
        reach_start = max(start + lead, last_start + 1e-3)
        move = max(MIN_MOVE_TIME, MIN_JERK_PEAK * actual / peak) / hand_speed
        reaches.append(MinimumJerkReach(reach_start, move, tuple(target)))
        last_start = reach_start
        # the return follows the turn back, and must be over before the next slot
        back_start = max(start + out + hold + lead, reach_start + move)
        move_back = max(MIN_MOVE_TIME, MIN_JERK_PEAK * actual / peak_back) / hand_speed
        if returns and back_start + move_back <= t_lo + (k + 1) * slot:
            reaches.append(MinimumJerkReach(back_start, move_back, tuple(hand)))
            last_start = back_start
        else:
            hand = target
    script: list[tuple[float, Expression]] = []
    n_expr = int(gen.integers(expression_changes[0], expression_changes[1] + 1))
    if n_expr > 0:
        slot = duration / n_expr
        for k in range(n_expr):
            length = min(uniform(expression_duration), 0.9 * slot)
            t0 = k * slot + uniform((0.0, max(0.0, slot - length)))
            expression = (Expression.HAPPY, Expression.SAD, Expression.SURPRISE)[
                int(gen.integers(0, 3))
            ]
            script += [(t0, expression), (t0 + length, Expression.NEUTRAL)]
    return ScriptedPerson(
        hand=(float(hand0[0]), float(hand0[1]), float(hand0[2])),
        head=DEFAULT_HEAD,
        reaches=tuple(reaches),
        turns=tuple(head_turns),
        expressions=tuple(script),
        duration=duration,
        attention_threshold=attention_threshold,
    )
