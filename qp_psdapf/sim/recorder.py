"""The episode's per-tick recording: preallocated arrays filled a tick at a time.

Row ``k`` is the state at the start of tick ``k``, before its command is applied;
:meth:`EpisodeRecorder.finish` turns the rows recorded into an
:class:`~qp_psdapf.sim.log.EpisodeLog`.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt

from ..safety.meter import ClosestPair
from .log import EpisodeLog
from .methods import MethodOutput
from .perception import Measurement
from .person import PersonSample

FloatArray = npt.NDArray[np.float64]


class EpisodeRecorder:
    """Preallocated arrays for the episode log.

    Args:
        n: Number of control ticks of the episode.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self.k = 0
        z3 = lambda: np.full((n, 3), np.nan)  # noqa: E731
        self.arrays: dict[str, np.ndarray] = {
            "t": np.zeros(n),
            "q": np.zeros((n, 8)),
            "qvel": np.zeros((n, 8)),
            "reference": np.zeros((n, 8)),
            "ee": z3(),
            "goal": z3(),
            "hand": z3(),
            "elbow": z3(),
            "hand_measured": z3(),
            "hand_measured_t": np.zeros(n),
            "hand_velocity_measured": z3(),
            "predicted_hand": z3(),
            "head": z3(),
            "separation": np.zeros(n),
            "closing_speed": np.zeros(n),
            "protective": np.zeros(n),
            "face_valid": np.zeros(n, dtype=bool),
            "expression": np.full(n, -1, dtype=np.int64),
            "true_expression": np.zeros(n, dtype=np.int64),
            "true_attentive": np.zeros(n, dtype=bool),
            "e_x": np.zeros(n, dtype=np.int64),
            "attention": np.zeros(n, dtype=np.int64),
            "turn_angle": np.zeros(n),
            "speed": np.zeros(n),
            "velocity_scale": np.zeros(n),
            "step_size": np.zeros(n),
            "slack": np.zeros(n),
            "elastic": np.zeros(n, dtype=bool),
            "active": np.zeros(n, dtype=np.int64),
            "fallback": np.zeros(n, dtype=bool),
            "tick_us": np.zeros(n),
        }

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
        row: dict[str, Any] = {
            "t": t,
            "q": data.qpos[:8],
            "qvel": data.qvel[:8],
            "reference": reference,
            "ee": ee,
            "goal": goal,
            "hand": truth.hand,
            "elbow": truth.elbow,
            "hand_measured": measured["hand"],
            "hand_measured_t": t_capture,
            "hand_velocity_measured": velocity["hand"],
            "head": truth.head,
            "separation": closest.distance,
            "closing_speed": closest.closing_speed,
            "protective": protective,
            "true_expression": int(truth.expression),
            "true_attentive": bool(truth.attentive),
            "turn_angle": float(truth.turn_angle),
            "speed": output.speed,
            "velocity_scale": output.velocity_scale,
            "step_size": output.step_size,
            "slack": output.slack,
            "elastic": output.elastic,
            "active": output.active,
            "fallback": output.fallback,
            "tick_us": output.tick_us,
        }
        if output.predicted_hand is not None:
            row["predicted_hand"] = output.predicted_hand
        face = output.face
        if face is not None:
            row["face_valid"] = face.valid
            row["expression"] = int(face.expression)
            row["e_x"] = face.e_x
            row["attention"] = face.attention
        k = self.k
        for name, value in row.items():
            self.arrays[name][k] = value
        self.k += 1

    def finish(self, meta: dict[str, object]) -> EpisodeLog:
        """The log of the ticks recorded, checked.

        Args:
            meta: The log's metadata.

        Returns:
            The episode log.
        """
        k = self.k
        values = {name: array[:k].copy() for name, array in self.arrays.items()}
        log = EpisodeLog(**values, meta=meta)
        log.validate()
        return log


__all__ = ["EpisodeRecorder"]
