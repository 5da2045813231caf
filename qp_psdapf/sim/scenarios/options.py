"""The command-line choices that shape a scenario, and the hand speeds they allow."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from ...core.exceptions import ConfigError
from ..strike import STRIKE_AIMS, STRIKE_DIRECTIONS

#: Peak speed of the scripted reaches unless ``--hand-speed`` says otherwise [m/s].
DEFAULT_HAND_SPEED = 0.6
#: Peak speed of a strike unless ``--hand-speed`` says otherwise [m/s].
DEFAULT_STRIKE_SPEED = 1.0
#: The fastest hand a scenario accepts [m/s]: beyond the ISO 13855 approach speed
#: (2.0 m/s), with room for the fastest recorded human reaches.
MAX_HAND_SPEED = 5.0


@dataclass(frozen=True)
class ScenarioOptions:
    """Command-line choices that shape a scenario.

    Attributes:
        face_csv: An OpenFace CSV to replay as the face (``replay``; any scenario).
        follow: Follow ``face_csv`` while OpenFace writes it (``--follow``: a live
            face, :class:`~qp_psdapf.sim.face.FollowedFace`; the file need not exist yet).
        follow_pid: The process writing ``face_csv`` (OpenFace's ``FeatureExtraction``),
            whose exit ends the recording (unset, every silence of ``follow_stall`` is
            a stall, a lost face).
        follow_stall: Silence after which a followed writer that has not finished
            counts as stalled and the face as lost [s] (> 0).
        hand_data: A real hand trajectory to replay as the hand (``replay``).
        hand_data_index: Which trajectory in a file that holds several.
        hand_speed: Peak speed of the scripted reaches [m/s] (> 0, at most
            :data:`MAX_HAND_SPEED`).
        duration: Episode length [s] (> 0), overriding the scenario's.
        direction: Where a ``strike`` comes from (:data:`~qp_psdapf.sim.strike.STRIKE_DIRECTIONS`).
        aim: What a ``strike`` goes through: ``"gripper"`` or ``"path"``.
        strike_start: When a ``strike`` starts [s] (default: the scenario's timing).
        second_hand: A second hand that strikes at the same time, at the gripper, from
            this direction (``strike``; ``None``: one hand).
        strike_tilt: The largest tilt of a perturbed strike's direction [deg], in
            [0, 90] (``strike``, seeds other than 0; ``None``: 10°,
            :data:`~qp_psdapf.sim.strike.JITTER_ANGLE`). 30° and more reach between the
            fixed directions.
    """

    face_csv: Path | None = None
    follow: bool = False
    follow_pid: int | None = None
    follow_stall: float = 1.0
    hand_data: Path | None = None
    hand_data_index: int = 0
    hand_speed: float | None = None
    duration: float | None = None
    direction: str = "person"
    aim: str = "gripper"
    strike_start: float | None = None
    second_hand: str | None = None
    strike_tilt: float | None = None

    def __post_init__(self) -> None:
        if self.hand_speed is not None and not (
            math.isfinite(self.hand_speed) and self.hand_speed > 0
        ):
            raise ConfigError(f"--hand-speed must be > 0 m/s, got {self.hand_speed!r}")
        if self.hand_speed is not None and self.hand_speed > MAX_HAND_SPEED:
            raise ConfigError(
                f"--hand-speed {self.hand_speed!r} m/s is beyond what a human hand does "
                f"(at most {MAX_HAND_SPEED} m/s)"
            )
        self._check_strike()
        if self.duration is not None and not (math.isfinite(self.duration) and self.duration > 0):
            raise ConfigError(f"--duration must be > 0 s, got {self.duration!r}")
        if self.follow_pid is not None and not self.follow_pid > 0:
            raise ConfigError(f"--follow-pid must be a process id (> 0), got {self.follow_pid!r}")
        if not (math.isfinite(self.follow_stall) and self.follow_stall > 0.0):
            raise ConfigError(f"--follow-stall must be > 0 s, got {self.follow_stall!r}")
        if self.follow and self.face_csv is None:
            raise ConfigError("--follow follows the OpenFace CSV of --face-csv: give one")
        for name in ("hand_data",) if self.follow else ("face_csv", "hand_data"):
            path = getattr(self, name)
            if path is not None and not Path(path).exists():
                raise ConfigError(f"--{name.replace('_', '-')} {path}: no such file")

    def _check_strike(self) -> None:
        """The ``strike`` fields: direction, second hand, aim, start and tilt."""
        if self.direction not in STRIKE_DIRECTIONS:
            raise ConfigError(
                f"--direction must be one of {', '.join(STRIKE_DIRECTIONS)}, got {self.direction!r}"
            )
        if self.second_hand is not None and self.second_hand not in STRIKE_DIRECTIONS:
            raise ConfigError(
                f"--second-hand must be one of {', '.join(STRIKE_DIRECTIONS)}, "
                f"got {self.second_hand!r}"
            )
        if self.aim not in STRIKE_AIMS:
            raise ConfigError(f"--aim must be one of {', '.join(STRIKE_AIMS)}, got {self.aim!r}")
        if self.strike_start is not None and not (
            math.isfinite(self.strike_start) and self.strike_start >= 0
        ):
            raise ConfigError(f"strike_start must be >= 0 s, got {self.strike_start!r}")
        if self.strike_tilt is not None and not (
            math.isfinite(self.strike_tilt) and 0.0 <= self.strike_tilt <= 90.0
        ):
            raise ConfigError(f"strike_tilt must be in [0, 90] degrees, got {self.strike_tilt!r}")

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form."""
        return {
            "face_csv": None if self.face_csv is None else str(self.face_csv),
            "follow": self.follow,
            "follow_pid": self.follow_pid,
            "follow_stall": self.follow_stall,
            "hand_data": None if self.hand_data is None else str(self.hand_data),
            "hand_data_index": self.hand_data_index,
            "hand_speed": self.hand_speed,
            "duration": self.duration,
            "direction": self.direction,
            "aim": self.aim,
            "strike_start": self.strike_start,
            "second_hand": self.second_hand,
            "strike_tilt": self.strike_tilt,
        }


__all__ = [
    "DEFAULT_HAND_SPEED",
    "DEFAULT_STRIKE_SPEED",
    "MAX_HAND_SPEED",
    "ScenarioOptions",
]
