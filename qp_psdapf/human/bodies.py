r"""The people in the workspace as one value: body parts, each a capsule or a sphere.

A body part is a capsule with core segment :math:`[a, b]` and radius :math:`r` (a
sphere when :math:`a = b`), moving at :math:`v` and known to within :math:`u` beyond
the separation's usual uncertainty. Parts are grouped by person, and each says what
it is:

* ``"measured"``: where a tracked part is now (a hand, a forearm, a head); its
  velocity is fed forward into the rows.
* ``"predicted"``: where a part is expected to be (the paper's :math:`P_{pre}`); it is
  kept from as if still, and its rows may yield.
* ``"path"``: the way a moving part will sweep over the next instants; kept from by
  the arm proper only (the torso and the head cannot get out of a hand's way).

:class:`HumanBodies` is what the separation limit is handed each tick (a value: no
mocap body, no geom size). ``HumanBodies.hand(position)`` is the one-hand shorthand.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError, DataError

FloatArray = npt.NDArray[np.float64]

#: What a body part stands for (see the module docstring).
PART_KINDS = ("measured", "predicted", "path")
MEASURED, PREDICTED, PATH = range(3)

#: Radius of a hand seen as a sphere [m] (a fist, 9 cm across).
HAND_RADIUS = 0.045

_ZERO3 = np.zeros(3)


def _point(name: str, value: npt.ArrayLike) -> FloatArray:
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ConfigError(f"{name} must be 3 finite numbers, got {value!r}")
    return array


class BodyPart(NamedTuple):
    """One part of a person: a capsule from ``start`` to ``end`` (a sphere if equal).

    Attributes:
        start: One end of the core segment [m], shape (3,).
        end: The other end [m], shape (3,).
        radius: Radius about the segment [m].
        velocity: World velocity [m/s], shape (3,).
        uncertainty: How far the part may be beyond where it is drawn, on top of the
            separation's own :math:`Z_d` [m] (a lost track's reachable set).
        kind: One of :data:`PART_KINDS`.
        person: Which person it belongs to.
        name: What it is, for the rows' names (``"hand"``, ``"forearm"``, ...).
    """

    start: FloatArray
    end: FloatArray
    radius: float
    velocity: FloatArray = _ZERO3
    uncertainty: float = 0.0
    kind: str = "measured"
    person: int = 0
    name: str = "hand"

    @classmethod
    def sphere(
        cls,
        centre: npt.ArrayLike,
        radius: float,
        velocity: npt.ArrayLike | None = None,
        **fields: object,
    ) -> BodyPart:
        """A spherical part (a hand, a head), checked."""
        c = _point("centre", centre)
        return cls.capsule(c, c, radius, velocity, **fields)

    @classmethod
    def capsule(
        cls,
        start: npt.ArrayLike,
        end: npt.ArrayLike,
        radius: float,
        velocity: npt.ArrayLike | None = None,
        **fields: object,
    ) -> BodyPart:
        """A capsule part (a forearm), checked.

        Raises:
            ConfigError: Non-finite points or velocity, a radius or an uncertainty
                below zero, an unknown kind.
        """
        radius = float(radius)
        if not (math.isfinite(radius) and radius >= 0.0):
            raise ConfigError(f"body part radius must be >= 0, got {radius!r}")
        v = _ZERO3 if velocity is None else _point("velocity", velocity)
        part = cls(_point("start", start), _point("end", end), radius, v, **fields)  # type: ignore[arg-type]
        if not (math.isfinite(part.uncertainty) and part.uncertainty >= 0.0):
            raise ConfigError(f"body part uncertainty must be >= 0, got {part.uncertainty!r}")
        if part.kind not in PART_KINDS:
            raise ConfigError(f"body part kind must be one of {PART_KINDS}, got {part.kind!r}")
        return part


class HumanBodies(NamedTuple):
    """Everybody's body parts at one instant: the value the separation limit is handed.

    Stored as arrays, one row per part (what the compiled rows read); :attr:`parts`
    gives them back as :class:`BodyPart` records. Build it with :meth:`of` (from
    parts) or :meth:`hand` (one hand).

    Attributes:
        start: One end of each part's core segment [m], (P, 3).
        end: The other end [m], (P, 3).
        radius: Radius of each part [m], (P,).
        velocity: Velocity of each part [m/s], (P, 3).
        uncertainty: Uncertainty of each part [m], (P,).
        kind: Index of each part's kind in :data:`PART_KINDS`, (P,).
        person: Person of each part, (P,).
        names: Name of each part.
        extra_delay: How much later than usual the perception behind them runs [s]:
            the separation's reaction time grows by it, and every part may be faster
            than seen by the speed it could gain meanwhile.
    """

    start: FloatArray = np.zeros((0, 3))
    end: FloatArray = np.zeros((0, 3))
    radius: FloatArray = np.zeros(0)
    velocity: FloatArray = np.zeros((0, 3))
    uncertainty: FloatArray = np.zeros(0)
    kind: npt.NDArray[np.intp] = np.zeros(0, dtype=np.intp)
    person: npt.NDArray[np.intp] = np.zeros(0, dtype=np.intp)
    names: tuple[str, ...] = ()
    extra_delay: float = 0.0

    @classmethod
    def of(cls, parts: Sequence[BodyPart], extra_delay: float = 0.0) -> HumanBodies:
        """From any sequence of parts (checked by their constructors).

        Raises:
            ConfigError: A negative or non-finite ``extra_delay``.
        """
        delay = float(extra_delay)
        if not (math.isfinite(delay) and delay >= 0.0):
            raise ConfigError(f"extra_delay must be >= 0 s, got {extra_delay!r}")
        if not parts:
            return cls(extra_delay=delay)
        return cls(
            np.array([p.start for p in parts], dtype=float),
            np.array([p.end for p in parts], dtype=float),
            np.array([p.radius for p in parts], dtype=float),
            np.array([p.velocity for p in parts], dtype=float),
            np.array([p.uncertainty for p in parts], dtype=float),
            np.array([PART_KINDS.index(p.kind) for p in parts], dtype=np.intp),
            np.array([p.person for p in parts], dtype=np.intp),
            tuple(p.name for p in parts),
            delay,
        )

    @classmethod
    def hand(
        cls,
        position: npt.ArrayLike,
        velocity: npt.ArrayLike | None = None,
        radius: float = HAND_RADIUS,
        uncertainty: float = 0.0,
    ) -> HumanBodies:
        """One hand, a sphere: the shorthand for the common case."""
        return cls.of([BodyPart.sphere(position, radius, velocity, uncertainty=uncertainty)])

    @property
    def parts(self) -> tuple[BodyPart, ...]:
        """The parts as records."""
        return tuple(
            BodyPart(
                self.start[i],
                self.end[i],
                float(self.radius[i]),
                self.velocity[i],
                float(self.uncertainty[i]),
                PART_KINDS[int(self.kind[i])],
                int(self.person[i]),
                self.names[i],
            )
            for i in range(len(self.names))
        )

    def merged(self, other: HumanBodies) -> HumanBodies:
        """These parts and ``other``'s (the larger extra delay of the two)."""
        if not other.names:
            return self
        if not self.names:
            return other._replace(extra_delay=max(self.extra_delay, other.extra_delay))
        return HumanBodies(
            np.concatenate((self.start, other.start)),
            np.concatenate((self.end, other.end)),
            np.concatenate((self.radius, other.radius)),
            np.concatenate((self.velocity, other.velocity)),
            np.concatenate((self.uncertainty, other.uncertainty)),
            np.concatenate((self.kind, other.kind)),
            np.concatenate((self.person, other.person)),
            self.names + other.names,
            max(self.extra_delay, other.extra_delay),
        )

    def check(self) -> str | None:
        """What is malformed about this value (``None``: nothing).

        Shapes that disagree, non-finite numbers, negative radii or uncertainties,
        unknown kinds.
        """
        count = len(self.names)
        shapes = (
            self.start.shape == (count, 3)
            and self.end.shape == (count, 3)
            and self.velocity.shape == (count, 3)
            and self.radius.shape == (count,)
            and self.uncertainty.shape == (count,)
            and self.kind.shape == (count,)
            and self.person.shape == (count,)
        )
        if not shapes:
            return f"body part arrays do not all have {count} rows"
        # Few numpy calls: the controller checks the parts in ``others`` every tick.
        sizes = np.concatenate((self.radius, self.uncertainty))
        numbers = np.concatenate(
            (self.start.ravel(), self.end.ravel(), self.velocity.ravel(), sizes)
        )
        if not np.isfinite(numbers).all():
            return "body parts must be finite"
        if count and sizes.min() < 0.0:
            return "body part radii and uncertainties must be >= 0"
        if count and (self.kind.min() < 0 or self.kind.max() >= len(PART_KINDS)):
            return f"body part kinds must index {PART_KINDS}"
        if not (math.isfinite(self.extra_delay) and self.extra_delay >= 0.0):
            return "extra_delay must be >= 0 s"
        return None

    def checked(self) -> HumanBodies:
        """This value with the arrays' types the compiled rows read, once :meth:`check` passes.

        Floats become C-contiguous ``float64``, kinds and people ``intp`` (integral
        values only), names a tuple of strings: a value built by hand with lists or
        ``float32`` arrays is read as the same parts.

        Raises:
            DataError: A field that is not numbers (or integers, for ``kind`` and
                ``person``), or what :meth:`check` finds.
        """
        try:
            floats = [
                np.ascontiguousarray(getattr(self, name), dtype=np.float64)
                for name in ("start", "end", "radius", "velocity", "uncertainty")
            ]
            extra_delay = float(self.extra_delay)
        except (TypeError, ValueError):
            raise DataError("body part positions, sizes and velocities must be numbers") from None
        integers = []
        for name in ("kind", "person"):
            raw = np.asarray(getattr(self, name))
            if raw.dtype.kind not in "iuf" or (
                raw.dtype.kind == "f" and not np.all(raw == np.round(raw))
            ):
                raise DataError(f"body part {name}s must be integers, got {raw!r}")
            integers.append(np.ascontiguousarray(raw, dtype=np.intp))
        names = self.names
        if not isinstance(names, (tuple, list)) or not all(isinstance(n, str) for n in names):
            raise DataError(f"body part names must be a tuple of strings, got {names!r}")
        start, end, radius, velocity, uncertainty = floats
        kind, person = integers
        value = HumanBodies(
            start, end, radius, velocity, uncertainty, kind, person, tuple(names), extra_delay
        )
        problem = value.check()
        if problem is not None:
            raise DataError(problem)
        return value

    @property
    def people(self) -> int:
        """How many people the parts belong to."""
        return len(set(self.person.tolist()))


__all__ = [
    "HAND_RADIUS",
    "MEASURED",
    "PART_KINDS",
    "PATH",
    "PREDICTED",
    "BodyPart",
    "HumanBodies",
]
