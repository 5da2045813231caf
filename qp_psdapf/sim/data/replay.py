"""A recorded hand replayed as a simulated person: :class:`ReplayedPerson`."""

from __future__ import annotations

import bisect
import math

import numpy as np

from ...core.exceptions import ConfigError
from ...core.rotations import head_turn, x_axis_turn
from ...core.vectors import Vec3Like, vec3
from ...human.state import Expression
from ..face import FaceTruth
from ..person import DEFAULT_ELBOW_OFFSET, DEFAULT_HEAD, FACING_QUAT, Person, PersonSample
from .track import HandTrajectory


class ReplayedPerson(Person):
    r"""A recorded hand, played on the simulation clock, as a :class:`Person`.

    The hand (and elbow, when recorded) is linearly interpolated in time; before
    the first sample the first is held, after the last the last (velocity 0
    outside). Without a recorded elbow it is ``hand + elbow_offset``. The head
    sits at ``head``; without a face truth it faces the robot, the expression is
    neutral and the person attentive. With ``truth``
    (:func:`~qp_psdapf.sim.face.face_truth` of a replayed face) expression,
    attention, turning angle and the raw gaze and head angles come from it, and
    the head turns by the recorded head rotation
    (:math:`h = -\text{pose\_Ry}`, :math:`v = -\text{pose\_Rx}`).

    Args:
        trajectory: The hand path, already in the table frame
            (:func:`~qp_psdapf.sim.data.table_frame.to_table_frame`).
        truth: The replayed face's truth, or ``None``.
        offset: Sim time at which the trajectory's first sample plays [s].
        elbow_offset: Elbow minus hand when the data has no elbow [m].
        head: Head centre [m].
        duration: Length of the behaviour [s] (default: ``offset`` + the
            trajectory's duration).
    """

    def __init__(
        self,
        trajectory: HandTrajectory,
        *,
        truth: FaceTruth | None = None,
        offset: float = 0.0,
        elbow_offset: Vec3Like = DEFAULT_ELBOW_OFFSET,
        head: Vec3Like = DEFAULT_HEAD,
        duration: float | None = None,
    ) -> None:
        if not math.isfinite(offset):
            raise ConfigError(f"ReplayedPerson: offset must be finite, got {offset!r}")
        self.trajectory = trajectory
        self.truth = truth
        self.offset = float(offset)
        self.elbow_offset = vec3("ReplayedPerson: elbow_offset", elbow_offset)
        self.head = vec3("ReplayedPerson: head", head)
        self.duration: float = (
            float(duration) if duration is not None else self.offset + trajectory.duration
        )
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ConfigError(f"ReplayedPerson: duration must be > 0 s, got {self.duration!r}")
        self._t = trajectory.t.tolist()
        self._t0 = self._t[0]
        self._p = [tuple(row) for row in trajectory.hand.tolist()]
        self._e = (
            None if trajectory.elbow is None else [tuple(r) for r in trajectory.elbow.tolist()]
        )
        self._head = np.array(self.head)
        self._head.flags.writeable = False
        self._facing = np.array(FACING_QUAT)
        self._facing.flags.writeable = False

    def _interp(
        self, points: list[tuple[float, ...]], tt: float
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        ts = self._t
        k = bisect.bisect_right(ts, tt) - 1
        if k < 0:
            x, y, z = points[0]
            return (x, y, z), (0.0, 0.0, 0.0)
        if k >= len(ts) - 1:
            x, y, z = points[-1]
            return (x, y, z), (0.0, 0.0, 0.0)
        inv = 1.0 / (ts[k + 1] - ts[k])
        f = (tt - ts[k]) * inv
        ax, ay, az = points[k]
        bx, by, bz = points[k + 1]
        dx, dy, dz = bx - ax, by - ay, bz - az
        return (ax + f * dx, ay + f * dy, az + f * dz), (dx * inv, dy * inv, dz * inv)

    def sample(self, t: float) -> PersonSample:
        """The state at sim time ``t`` [s]."""
        tt = t - self.offset + self._t0
        (x, y, z), v = self._interp(self._p, tt)
        if self._e is not None:
            (ex, ey, ez), _ = self._interp(self._e, tt)
        else:
            ox, oy, oz = self.elbow_offset
            ex, ey, ez = x + ox, y + oy, z + oz
        hand_quat = np.array(x_axis_turn(ex - x, ey - y, ez - z))
        if self.truth is None:
            head_quat = self._facing
            expression_ = Expression.NEUTRAL
            attentive = True
            turn = 0.0
            gaze = np.zeros(2)
            rot = np.zeros(3)
        else:
            s = self.truth.at(t)
            head_quat = np.array(head_turn(-s.head_rotation[1], -s.head_rotation[0]))
            expression_ = s.expression
            attentive = s.attentive
            turn = s.turn_angle
            gaze = np.array(s.gaze_angle)
            rot = np.array(s.head_rotation)
        return PersonSample(
            t,
            np.array((x, y, z)),
            np.array((ex, ey, ez)),
            self._head,
            head_quat,
            expression_,
            attentive,
            turn,
            gaze,
            rot,
            np.array(v),
            hand_quat,
        )


__all__ = ["ReplayedPerson"]
