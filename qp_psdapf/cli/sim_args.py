"""Command-line arguments shared by ``compare`` and ``montecarlo``: faults and the controller."""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

from ..core.exceptions import ConfigError
from ..qp import ControllerConfig
from ..sim.config import SimConfig


def add_perception_arguments(parser: argparse.ArgumentParser) -> None:
    """``--dropout``, ``--latency``, ``--noise``, ``--outliers`` and ``--no-oracle``."""
    defaults = SimConfig()
    group = parser.add_argument_group("perception faults (the robot's hand tracker)")
    group.add_argument(
        "--dropout",
        type=float,
        default=None,
        metavar="S",
        help="the tracker loses the person for S seconds, from 0.2 s after the scenario's hazard "
        "(a strike's onset; else t = 0) (default: no dropout)",
    )
    group.add_argument(
        "--dropout-start",
        type=float,
        default=None,
        metavar="S",
        help="start the dropout at this time instead [s]",
    )
    group.add_argument(
        "--latency",
        type=float,
        default=None,
        metavar="S",
        help=f"perception latency, capture to delivery [s] (default {defaults.latency})",
    )
    group.add_argument(
        "--noise",
        type=float,
        default=None,
        metavar="M",
        help=f"position noise per axis, standard deviation [m] (default {defaults.position_noise})",
    )
    group.add_argument(
        "--outliers",
        type=float,
        default=None,
        metavar="RATE",
        help="fraction of camera frames whose hand is a phantom, in [0, 1] (default 0)",
    )
    parser.add_argument(
        "--no-oracle",
        action="store_true",
        help="do not run the evasion oracle on episodes below d_min (avoidable = unknown)",
    )


def sim_config(args: argparse.Namespace) -> SimConfig:
    """The :class:`SimConfig` the fault arguments ask for (checked: ConfigError when bad)."""
    changes: dict[str, float] = {}
    for flag, field in (
        ("dropout", "dropout"),
        ("dropout_start", "dropout_start"),
        ("latency", "latency"),
        ("noise", "position_noise"),
        ("outliers", "outlier_rate"),
    ):
        value = getattr(args, flag, None)
        if value is not None:
            changes[field] = float(value)
    return dataclasses.replace(SimConfig(), **changes)  # type: ignore[arg-type]


def add_controller_arguments(parser: argparse.ArgumentParser) -> None:
    """``--psych``: how the psychological limits depend on where the person is."""
    parser.add_argument(
        "--psych",
        choices=("distance", "paper"),
        default="distance",
        help="distance: the slow-down for an abnormal or inattentive face applies in full "
        "within 0.5 m of the person and fades to none at 1 m (default); paper: in full "
        "wherever the arm is, the paper's rule",
    )


def controller_config(args: argparse.Namespace) -> ControllerConfig:
    """The :class:`ControllerConfig` the arguments ask for."""
    return ControllerConfig(psych=getattr(args, "psych", "distance"))


#: The fastest hand a scenario may be given [m/s] (a strike's limit; ISO 13855 uses 2).
MAX_HAND_SPEED = 5.0


def seed(text: str) -> int:
    """A random seed: an integer >= 0 (numpy's seeds are)."""
    return _integer(text, 0, " (a numpy seed)")


def jobs(text: str) -> int:
    """A number of worker processes: an integer >= 1."""
    return _integer(text, 1, "")


def _integer(text: str, low: int, why: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"must be >= {low}{why}, got {value}")
    return value


def hand_speed(text: str) -> float:
    """A peak hand speed [m/s]: finite, > 0 and at most :data:`MAX_HAND_SPEED`."""
    value = _number(text)
    if not 0.0 < value <= MAX_HAND_SPEED:
        raise argparse.ArgumentTypeError(
            f"must be in (0, {MAX_HAND_SPEED:g}] m/s (a hand, not a projectile), got {text}"
        )
    return value


def duration(text: str) -> float:
    """An episode length [s]: a finite number > 0."""
    value = _number(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds > 0, got {text}")
    return value


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    return value


def output_folder(path: Path) -> Path:
    """``--out``, created (with its parents) and checked writable.

    Raises:
        ConfigError: It names a file, or it cannot be created or written (the reason).
    """
    if path.exists() and not path.is_dir():
        raise ConfigError(f"--out {path}: is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".qp_psdapf_write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as error:
        raise ConfigError(f"--out {path}: cannot write there ({error.strerror or error})") from None
    return path


def remove_if_empty(path: Path, existed: bool) -> None:
    """After a failed run: the output folder it created, if nothing is in it."""
    if existed or not path.is_dir():
        return
    for folder in sorted([path, *path.rglob("*")], key=lambda p: len(p.parts), reverse=True):
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
