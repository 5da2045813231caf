r"""Moving a recording into the table scene: :class:`TableTransform`, :func:`to_table_frame`.

The readers give a recording in its own z-up frame; :func:`to_table_frame` moves
it over the table of ``models/table.xml`` (world frame: x forward from the robot,
y to its left, z up; the person at x = 1.48) with a rigid :class:`TableTransform`
and a uniform time scale, by default the one :meth:`TableTransform.fit` chooses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from ...core.vectors import Vec3Like, vec3
from .track import FloatArray, HandTrajectory

TABLE_POINT: tuple[float, float, float] = (1.00, 0.10, 0.95)
"""Where :meth:`TableTransform.fit` centres the hand's bounding box [m]: over the
table's far half, in front of the person's right side (y = 0.10 like the
scene's default hand), at mid reach height."""
MIN_HAND_HEIGHT = 0.80
"""Lowest hand centre :meth:`TableTransform.fit` allows [m]: table top 0.72 + hand
radius 0.045 + 0.035 clearance."""


def _rz(yaw: float) -> FloatArray:
    """Rotation about z by ``yaw`` [rad], shape (3, 3)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _wrap(angle: float) -> float:
    """``angle`` wrapped into [-pi, pi) [rad]."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class TableTransform:
    r"""A rigid motion into the table scene, plus a uniform time scale.

    .. math::

        p' = R_z(\psi)\,p + d, \qquad t' = t_0 + (t - t_0)\,k

    (:math:`t_0` the first sample's time).

    Attributes:
        yaw: Rotation about world z, :math:`\psi` [rad].
        translation: :math:`d` [m], applied after the rotation.
        time_scale: :math:`k` [-] (> 0); 2 plays the motion twice as slowly.
    """

    yaw: float = 0.0
    translation: Vec3Like = (0.0, 0.0, 0.0)
    time_scale: float = 1.0

    def __post_init__(self) -> None:
        if not math.isfinite(self.yaw):
            raise ConfigError(f"TableTransform: yaw must be finite, got {self.yaw!r}")
        if not (math.isfinite(self.time_scale) and self.time_scale > 0.0):
            raise ConfigError(f"TableTransform: time_scale must be > 0, got {self.time_scale!r}")
        object.__setattr__(
            self, "translation", vec3("TableTransform: translation", self.translation)
        )

    @property
    def rotation(self) -> FloatArray:
        r""":math:`R_z(\psi)`, shape (3, 3)."""
        return _rz(self.yaw)

    def apply(self, points: npt.ArrayLike) -> FloatArray:
        """Transform points, shape (..., 3) [m]."""
        p = np.asarray(points, dtype=float)
        return np.asarray(p @ self.rotation.T + np.asarray(self.translation))

    @classmethod
    def fit(
        cls,
        trajectory: HandTrajectory,
        *,
        point: Vec3Like = TABLE_POINT,
        min_height: float = MIN_HAND_HEIGHT,
        time_scale: float = 1.0,
    ) -> TableTransform:
        r"""The default transform of a recording into the table scene.

        1. **Yaw**: the hand's principal horizontal axis (the eigenvector of the
           largest eigenvalue of its xy covariance) is turned onto world y, so the
           main motion runs across the person's front. Of the two yaws that do
           this (:math:`\psi` and :math:`\psi + \pi`): with an elbow, the one that
           puts the mean forearm (elbow − hand) along +x, pointing back to the
           person at x = 1.48; without one, the smaller rotation. (No horizontal
           motion at all: the axis is taken as x.)
        2. **Translation**: the centre of the rotated hand's bounding box goes to
           ``point`` (:data:`TABLE_POINT`, (1.00, 0.10, 0.95) m); then, if the
           lowest hand sample is below ``min_height`` (:data:`MIN_HAND_HEIGHT`,
           0.80 m), everything is raised until it is not.

        No scaling: a recording wider than the table's reach area stays that wide.

        Args:
            trajectory: The recording (z-up, as the readers give it).
            point: Target of the bounding-box centre [m].
            min_height: Lowest allowed hand centre [m].
            time_scale: The transform's :attr:`time_scale`.

        Returns:
            The transform.
        """
        target = np.asarray(vec3("TableTransform.fit: point", point))
        hand = trajectory.hand
        xy = hand[:, :2] - hand[:, :2].mean(axis=0)
        cov = xy.T @ xy / max(1, xy.shape[0])
        w, v = np.linalg.eigh(cov)
        axis = v[:, int(np.argmax(w))] if float(w.max()) > 1e-12 else np.array([1.0, 0.0])
        psi = _wrap(math.pi / 2.0 - math.atan2(float(axis[1]), float(axis[0])))
        options = [psi, _wrap(psi + math.pi)]
        choice = min(options, key=abs)
        if trajectory.elbow is not None:
            d = (trajectory.elbow - hand).mean(axis=0)
            if math.hypot(float(d[0]), float(d[1])) > 1e-6:
                choice = max(options, key=lambda a: float((_rz(a) @ d)[0]))
        rotated = hand @ _rz(choice).T
        lo, hi = rotated.min(axis=0), rotated.max(axis=0)
        shift = target - 0.5 * (lo + hi)
        lowest = float(lo[2] + shift[2])
        if lowest < min_height:
            shift[2] += min_height - lowest
        return cls(choice, (float(shift[0]), float(shift[1]), float(shift[2])), time_scale)


def to_table_frame(
    trajectory: HandTrajectory, transform: TableTransform | None = None
) -> HandTrajectory:
    """A recording moved into the table scene.

    Args:
        trajectory: The recording, as a reader returns it.
        transform: The transform; default :meth:`TableTransform.fit` of the
            trajectory (see there for the rule).

    Returns:
        The moved trajectory (same samples; times scaled about the first one).
    """
    tf = transform if transform is not None else TableTransform.fit(trajectory)
    t = trajectory.t
    t_new = t[0] + (t - t[0]) * tf.time_scale
    elbow = None if trajectory.elbow is None else tf.apply(trajectory.elbow)
    tx, ty, tz = tf.translation
    source = (
        f"{trajectory.source} -> table frame (yaw {math.degrees(tf.yaw):.1f} deg, "
        f"shift ({tx:.3f}, {ty:.3f}, {tz:.3f}) m, time x{tf.time_scale:g})"
    )
    return HandTrajectory(t_new, tf.apply(trajectory.hand), elbow, source, trajectory.filled)


__all__ = ["MIN_HAND_HEIGHT", "TABLE_POINT", "TableTransform", "to_table_frame"]
