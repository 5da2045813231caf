r"""The evasion oracle: could this arm have kept ``d_min``?

For an episode in which the true separation went below ``d_min``, the oracle
searches escape motions of the same simulated arm (its servos, its joint
position, velocity and acceleration limits: :mod:`~qp_psdapf.safety.escapes`)
fired at the moments the controller could have fired them, and replays each
against the person's *true* recorded motion in MuJoCo's physics. A case where any
escape keeps the separation at or above ``d_min`` is **avoidable**: the
controller did not, though it could have.

**When an escape may fire** (seeing the hand as the controller saw it). For each
*violation event* (a run of ticks below ``d_min``), the first sign of the
approach is the first tick of the last run of *threat* ticks before it (at most
``lookback`` before; gaps of up to ``merge_gap`` allowed within a run), a threat
being judged on the hand as perceived (the delivered measurements, with their
latency and noise; a frame that jumped farther than any hand moves is a phantom
and ignored; the velocity is taken over the last believed frames:
:mod:`~qp_psdapf.safety.perception`):

.. math::

    \text{threat}_k \iff d_k < d_{sign} \ \wedge\
        \left(-n_k^\top v_k > v_{sign} \ \vee\ n_k^\top v_{r,k} > v_{sign}\right)

with :math:`d_k` the distance from the perceived hand to the nearest robot geom,
:math:`n_k` the unit normal from the robot to it, :math:`v_k` the perceived hand
velocity and :math:`v_{r,k}` the velocity of the robot's witness point (the
controller knows its own joints): the hand coming at the robot, or the robot at
the hand (each on its own: a robot fleeing a hand does not hide the hand's
approach). A sign must stand out of the perception's noise: the hand's threshold
is at least three times the noise of the perceived velocity, estimated from the
perceived positions themselves (the median absolute deviation of their second
differences, which motion hardly affects at 30 Hz), so that a noise spike is not
taken for an approach. A hand at
rest beside a still arm is no sign; the same hand starting to move is. Unknown
means dangerous: a tracker that stops delivering (the measurement older than its
usual age plus ``stale_after``) while the last perceived hand was within
:math:`d_{sign}` is a threat too. Escapes
fire at that tick and ``fire_delays`` after it (never after the event began). An
event at the very first tick, or with no sign before it, is unavoidable: nothing
seen could have prompted an escape.

**Two hands.** Each hand's approach is judged on its own (a sign when either comes),
and the escapes are replayed against both hands' true motion.

**What counts as kept.** The separation stays at or above ``d_min`` from the fire
tick to ``settle`` after the event's last tick (the escape holds its end pose).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import mujoco
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.names import HAND_BODY, HEAD_BODY, SECOND_HAND_BODY
from ..core.rotations import x_axis_quaternion
from ..robot.servo import ServoReference
from .escapes import EscapeMotion, escape_library
from .meter import SeparationMeter
from .perception import perceive_hand

FloatArray = npt.NDArray[np.float64]


class EpisodeRecord(Protocol):
    """What the oracle reads of an episode (:class:`~qp_psdapf.sim.log.EpisodeLog` has it)."""

    t: FloatArray
    q: FloatArray
    qvel: FloatArray
    reference: FloatArray
    hand: FloatArray
    elbow: FloatArray
    head: FloatArray
    separation: FloatArray
    hand_measured: FloatArray
    hand_measured_t: FloatArray
    second_hand: FloatArray
    second_hand_measured: FloatArray
    meta: dict[str, Any]


@dataclass(frozen=True)
class EscapeTrial:
    """One escape tried: which, when, and the smallest true separation it kept.

    Attributes:
        escape: The escape's name.
        fire_time: When it fired [s].
        min_separation: Smallest true separation from the fire tick to the end of
            the window [m].
    """

    escape: str
    fire_time: float
    min_separation: float


@dataclass(frozen=True)
class OracleVerdict:
    """The oracle's answer for one episode.

    Attributes:
        avoidable: ``True`` if some escape kept ``d_min`` for some violation event,
            ``False`` if none did, ``None`` if the floor held or the log lacks the
            second hand its episode had (a log older than that series).
        escape: The escape that kept it (first avoidable event), or ``None``.
        fire_time: When that escape fired [s], or ``None``.
        events: Violation events found.
        reason: A sentence saying why.
        trials: Every escape tried, best first.
    """

    avoidable: bool | None
    escape: str | None = None
    fire_time: float | None = None
    events: int = 0
    reason: str = ""
    trials: tuple[EscapeTrial, ...] = field(default=(), repr=False)

    @property
    def label(self) -> str:
        """``"true"``, ``"false"`` or ``""`` (floor held), as ``metrics.csv`` writes it."""
        if self.avoidable is None:
            return ""
        return "true" if self.avoidable else "false"


class EvasionOracle:
    """Decides whether keeping ``d_min`` was physically possible (module docstring).

    Args:
        model: The scene the episode ran in (with TIAGo's servos).
        escapes: The escapes to try (default :func:`~.escapes.escape_library`).
        sign_distance: :math:`d_{sign}` [m].
        sign_speed: :math:`v_{sign}` [m/s].
        merge_gap: Gaps in the threat run that still count as one approach [s].
        lookback: How long before a violation event its threat run may have ended [s].
        stale_after: A measurement this much older than usual means the track is lost [s].
        max_hand_speed: A perceived hand that jumped faster than this since the last
            believed frame is a phantom, no sign [m/s].
        jump_tolerance: Noise allowance on that jump [m].
        fire_delays: Delays after the first sign at which escapes also fire [s].
        settle: How long after a violation event an escape must keep ``d_min`` [s].
        max_reference_lag: The servos' reference lag bound [rad, m] (as the runner's).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        escapes: tuple[EscapeMotion, ...] | None = None,
        sign_distance: float = 0.6,
        sign_speed: float = 0.25,
        merge_gap: float = 0.1,
        lookback: float = 0.3,
        stale_after: float = 0.05,
        max_hand_speed: float = 2.5,
        jump_tolerance: float = 0.05,
        fire_delays: tuple[float, ...] = (0.0, 0.03, 0.06, 0.1),
        settle: float = 1.0,
        max_reference_lag: float = 0.1,
    ) -> None:
        if not (sign_distance > 0 and sign_speed >= 0 and settle >= 0):
            raise ConfigError("EvasionOracle distances, speeds and times must be >= 0")
        self.model = model
        self.escapes = escapes if escapes is not None else escape_library(model)
        self.sign_distance = float(sign_distance)
        self.sign_speed = float(sign_speed)
        self.merge_gap = float(merge_gap)
        self.lookback = float(lookback)
        self.stale_after = float(stale_after)
        self.max_hand_speed = float(max_hand_speed)
        self.jump_tolerance = float(jump_tolerance)
        self.fire_delays = tuple(sorted(float(d) for d in fire_delays))
        self.settle = float(settle)
        self.max_reference_lag = float(max_reference_lag)
        self._meter = SeparationMeter(model)
        self._scratch = mujoco.MjData(model)  # the escapes' kinematics
        self._hand_mocap = int(model.body_mocapid[model.body(HAND_BODY).id])
        self._head_mocap = int(model.body_mocapid[model.body(HEAD_BODY).id])
        second = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, SECOND_HAND_BODY)
        self._second_mocap = int(model.body_mocapid[second]) if second >= 0 else -1

    # -- the verdict ------------------------------------------------------------------

    def evaluate(self, record: EpisodeRecord, d_min: float | None = None) -> OracleVerdict:
        """The verdict for one episode.

        Args:
            record: The episode (its log).
            d_min: The floor [m]; default the one in ``record.meta``.

        Raises:
            ConfigError: The record lacks what the oracle needs (an old log).
        """
        d_min = float(record.meta["d_min"] if d_min is None else d_min)
        separation = np.asarray(record.separation, dtype=float)
        if not np.all(np.isfinite(np.asarray(record.qvel))):
            raise ConfigError("the episode log has no joint velocities (written by an old version)")
        below = separation < d_min
        if not below.any():
            return OracleVerdict(None, reason="the floor held")
        if int(record.meta.get("hands", 1)) > 1 and not self._knows_second_hand(record):
            return OracleVerdict(None, reason="two hands: the log has no second hand to judge")
        events = _runs(below)
        dt = float(record.meta.get("dt", 0.01))
        threat = self.threats(record)
        trials: list[EscapeTrial] = []
        reasons = []
        for start, end in events:
            if start == 0:
                reasons.append(f"below d_min from the start (t = {record.t[0]:.2f} s)")
                continue
            sign = self._first_sign(threat, start, dt)
            if sign is None:
                reasons.append(f"no sign of an approach before t = {record.t[start]:.2f} s")
                continue
            window_end = min(len(separation), end + round(self.settle / dt))
            event_trials = []
            for delay in self.fire_delays:
                fire = sign + round(delay / dt)
                if fire >= start:
                    break
                for escape in self.escapes:
                    kept = self.replay(record, escape, fire, window_end)
                    event_trials.append(EscapeTrial(escape.name, float(record.t[fire]), kept))
            trials.extend(event_trials)
            winners = [trial for trial in event_trials if trial.min_separation >= d_min]
            if winners:
                best = max(winners, key=lambda trial: trial.min_separation)
                ordered = tuple(sorted(trials, key=lambda trial: -trial.min_separation))
                return OracleVerdict(
                    True,
                    best.escape,
                    best.fire_time,
                    len(events),
                    f"{best.escape} fired at t = {best.fire_time:.2f} s kept "
                    f"{best.min_separation * 100:.1f} cm",
                    ordered,
                )
            best_kept = max((trial.min_separation for trial in event_trials), default=-math.inf)
            reasons.append(
                f"no escape fired from t = {record.t[sign]:.2f} s kept d_min "
                f"(best {best_kept * 100:.1f} cm)"
            )
        ordered = tuple(sorted(trials, key=lambda trial: -trial.min_separation))
        return OracleVerdict(False, events=len(events), reason="; ".join(reasons), trials=ordered)

    # -- pieces -----------------------------------------------------------------------

    def _knows_second_hand(self, record: EpisodeRecord) -> bool:
        """Whether the scene and the log have the second hand the episode had."""
        second = getattr(record, "second_hand", None)
        return self._second_mocap >= 0 and second is not None and bool(np.isfinite(second).any())

    def threats(self, record: EpisodeRecord) -> npt.NDArray[np.bool_]:
        """Whether a perceived hand was a threat at each tick (module docstring).

        With two hands, each is judged on its own (the other parked), and a tick is a
        threat when either hand is.
        """
        out = self._hand_threats(record, record.hand_measured, self._hand_mocap)
        if self._knows_second_hand(record):
            out |= self._hand_threats(record, record.second_hand_measured, self._second_mocap)
        return out

    def _hand_threats(
        self, record: EpisodeRecord, measured: FloatArray, mocap: int
    ) -> npt.NDArray[np.bool_]:
        """Whether the hand perceived at ``measured`` (its mocap ``mocap``) was a threat."""
        model = self.model
        n = len(record.t)
        out = np.zeros(n, dtype=bool)
        mocap_pos = np.zeros((model.nmocap, 3))
        mocap_quat = np.tile([1.0, 0.0, 0.0, 0.0], (model.nmocap, 1))
        mocap_pos[:] = (0.0, 0.0, -100.0)
        qpos = np.zeros(model.nq)
        qvel = np.zeros(model.nv)
        seen = perceive_hand(
            record.t,
            measured,
            record.hand_measured_t,
            self.max_hand_speed,
            self.jump_tolerance,
        )
        hand_sign = max(self.sign_speed, 3.0 * seen.velocity_noise)
        for k in range(n):
            if not seen.believed[k]:
                continue
            hand_velocity = seen.velocities[k]
            mocap_pos[mocap] = seen.positions[k]
            if mocap == self._hand_mocap:
                mocap_quat[mocap] = x_axis_quaternion(record.elbow[k] - record.hand[k])
            mocap_pos[self._head_mocap] = record.head[k]
            qpos[: record.q.shape[1]] = record.q[k]
            qvel[: record.q.shape[1]] = record.qvel[k]
            pair = self._meter.closest(qpos, mocap_pos, mocap_quat, qvel)
            approach = -float(pair.normal @ hand_velocity)
            lost = bool(seen.age[k] > seen.usual_age + self.stale_after)
            moving = approach > hand_sign or pair.closing_speed > self.sign_speed
            out[k] = pair.distance < self.sign_distance and (moving or lost)
        return out

    def _first_sign(self, threat: npt.NDArray[np.bool_], start: int, dt: float) -> int | None:
        """First tick of the threat run leading into the event starting at ``start``.

        The latest threat tick at most ``lookback`` before the event, then back
        through the run it belongs to (gaps of up to ``merge_gap`` allowed).
        """
        earliest = max(0, start - round(self.lookback / dt))
        recent = np.flatnonzero(threat[earliest : start + 1])
        if not recent.size:
            return None
        gap = max(1, round(self.merge_gap / dt))
        first = earliest + int(recent[-1])
        k = first - 1
        misses = 0
        while k >= 0:
            if threat[k]:
                first = k
                misses = 0
            else:
                misses += 1
                if misses > gap:
                    break
            k -= 1
        return first

    def replay(self, record: EpisodeRecord, escape: EscapeMotion, fire: int, end: int) -> float:
        """Smallest true separation over ticks ``[fire, end)`` with ``escape`` fired at ``fire``."""
        model = self.model
        dt = float(record.meta.get("dt", 0.01))
        physics = bool(record.meta.get("physics", True))
        data = mujoco.MjData(model)
        n_joints = record.q.shape[1]
        data.qpos[:n_joints] = record.q[fire]
        data.qvel[:n_joints] = record.qvel[fire]
        data.ctrl[:n_joints] = record.reference[fire]
        servo = ServoReference(model, self.max_reference_lag, n_joints)
        servo.reset(record.reference[fire])
        ticks = end - fire
        references = escape.references(
            model,
            np.asarray(record.q[fire], dtype=float),
            np.asarray(record.reference[fire], dtype=float),
            np.asarray(record.qvel[fire], dtype=float),
            dt,
            ticks,
            self._scratch,
        )
        lowest = math.inf
        second = self._second_mocap if self._knows_second_hand(record) else -1
        if self._second_mocap >= 0:
            data.mocap_pos[self._second_mocap] = (0.0, 0.0, -100.0)
        for i in range(ticks):
            k = fire + i
            if second >= 0:
                data.mocap_pos[second] = record.second_hand[k]
            data.mocap_pos[self._hand_mocap] = record.hand[k]
            data.mocap_quat[self._hand_mocap] = x_axis_quaternion(record.elbow[k] - record.hand[k])
            data.mocap_pos[self._head_mocap] = record.head[k]
            if i == 0:
                mujoco.mj_forward(model, data)
            lowest = min(lowest, self._meter(data.qpos, data.mocap_pos, data.mocap_quat))
            servo.track(references[i], data.qpos[:n_joints])
            servo.step(data, dt, physics)
        return lowest


def _runs(mask: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    """``(first, last)`` tick of every run of ``True``."""
    runs = []
    start = None
    for k, value in enumerate(mask.tolist()):
        if value and start is None:
            start = k
        elif not value and start is not None:
            runs.append((start, k - 1))
            start = None
    if start is not None:
        runs.append((start, len(mask) - 1))
    return runs


__all__ = ["EpisodeRecord", "EscapeTrial", "EvasionOracle", "OracleVerdict"]
