r"""Where the person's left and up point in the world: maps head/gaze turns to world directions.

Turning angles come in the person's own frame (horizontal :math:`h` positive to
the person's left, vertical :math:`v` positive up; see
:mod:`qp_psdapf.human.attention`). The world direction a turn points the hand to is

.. math::

    d = h\,\hat l + v\,\hat u,

with :math:`\hat l` and :math:`\hat u` the person's left and up in the world.

**Default** (:data:`DEFAULT_HUMAN_FRAME`): the robot's base frame is the world
(x forward, y left, z up, ROS REP 103), and the person stands across the table
facing the robot, i.e. looking along world :math:`-x`. Their up is world
:math:`+z`; their left is :math:`\hat u \times \hat f = \hat z \times (-\hat x) = -\hat y`
— the robot's right, as for two people facing each other. So a person turning
to *their* left (positive :math:`h`) predicts hand motion towards world
:math:`-y`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError

FloatArray = npt.NDArray[np.float64]

_TOL = 1e-6


def _unit3(name: str, v: npt.ArrayLike) -> tuple[float, float, float]:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ConfigError(f"HumanFrame: {name} must be three finite numbers, got {v!r}")
    n = float(np.linalg.norm(a))
    if n < _TOL:
        raise ConfigError(f"HumanFrame: {name} must be non-zero")
    a = a / n
    return (float(a[0]), float(a[1]), float(a[2]))


@dataclass(frozen=True)
class HumanFrame:
    """The person's left and up directions in the world frame.

    Both are normalised on construction and must be orthogonal.

    Attributes:
        left: The person's left, world frame [-], shape (3,).
        up: The person's up, world frame [-], shape (3,).
    """

    left: tuple[float, float, float] = (0.0, -1.0, 0.0)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        left = _unit3("left", self.left)
        up = _unit3("up", self.up)
        cos = abs(float(np.dot(left, up)))
        if cos > 1e-3:
            angle = math.degrees(math.acos(min(cos, 1.0)))
            raise ConfigError(
                f"HumanFrame: left and up must be orthogonal, they are {angle:.2f}° apart"
            )
        object.__setattr__(self, "left", left)
        object.__setattr__(self, "up", up)

    @classmethod
    def facing(cls, forward: npt.ArrayLike, up: npt.ArrayLike = (0.0, 0.0, 1.0)) -> HumanFrame:
        r"""The frame of a person looking along ``forward``: :math:`\hat l = \hat u \times \hat f`.

        Args:
            forward: Direction the person faces, world frame [-].
            up: The person's up, world frame [-] (orthogonal to ``forward``).

        Returns:
            The frame.
        """
        f = np.asarray(_unit3("forward", forward))
        u = np.asarray(_unit3("up", up))
        if abs(float(np.dot(f, u))) > 1e-3:
            raise ConfigError("HumanFrame.facing: forward and up must be orthogonal")
        return cls(left=tuple(np.cross(u, f)), up=tuple(u))

    @property
    def forward(self) -> FloatArray:
        r"""The direction the person faces, :math:`\hat l \times \hat u` [-]."""
        return np.cross(np.asarray(self.left), np.asarray(self.up))

    def to_world(self, turn: npt.ArrayLike) -> FloatArray:
        r"""World direction of a turn given in the person's frame.

        .. math::

            d = h\,\hat l + v\,\hat u

        Args:
            turn: ``(h, v)`` components [any unit], shape (..., 2).

        Returns:
            ``d`` in the same unit, shape (..., 3); a unit ``turn`` gives a unit ``d``.
        """
        t = np.asarray(turn, dtype=float)
        return np.asarray(t[..., 0:1] * np.asarray(self.left) + t[..., 1:2] * np.asarray(self.up))


DEFAULT_HUMAN_FRAME = HumanFrame()
"""Person across the table facing the robot along world -x: left = -y, up = +z."""
