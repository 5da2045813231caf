r"""The parts of ``Observation.others`` remembered: one the caller stops giving is lost, not gone.

The controller tracks the first person's hand itself; further parts reach it already
tracked (:attr:`~qp_psdapf.qp.values.Observation.others`). A measured part given at
one tick and missing from a later one is, to the controller, a track lost without a
word, and an unknown part is the worst plausible one: it is kept where it was last
given, still, and its uncertainty grows as a lost hand's reachable set does,

.. math:: u(t) = u_0 + \max(v_{h,max}, \lVert v_0 \rVert)\,(t - t_0),

from its last given velocity :math:`v_0` and uncertainty :math:`u_0` [m] at
:math:`t_0` [s], and :math:`v_{h,max}` the tracker's ``max_speed`` [m/s]. It is kept
until it is given again (a part is known by its person and name, and by its rank
among the parts of that person that share its name) or until the caller says it is
gone (:meth:`RememberedParts.forget`: the person left the workspace). Predicted and
path parts are not remembered: they are drawn from measured ones.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..human.bodies import MEASURED, BodyPart, HumanBodies

#: A part's key: its person, its name, its rank among that person's parts of that name.
PartKey = tuple[int, str, int]


class LostPart(NamedTuple):
    """A measured part as it was last given.

    Attributes:
        part: The part then (its velocity is dropped once lost).
        t: When it was last given [s].
        rate: How fast its uncertainty grows [m/s].
    """

    part: BodyPart
    t: float
    rate: float


def part_keys(bodies: HumanBodies) -> tuple[PartKey, ...]:
    """The keys of ``bodies``' measured parts, in their order."""
    seen: dict[tuple[int, str], int] = {}
    keys = []
    for person, name, kind in zip(
        bodies.person.tolist(), bodies.names, bodies.kind.tolist(), strict=True
    ):
        if kind != MEASURED:
            continue
        rank = seen.get((person, name), 0)
        seen[(person, name)] = rank + 1
        keys.append((person, name, rank))
    return tuple(keys)


class RememberedParts:
    """The last given ``others``, and the measured parts it had that are missing since.

    Args:
        max_speed: :math:`v_{h,max}`, the least rate of a lost part's growth [m/s].
    """

    def __init__(self, max_speed: float) -> None:
        self.max_speed = float(max_speed)
        self._given: HumanBodies | None = None
        self._given_keys: tuple[PartKey, ...] = ()
        self._given_t = 0.0
        self._signature: tuple[object, ...] | None = None  # None: to be worked out
        self._lost: dict[PartKey, LostPart] = {}

    @property
    def lost(self) -> tuple[PartKey, ...]:
        """The keys of the parts kept as lost."""
        return tuple(self._lost)

    def reset(self) -> None:
        """Forget every part, given or lost."""
        self._given, self._given_keys, self._signature, self._lost = None, (), None, {}

    def forget(self, person: int | None = None) -> None:
        """Forget one person's parts (``None``: everybody's): they left the workspace.

        Their lost parts are dropped, and their parts given last are not taken as lost
        when they are missing next.
        """
        if person is None:
            self.reset()
            return
        self._lost = {key: lost for key, lost in self._lost.items() if key[0] != person}
        self._given_keys = tuple(key for key in self._given_keys if key[0] != person)
        self._signature = None

    def update(self, others: HumanBodies | None, now: float) -> HumanBodies | None:
        """``others`` (checked) and every part lost from it, as the tick at ``now`` [s] has them.

        Returns:
            ``others`` itself while nothing is lost; else the lost parts after it (its
            extra delay kept), ``None`` while neither.
        """
        # The same names of the same people and kinds as last given: the same keys.
        signature = (
            () if others is None else (others.names, others.person.tobytes(), others.kind.tobytes())
        )
        if signature != self._signature:
            keys = () if others is None else part_keys(others)
            if keys != self._given_keys:
                self._take_missing(keys)
            self._given_keys, self._signature = keys, signature
        self._given, self._given_t = others, now
        if not self._lost:
            return others
        lost = HumanBodies.of(
            [
                kept.part._replace(
                    velocity=np.zeros(3),
                    uncertainty=kept.part.uncertainty + kept.rate * max(now - kept.t, 0.0),
                )
                for kept in self._lost.values()
            ]
        )
        return lost if others is None else others.merged(lost)

    def _take_missing(self, keys: tuple[PartKey, ...]) -> None:
        """Keep the last given parts missing from ``keys``; drop the lost ones found again."""
        present = set(keys)
        for key in present.intersection(self._lost):
            del self._lost[key]
        given = self._given
        if given is None:
            return
        measured = [i for i, kind in enumerate(given.kind.tolist()) if kind == MEASURED]
        parts = given.parts
        for key, i in zip(part_keys(given), measured, strict=True):
            if key in present or key in self._lost or key not in self._given_keys:
                continue
            part = parts[i]
            speed = float(np.linalg.norm(part.velocity))
            self._lost[key] = LostPart(part, self._given_t, max(self.max_speed, speed))


__all__ = ["LostPart", "PartKey", "RememberedParts", "part_keys"]
