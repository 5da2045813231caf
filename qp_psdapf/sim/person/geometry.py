"""Where the person of ``models/table.xml`` stands and reaches: default hand, head, forearm.

World frame of the scene: x forward from the robot, y to the robot's left, z up
[m]. The person stands at x = 1.48 facing the robot (world :math:`-x`).
"""

from __future__ import annotations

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
