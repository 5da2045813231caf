"""The layouts of the people's parts: each one's row names and allowed pairs, made once.

A layout is what :class:`~qp_psdapf.human.bodies.HumanBodies` holds besides numbers:
its parts' names, kinds and people. The parts come and go as a hand moves (its path,
its forearm, a prediction), so the same few layouts recur; making one's names and pairs
took some 50 µs, looking it up takes one.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ...human.bodies import PART_KINDS, HumanBodies

BoolArray = npt.NDArray[np.bool_]
#: A layout: the parts' names, their kinds' and people's bytes.
Layout = tuple[tuple[str, ...], bytes, bytes]

#: How many layouts are kept: one person's parts make a few dozen at most.
KEPT_LAYOUTS = 256


class PartLayouts:
    """Each layout's row names and which (robot shape, part) pairs may make rows.

    Args:
        path_shape: Which robot shapes a path part is kept from, (R,).
    """

    def __init__(self, path_shape: BoolArray) -> None:
        self.path_shape = np.asarray(path_shape, dtype=bool)
        self._known: dict[Layout, tuple[tuple[str, ...], BoolArray]] = {}
        self._last: tuple[object, object, object, Layout] | None = None

    @staticmethod
    def layout(bodies: HumanBodies) -> Layout:
        """The layout of ``bodies`` (equal for parts of the same names, kinds and people).

        The names are taken as a tuple: trusted parts (not checked) may hand a list.
        """
        return tuple(bodies.names), bodies.kind.tobytes(), bodies.person.tobytes()

    def layout_of(self, bodies: HumanBodies, trusted: bool) -> Layout:
        """:meth:`layout`; for ``trusted`` parts, the last one again for the same arrays.

        Args:
            bodies: The parts.
            trusted: Whether their caller never writes the names, kinds and people it
                handed (the controller's own parts): the same objects as the last call's
                are then the same layout, known without reading them.
        """
        names, kind, person = bodies.names, bodies.kind, bodies.person
        last = self._last
        if (
            trusted
            and last is not None
            and names is last[0]
            and kind is last[1]
            and person is last[2]
        ):
            return last[3]
        layout = self.layout(bodies)
        self._last = (names, kind, person, layout)
        return layout

    def names_and_pairs(
        self, layout: Layout, bodies: HumanBodies
    ) -> tuple[tuple[str, ...], BoolArray]:
        """The rows' part names and the allowed pairs of ``bodies``, whose layout is ``layout``.

        The names are ``person<k>.<name>`` when there is more than one person; the
        allowed pairs, (R, P), are read-only: every tick of the layout shares them.
        """
        known = self._known.get(layout)
        if known is None:
            known = self._made(bodies)
            if len(self._known) < KEPT_LAYOUTS:
                self._known[layout] = known
        return known

    def _made(self, bodies: HumanBodies) -> tuple[tuple[str, ...], BoolArray]:
        people = bodies.person.tolist()
        one_person = len(set(people)) <= 1
        names = tuple(
            name if one_person else f"person{who}.{name}"
            for name, who in zip(bodies.names, people, strict=True)
        )
        allowed = np.ones((self.path_shape.shape[0], len(names)), dtype=bool)
        path = bodies.kind == PART_KINDS.index("path")
        if path.any():
            allowed[:, path] = self.path_shape[:, None]
        allowed.setflags(write=False)
        return names, allowed


__all__ = ["KEPT_LAYOUTS", "Layout", "PartLayouts"]
