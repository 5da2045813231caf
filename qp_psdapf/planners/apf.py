"""Khatib's artificial potential field with a fixed step: the paper's "APF" baseline."""

from __future__ import annotations

import math

import numpy as np

from ..fields import attractive_force, classic_repulsive_force
from .base import Move, TaskSpacePlanner, Tick
from .config import PlainApfConfig
from .points import direction, hand_point, length


class PlainApf(TaskSpacePlanner):
    """Khatib's artificial potential field with a fixed step (the paper's "APF").

    The hand is a static point obstacle at its current position (its velocity is
    ignored); the force is attraction plus
    :func:`~qp_psdapf.fields.classic_repulsive_force`.

    Args:
        config: The parameters; the defaults of :class:`PlainApfConfig` when ``None``.
    """

    name = "apf"

    def __init__(self, config: PlainApfConfig | None = None) -> None:
        super().__init__()
        self.config: PlainApfConfig = config or PlainApfConfig()

    def _move(self, tick: Tick) -> Move:
        """Attraction plus classic repulsion from the current hand, at the fixed step."""
        c, x, hand = self.config, tick.x, tick.hand
        f_att = attractive_force(x, tick.goal, c.k_att)
        f_rep = np.zeros(3)
        p = math.inf
        if hand is not None:
            x_o, _ = hand_point(hand)
            f_rep = classic_repulsive_force(x, x_o, c.k_rep, c.p0)
            p = length(x - x_o)
        return Move(direction(f_att + f_rep), c.speed, c.step, (f_att, f_rep, np.zeros(3)), p)


__all__ = ["PlainApf"]
