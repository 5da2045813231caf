"""Random scripted persons for Monte Carlo episodes (deterministic per seed).

The ranges are in :func:`random_person`'s docstring and ``docs/simulation.md``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ...core.exceptions import ConfigError
from ...human.attention import HEAD_TURN_THRESHOLD
from ...human.frame import DEFAULT_HUMAN_FRAME
from ...human.prediction import ArmMotionModel
from ...human.state import Expression
from .geometry import DEFAULT_HEAD, REACH_BOX
from .reaches import MIN_JERK_PEAK, MinimumJerkReach
from .sample import FloatArray
from .scripted import ScriptedPerson
from .turns import HeadTurn

MIN_MOVE_TIME = 0.3
"""Shortest reach :func:`random_person` draws, before ``hand_speed`` scaling [s]."""

#: The abnormal expressions a random person shows, drawn uniformly.
_ABNORMAL = (Expression.HAPPY, Expression.SAD, Expression.SURPRISE)


def _clip_box(p: FloatArray, box: Sequence[tuple[float, float]]) -> FloatArray:
    return np.array([min(max(float(p[i]), box[i][0]), box[i][1]) for i in range(3)])


def _uniform(gen: np.random.Generator, r: tuple[float, float]) -> float:
    """A uniform draw in ``r``; a degenerate range gives its low end and draws nothing."""
    return float(gen.uniform(r[0], r[1])) if r[1] > r[0] else float(r[0])


def _check(
    hand_speed: float, duration: float, amplitude_spread: float, turns: tuple[int, int]
) -> None:
    """Raise :class:`ConfigError` on out-of-range :func:`random_person` arguments."""
    if not (math.isfinite(hand_speed) and hand_speed > 0.0):
        raise ConfigError(f"random_person: hand_speed must be > 0, got {hand_speed!r}")
    if not (math.isfinite(duration) and duration >= 3.0):
        raise ConfigError(f"random_person: duration must be >= 3 s, got {duration!r}")
    if not 0.0 <= amplitude_spread < 1.0:
        raise ConfigError("random_person: amplitude_spread must be in [0, 1)")
    if not (1 <= turns[0] <= turns[1]):
        raise ConfigError(f"random_person: turns must be 1 <= lo <= hi, got {turns!r}")


def _fit_to_slot(
    out: float, hold: float, back: float, slot: float
) -> tuple[float, float, float, float]:
    """A turn's out, hold and back times [s] fitted to 90 % of its ``slot`` [s], and their sum.

    The hold is shortened first, then every leg alike.
    """
    length = out + hold + back
    if length > 0.9 * slot:
        hold = max(0.0, 0.9 * slot - out - back)
        length = out + hold + back
        if length > 0.9 * slot:
            scale = 0.9 * slot / length
            out, hold, back = out * scale, hold * scale, back * scale
            length = 0.9 * slot
    return out, hold, back, length


def _draw_expressions(
    gen: np.random.Generator,
    changes: tuple[int, int],
    lengths: tuple[float, float],
    duration: float,
) -> list[tuple[float, Expression]]:
    """The expression script: abnormal episodes [s], one per equal slot of ``duration`` [s]."""
    script: list[tuple[float, Expression]] = []
    n_expr = int(gen.integers(changes[0], changes[1] + 1))
    if n_expr > 0:
        slot = duration / n_expr
        for k in range(n_expr):
            length = min(_uniform(gen, lengths), 0.9 * slot)
            t0 = k * slot + _uniform(gen, (0.0, max(0.0, slot - length)))
            expression = _ABNORMAL[int(gen.integers(0, 3))]
            script += [(t0, expression), (t0 + length, Expression.NEUTRAL)]
    return script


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
    _check(hand_speed, duration, amplitude_spread, turns)
    model = arm_model or ArmMotionModel()
    hand0 = _clip_box(
        np.array(
            [
                _uniform(gen, (0.95, 1.15)),
                _uniform(gen, (-0.20, 0.20)),
                _uniform(gen, (0.80, 0.90)),
            ]
        ),
        box,
    )
    n_turns = int(gen.integers(turns[0], turns[1] + 1))
    t_lo, t_hi = 0.5, duration - 1.0
    slot = (t_hi - t_lo) / n_turns
    head_turns: list[HeadTurn] = []
    reaches: list[MinimumJerkReach] = []
    hand = hand0.copy()
    last_start = -math.inf
    for k in range(n_turns):
        yaw = _uniform(gen, yaw_range) * (1.0 if gen.random() < 0.5 else -1.0)
        pitch = _uniform(gen, pitch_range)
        out, hold, back = (
            _uniform(gen, turn_time_range),
            _uniform(gen, hold_range),
            _uniform(gen, back_time_range),
        )
        lead = _uniform(gen, lead_range)
        spread = _uniform(gen, (1.0 - amplitude_spread, 1.0 + amplitude_spread))
        peak = _uniform(gen, peak_speed_range)
        peak_back = _uniform(gen, peak_speed_range)
        returns = gen.random() < return_probability
        out, hold, back, length = _fit_to_slot(out, hold, back, slot)
        start = t_lo + k * slot + _uniform(gen, (0.0, max(0.0, slot - length)))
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
    script = _draw_expressions(gen, expression_changes, expression_duration, duration)
    return ScriptedPerson(
        hand=(float(hand0[0]), float(hand0[1]), float(hand0[2])),
        head=DEFAULT_HEAD,
        reaches=tuple(reaches),
        turns=tuple(head_turns),
        expressions=tuple(script),
        duration=duration,
        attention_threshold=attention_threshold,
    )


__all__ = ["MIN_MOVE_TIME", "random_person"]
