"""The record of one closed-loop episode: what happened at every control tick.

One :class:`EpisodeLog` per (scenario, seed, method). Arrays are sampled at the
control rate; row ``k`` is the state at time ``t[k]``, before the command of
tick ``k`` is applied. Quantities a method does not have are NaN (the task-space
planners have no QP slack) or defaults documented per field. Saved with
:meth:`EpisodeLog.save` as a compressed ``.npz`` written atomically.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..core.atomic import atomic_open
from ..core.exceptions import DataError, InputFileError, NotSerialisableError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


#: The default of the second hand's series: none (filled with NaN to the log's length).
_ONE_HAND = np.zeros((0, 3))


@dataclass
class EpisodeLog:
    """Time series of one episode, all of length ``N`` (the number of control ticks).

    Attributes:
        t: Time [s], (N,).
        q: Joint positions, ``torso_lift_joint`` … ``arm_7_joint`` [m, rad], (N, 8).
        ee: Gripper (tool point) position [m], (N, 3).
        goal: The goal the method is steering to at each tick [m], (N, 3).
        hand: True hand centre [m], (N, 3).
        hand_measured: Hand centre as the robot perceived it (noise, latency) [m], (N, 3).
        predicted_hand: The method's predicted hand :math:`P_{pre}` [m], NaN when
            none, (N, 3).
        head: True head centre [m], (N, 3).
        separation: Minimum surface distance between any robot collision geom and
            any human geom, true positions [m], (N,).
        protective: The ISO/TS 15066 protective separation distance at this tick
            for the true hand speed and the gripper speed [m], (N,).
        face_valid: Whether the face frame the robot used was valid, (N,).
        expression: Expression the method used (``Expression`` codes), -1 when the
            method does not read faces, (N,).
        true_expression: The person's scripted (true) expression, (N,).
        true_attentive: Whether the person is, in truth, facing the robot
            (head/gaze turn below the attention threshold), (N,).
        e_x: The paper's :math:`E_x` the method used (0 for methods without faces), (N,).
        attention: The paper's :math:`H` the method used, (N,).
        turn_angle: Signed horizontal head/gaze turning angle [rad], (N,).
        speed: The P-SDAPF speed :math:`V` (the method's speed setpoint) [m/s], (N,).
        velocity_scale: Scale of the joint velocity limits [-] (1 for methods without), (N,).
        step_size: The method's step size :math:`S` [m], (N,).
        slack: Largest separation slack used [m] (0 for methods without), (N,).
        elastic: Whether the QP lifted its psychological limits for safety, (N,).
        active: Number of active constraints, (N,).
        fallback: Whether the method's command was a fallback (not its solution), (N,).
        tick_us: Wall time of the method's whole control tick [µs], (N,).
        qvel: Joint velocities [m/s, rad/s], (N, 8).
        reference: The position servos' reference at the start of the tick (the
            physics state's ``ctrl``) [m, rad], (N, 8).
        elbow: True elbow [m], (N, 3): the forearm runs from ``hand`` to it.
        hand_measured_t: Capture time of ``hand_measured`` [s], (N,).
        hand_velocity_measured: Hand velocity as the perception delivered it [m/s], (N, 3).
        closing_speed: The robot's speed towards the person at the closest pair,
            along its unit normal (positive = closing) [m/s], (N,).
        second_hand: A second hand's true centre [m], NaN with one hand, (N, 3)
            (default: one hand).
        second_hand_measured: The second hand as the robot perceived it (the same
            capture times as ``hand_measured``) [m], NaN with one hand, (N, 3).
        meta: Scenario, seed, method, ``dt``, ``d_min`` and anything else worth
            keeping (JSON-serialisable).
    """

    t: FloatArray
    q: FloatArray
    ee: FloatArray
    goal: FloatArray
    hand: FloatArray
    hand_measured: FloatArray
    predicted_hand: FloatArray
    head: FloatArray
    separation: FloatArray
    protective: FloatArray
    face_valid: BoolArray
    expression: IntArray
    true_expression: IntArray
    true_attentive: BoolArray
    e_x: IntArray
    attention: IntArray
    turn_angle: FloatArray
    speed: FloatArray
    velocity_scale: FloatArray
    step_size: FloatArray
    slack: FloatArray
    elastic: BoolArray
    active: IntArray
    fallback: BoolArray
    tick_us: FloatArray
    qvel: FloatArray
    reference: FloatArray
    elbow: FloatArray
    hand_measured_t: FloatArray
    hand_velocity_measured: FloatArray
    closing_speed: FloatArray
    second_hand: FloatArray = field(default_factory=lambda: _ONE_HAND)
    second_hand_measured: FloatArray = field(default_factory=lambda: _ONE_HAND)
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.t)
        if self.second_hand is _ONE_HAND:
            self.second_hand = np.full((n, 3), np.nan)
        if self.second_hand_measured is _ONE_HAND:
            self.second_hand_measured = np.full((n, 3), np.nan)

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return float(self.meta.get("dt", np.median(np.diff(self.t)) if len(self.t) > 1 else 0.01))

    def __len__(self) -> int:
        return len(self.t)

    @classmethod
    def array_fields(cls) -> tuple[str, ...]:
        """Names of the time-series fields, in declaration order."""
        return tuple(f.name for f in fields(cls) if f.name != "meta")

    def validate(self) -> None:
        """Check every series has ``N`` rows and the documented width.

        Raises:
            DataError: A series has the wrong number of rows or the wrong width (a
                ValueError).
        """
        n = len(self.t)
        widths = {
            "q": 8,
            "qvel": 8,
            "reference": 8,
            "elbow": 3,
            "hand_velocity_measured": 3,
            "ee": 3,
            "goal": 3,
            "hand": 3,
            "hand_measured": 3,
            "predicted_hand": 3,
            "head": 3,
            "second_hand": 3,
            "second_hand_measured": 3,
        }
        for name in self.array_fields():
            value = np.asarray(getattr(self, name))
            if value.shape[0] != n:
                raise DataError(f"EpisodeLog.{name} has {value.shape[0]} rows, t has {n}")
            if name in widths and value.shape[1:] != (widths[name],):
                raise DataError(f"EpisodeLog.{name} must be (N, {widths[name]}), got {value.shape}")

    def save(self, path: str | Path) -> Path:
        """Write the log as a compressed ``.npz``, atomically (temporary file, then rename)."""
        self.validate()
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {name: np.asarray(getattr(self, name)) for name in self.array_fields()}
        arrays["meta_json"] = np.array(json.dumps(self.meta, default=_jsonable))
        with atomic_open(path, "wb") as handle:
            np.savez_compressed(handle, **arrays)  # type: ignore[arg-type]
        return path

    @classmethod
    def load(cls, path: str | Path) -> EpisodeLog:
        """Read a log written by :meth:`save`.

        Raises:
            InputFileError: The file is missing, not an ``.npz`` log, or lacks a field.
        """
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as archive:
                required = [n for n in cls.array_fields() if n not in _ADDED_FIELDS]
                missing = [n for n in (*required, "meta_json") if n not in archive.files]
                if missing:
                    raise InputFileError(path, f"not an episode log: missing {', '.join(missing)}")
                n = len(archive["t"])
                values = {
                    name: archive[name]
                    if name in archive.files
                    else np.full((n, *_ADDED_FIELDS[name]), np.nan)
                    for name in cls.array_fields()
                }
                meta = json.loads(str(archive["meta_json"]))
        except (OSError, ValueError) as error:
            raise InputFileError(path, f"cannot read episode log: {error}") from error
        return cls(**values, meta=meta)


#: Fields added after the first logs were written, with their widths: an older log
#: reads with them filled with NaN.
_ADDED_FIELDS: dict[str, tuple[int, ...]] = {
    "qvel": (8,),
    "reference": (8,),
    "elbow": (3,),
    "hand_measured_t": (),
    "hand_velocity_measured": (3,),
    "closing_speed": (),
    "second_hand": (3,),
    "second_hand_measured": (3,),
}


def _jsonable(value: Any) -> Any:
    """The ``json.dumps`` default hook of ``meta``: numpy scalars and arrays as Python values.

    Raises:
        NotSerialisableError: Any other value (a TypeError, as ``json`` expects).
    """
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise NotSerialisableError(f"{type(value).__name__} is not JSON serialisable")
