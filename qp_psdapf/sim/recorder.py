"""The episode's per-tick recording: preallocated arrays filled a tick at a time.

Row ``k`` is the state at the start of tick ``k``, before its command is applied;
:meth:`EpisodeRecorder.finish` turns the rows recorded into an
:class:`~qp_psdapf.sim.log.EpisodeLog`.
"""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

from ..safety.meter import ClosestPair
from .log import EpisodeLog
from .methods import MethodOutput
from .perception import Measurement
from .person import PersonSample

FloatArray = npt.NDArray[np.float64]


#: The vector columns, in their order in a row: name and width.
_VECTORS = (
    ("q", 8),
    ("qvel", 8),
    ("reference", 8),
    ("ee", 3),
    ("goal", 3),
    ("hand", 3),
    ("elbow", 3),
    ("hand_measured", 3),
    ("hand_velocity_measured", 3),
    ("predicted_hand", 3),
    ("head", 3),
    ("second_hand", 3),
    ("second_hand_measured", 3),
)
#: The scalar columns, in their order in a row: name and the log's dtype.
_SCALARS = (
    ("t", np.float64),
    ("hand_measured_t", np.float64),
    ("separation", np.float64),
    ("closing_speed", np.float64),
    ("protective", np.float64),
    ("face_valid", np.bool_),
    ("expression", np.int64),
    ("true_expression", np.int64),
    ("true_attentive", np.bool_),
    ("e_x", np.int64),
    ("attention", np.int64),
    ("turn_angle", np.float64),
    ("speed", np.float64),
    ("velocity_scale", np.float64),
    ("step_size", np.float64),
    ("slack", np.float64),
    ("elastic", np.bool_),
    ("active", np.int64),
    ("fallback", np.bool_),
    ("tick_us", np.float64),
)
#: A vector the tick does not have (no prediction, no second hand).
_NONE = np.full(3, np.nan)
_NONE.setflags(write=False)


class EpisodeRecorder:
    """Preallocated arrays for the episode log.

    A tick is two row writes: its vectors (joints, positions, velocities) into one
    float table, its scalars into another; :meth:`finish` cuts the tables into the
    log's named arrays, each in its own dtype (the integer and boolean columns hold
    small integers, exact in floats).

    Args:
        n: Number of control ticks of the episode.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self.k = 0
        self._vectors = np.full((n, sum(w for _, w in _VECTORS)), np.nan)
        self._scalars = np.zeros((n, len(_SCALARS)))

    def record(
        self,
        t: float,
        data: mujoco.MjData,
        reference: FloatArray,
        ee: FloatArray,
        goal: FloatArray,
        truth: PersonSample,
        measurement: Measurement,
        closest: ClosestPair,
        protective: float,
        output: MethodOutput,
    ) -> None:
        """Record one tick.

        Args:
            t: Time [s].
            data: The physics state at the start of the tick (joints, gripper).
            reference: The position servos' reference [m, rad], (8,).
            ee: The gripper's position [m], (3,).
            goal: The goal the method steers to [m], (3,).
            truth: The person's true state.
            measurement: What the perception delivered: capture time [s], positions
                [m] and velocities [m/s] by part.
            closest: The true closest robot–human pair (distance [m], closing speed
                [m/s]).
            protective: The protective separation distance [m].
            output: The method's tick.
        """
        t_capture, measured, velocity = measurement
        k = self.k
        predicted = output.predicted_hand
        np.concatenate(
            (
                data.qpos[:8], data.qvel[:8], reference, ee, goal, truth.hand, truth.elbow,
                measured["hand"], velocity["hand"],
                _NONE if predicted is None else predicted, truth.head,
                _NONE if truth.second_hand is None else truth.second_hand,
                measured.get("hand2", _NONE),
            ),
            out=self._vectors[k],
        )  # fmt: skip
        face = output.face
        if face is None:
            valid, expression, e_x, attention = False, -1, 0, 0
        else:
            valid, expression, e_x, attention = (
                face.valid,
                int(face.expression),
                face.e_x,
                face.attention,
            )
        self._scalars[k] = (
            t, t_capture, closest.distance, closest.closing_speed, protective,
            valid, expression, int(truth.expression), bool(truth.attentive), e_x, attention,
            float(truth.turn_angle), output.speed, output.velocity_scale, output.step_size,
            output.slack, output.elastic, output.active, output.fallback, output.tick_us,
        )  # fmt: skip
        self.k = k + 1

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        """The ticks recorded so far, as the log's named arrays (copies)."""
        k = self.k
        arrays: dict[str, np.ndarray] = {}
        column = 0
        for name, width in _VECTORS:
            block = self._vectors[:k, column : column + width]
            arrays[name] = block.copy() if width > 1 else block[:, 0].copy()
            column += width
        for i, (name, dtype) in enumerate(_SCALARS):
            arrays[name] = self._scalars[:k, i].astype(dtype)
        return arrays

    def finish(self, meta: dict[str, object]) -> EpisodeLog:
        """The log of the ticks recorded, checked.

        Args:
            meta: The log's metadata.

        Returns:
            The episode log.
        """
        log = EpisodeLog(**self.arrays, meta=meta)
        log.validate()
        return log


__all__ = ["EpisodeRecorder"]
