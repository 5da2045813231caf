"""A person following a script of reaches, head turns and expressions.

The script is compiled into plain float tuples, so a sample costs a few
microseconds. Signs and the head's orientation are described in
:mod:`qp_psdapf.sim.person`.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ...core.exceptions import ConfigError
from ...core.rotations import head_turn, x_axis_turn
from ...core.vectors import Vec3Like, vec3
from ...human.attention import HEAD_TURN_THRESHOLD
from ...human.state import Expression
from .geometry import DEFAULT_ELBOW_OFFSET, DEFAULT_HAND, DEFAULT_HEAD
from .reaches import MinimumJerkReach, min_jerk
from .sample import FloatArray, Person, PersonSample, read_only
from .turns import HeadTurn, turn_fraction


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
            head=read_only(head),
            hand_quat=read_only(x_axis_turn(*offset)),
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
            f = turn_fraction(t, t0, out, t_back, back)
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


__all__ = ["ScriptedPerson"]
