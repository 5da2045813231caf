"""What every compared method is: its names, its interface and one tick's output."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ...human import FaceState
from ...qp import METHODS as QP_METHODS
from ...qp import Observation, ProtectiveSeparation

FloatArray = npt.NDArray[np.float64]

PLANNER_METHODS = ("apf", "sdapf", "psdapf")
MINK_METHODS = ("mink_ca", "mink_ca_margin")
METHOD_NAMES: tuple[str, ...] = ("apf", "sdapf", "psdapf", *QP_METHODS, *MINK_METHODS)

#: Methods that read the person's face (the others are told nothing of it).
FACE_METHODS = frozenset({"psdapf", "qp_psdapf", "qp_no_prediction"})


class MethodOutput(NamedTuple):
    """One tick of a method, in the terms the episode log records.

    Attributes:
        q_target: Joint position targets [m, rad], shape (8,).
        predicted_hand: The predicted hand :math:`P_{pre}` [m], or ``None``.
        speed: The method's speed setpoint [m/s] (the QP: the bound its gripper keeps,
            from V, S and the distance to the person).
        velocity_scale: Scale of the joint velocity limits [-].
        step_size: The method's step size [m] (NaN when it has none).
        slack: Largest separation slack [m] (0 when it has none).
        elastic: Whether the psychological limits were lifted for safety.
        active: Number of active constraints.
        fallback: Whether the command is a fallback (not the method's solution).
        face: The face state the method used, or ``None`` for methods without faces.
        tick_us: Wall time of the method's whole tick [µs].
    """

    q_target: FloatArray
    predicted_hand: FloatArray | None
    speed: float
    velocity_scale: float
    step_size: float
    slack: float
    elastic: bool
    active: int
    fallback: bool
    face: FaceState | None
    tick_us: float


class Method(ABC):
    """A controller under comparison.

    Attributes:
        name: The method's name in logs and tables.
        separation: The run's ISO/TS 15066 parameters: the one source of ``d_min``
            for the method, the episode's log (its metadata), the metrics and the
            figures.
    """

    name: str
    separation: ProtectiveSeparation = ProtectiveSeparation()

    @abstractmethod
    def reset(self, q0: FloatArray) -> None:
        """Start an episode from joint positions ``q0``."""

    @abstractmethod
    def step(self, observation: Observation) -> MethodOutput:
        """One control tick."""


__all__ = [
    "FACE_METHODS",
    "METHOD_NAMES",
    "MINK_METHODS",
    "PLANNER_METHODS",
    "QP_METHODS",
    "Method",
    "MethodOutput",
]
