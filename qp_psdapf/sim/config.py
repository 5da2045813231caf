"""How the closed loop is simulated: rates, latency, noise and perception faults.

Kept apart from the runner (and its MuJoCo imports) so the command line can read
the defaults without loading the simulator.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..core.exceptions import ConfigError


@dataclass(frozen=True)
class SimConfig:
    """How the closed loop is simulated.

    Attributes:
        control_dt: Control period [s].
        camera_rate: Rate of the hand/head tracker and of synthetic face frames [Hz].
        latency: Perception latency (capture to delivery) [s].
        position_noise: Standard deviation of measured positions, per axis [m].
        velocity_filter: Time constant of the measured-velocity low-pass filter [s].
        physics: Step MuJoCo's dynamics with position servos (``True``) or set the
            joints to the targets directly (``False``, faster, for tests).
        max_reference_lag: Largest distance the servos' reference may run ahead of
            the measured joints [rad, m].
        dropout: Length of a tracker dropout [s] (0: none): camera frames captured
            in ``[dropout_start, dropout_start + dropout)`` are never delivered, so
            the robot keeps the last measurement from before it.
        dropout_start: Start of the dropout [s]; ``None``: :data:`DROPOUT_DELAY`
            after the scenario's hazard starts (a strike's onset: the tracker is lost
            while the hand is on its way), else at 0.
        outlier_rate: Probability that a camera frame's hand measurement is a
            phantom [-]: half of the phantoms sit on the robot's gripper (the worst
            place for a false alarm), half anywhere within 0.5 m of the true hand.
    """

    control_dt: float = 0.01
    camera_rate: float = 30.0
    latency: float = 0.033
    position_noise: float = 0.003
    velocity_filter: float = 0.08
    physics: bool = True
    max_reference_lag: float = 0.1
    dropout: float = 0.0
    dropout_start: float | None = None
    outlier_rate: float = 0.0

    def __post_init__(self) -> None:
        for name in ("control_dt", "camera_rate", "velocity_filter", "max_reference_lag"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"SimConfig.{name} must be > 0, got {value!r}")
        for name, flag in (
            ("latency", "--latency"),
            ("position_noise", "--noise"),
            ("dropout", "--dropout"),
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"{flag} must be >= 0, got {value!r}")
        if self.dropout_start is not None and not (
            math.isfinite(self.dropout_start) and self.dropout_start >= 0.0
        ):
            raise ConfigError(f"dropout start must be >= 0 s, got {self.dropout_start!r}")
        if not (math.isfinite(self.outlier_rate) and 0.0 <= self.outlier_rate <= 1.0):
            raise ConfigError(f"--outliers must be in [0, 1], got {self.outlier_rate!r}")

    def faults(self) -> dict[str, float | None]:
        """The perception faults and settings, for the log's metadata."""
        return {
            "camera_rate": self.camera_rate,
            "latency": self.latency,
            "noise": self.position_noise,
            "dropout": self.dropout,
            "dropout_start": self.dropout_start,
            "outliers": self.outlier_rate,
        }


#: A dropout without a start of its own begins this long after the scenario's hazard [s].
DROPOUT_DELAY = 0.2

#: The perception faults a random strike episode draws from, with their ranges.
RANDOM_FAULTS: dict[str, tuple[float, float]] = {
    "dropout": (0.2, 0.6),
    "latency": (0.066, 0.15),
    "noise": (0.005, 0.015),
    "outliers": (0.02, 0.1),
}


def random_faults(seed: int, base: SimConfig) -> SimConfig:
    """``base`` with one perception fault drawn from ``seed`` (or none, one time in five).

    The fault is uniform over none and :data:`RANDOM_FAULTS`, its size uniform in
    its range: a dropout [s] starting at the hazard, a latency [s], a noise [m] or
    an outlier rate [-]. Faults already set in ``base`` are kept.
    """
    rng = np.random.default_rng([seed, 6])
    kinds = (None, *RANDOM_FAULTS)
    kind = kinds[int(rng.integers(len(kinds)))]
    if kind is None:
        return base
    value = float(rng.uniform(*RANDOM_FAULTS[kind]))
    field = {
        "dropout": "dropout",
        "latency": "latency",
        "noise": "position_noise",
        "outliers": "outlier_rate",
    }[kind]
    defaults = SimConfig()
    if getattr(base, field) != getattr(defaults, field):
        return base
    return dataclasses.replace(base, **{field: value})  # type: ignore[arg-type]


__all__ = ["DROPOUT_DELAY", "RANDOM_FAULTS", "SimConfig", "random_faults"]
