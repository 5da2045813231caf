"""Command-line arguments shared by ``compare`` and ``montecarlo``: faults, controller, --config.

What a run is given comes from three places, each overriding the one before: the
defaults, the ``--config`` TOML file (:mod:`qp_psdapf.cli.config_file`), and the flags
given on the command line. The flags that a file may also set therefore default to
``None`` ("not given"): :func:`apply_config_file`, :func:`sim_config`,
:func:`controller_config` and :func:`scenario_options` fill in the file's values, or
the defaults, where a flag is ``None``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path

from ..core.exceptions import ConfigError
from ..qp import ControllerConfig
from ..sim.config import SimConfig
from ..sim.scenarios import ScenarioOptions
from .config_file import RunFile, load_run_file


def add_config_argument(parser: argparse.ArgumentParser) -> None:
    """``--config FILE``: the run's TOML file (``qp-psdapf config`` prints a ready one)."""
    parser.add_argument(
        "--config",
        type=Path,
        default=None,
        metavar="FILE",
        help="read the run's configuration from this TOML file (qp-psdapf config prints one "
        "with every default); flags given on the command line win over it; the file is "
        "copied into the output folder as config.toml",
    )


def run_file(args: argparse.Namespace) -> RunFile:
    """The ``--config`` file's configuration (read once), or the defaults without one.

    Raises:
        InputFileError: The file cannot be read.
        ConfigError: It is not valid TOML, or a key is unknown or its value refused.
    """
    loaded = getattr(args, "run_file", None)
    if isinstance(loaded, RunFile):
        return loaded
    path = getattr(args, "config", None)
    loaded = RunFile() if path is None else load_run_file(path)
    args.run_file = loaded
    return loaded


def apply_config_file(
    args: argparse.Namespace, scenarios: Sequence[str], default_scenario: str | None = None
) -> RunFile:
    """Fill the run's own arguments the command line left unset from ``--config``.

    ``args.scenario``, ``args.seed``, ``args.methods`` (a comma-separated string, as
    ``--methods``) and ``args.no_oracle`` are set from the file where the flag was
    not given; :func:`sim_config`, :func:`controller_config` and
    :func:`scenario_options` read the rest.

    Args:
        args: The parsed arguments (``scenario``, ``seed`` and ``methods`` ``None``
            when not given).
        scenarios: The scenarios the command runs.
        default_scenario: The scenario when neither the flag nor the file names one
            (``None``: one must be named).

    Returns:
        The file's configuration (the defaults without ``--config``).

    Raises:
        ConfigError: No scenario, or the file's is not one of ``scenarios``; or the
            file is unusable (:func:`run_file`).
    """
    loaded = run_file(args)
    if args.scenario is None:
        name = loaded.scenario or default_scenario
        if name is None:
            raise ConfigError(
                f"{args.command} needs a scenario: --scenario NAME, or name in the [scenario] "
                "table of the --config file"
            )
        if name not in scenarios:
            raise ConfigError(
                f"{loaded.path}: [scenario] name: must be one of {', '.join(scenarios)} for "
                f"{args.command}, got {name!r}"
            )
        args.scenario = name
    if args.seed is None:
        args.seed = loaded.seed
    if args.methods is None and loaded.methods is not None:
        args.methods = ",".join(loaded.methods)
    if not loaded.oracle:
        args.no_oracle = True
    return loaded


def scenario_options(args: argparse.Namespace) -> ScenarioOptions:
    """The :class:`ScenarioOptions`: the ``--config`` file's, the flags given over them.

    Raises:
        ConfigError: A value is refused (a missing replay file, a bad direction, ...).
    """
    changes = {
        name: getattr(args, name)
        for name in (
            "face_csv",
            "hand_data",
            "hand_speed",
            "duration",
            "direction",
            "aim",
            "second_hand",
            "follow_pid",
            "follow_stall",
        )
        if getattr(args, name, None) is not None
    }
    if getattr(args, "follow", False):  # --follow (store_true: only True is given)
        changes["follow"] = True
    return dataclasses.replace(run_file(args).options, **changes)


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
    """The :class:`SimConfig`: the ``--config`` file's, the fault flags given over it.

    Raises:
        ConfigError: A value is out of range.
    """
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
    return dataclasses.replace(run_file(args).sim, **changes)  # type: ignore[arg-type]


def add_controller_arguments(parser: argparse.ArgumentParser) -> None:
    """``--psych``: how the psychological limits depend on where the person is."""
    defaults = ControllerConfig()
    parser.add_argument(
        "--psych",
        choices=("distance", "paper"),
        default=None,
        help=f"distance: the slow-down for an abnormal or inattentive face applies in full "
        f"within {defaults.comfort_near:g} m of the person and fades to none at "
        f"{defaults.comfort_far:g} m (default); paper: in full wherever the arm is, the "
        "paper's rule",
    )


def controller_config(args: argparse.Namespace) -> ControllerConfig:
    """The :class:`ControllerConfig`: the ``--config`` file's, ``--psych`` over it if given."""
    config = run_file(args).controller
    psych = getattr(args, "psych", None)
    return config if psych is None else dataclasses.replace(config, psych=psych)


#: The fastest hand a scenario may be given [m/s] (a strike's limit; ISO 13855 uses 2).
MAX_HAND_SPEED = 5.0


def seed(text: str) -> int:
    """A random seed: an integer >= 0 (numpy's seeds are)."""
    return _integer(text, 0, " (a numpy seed)")


def jobs(text: str) -> int:
    """A number of worker processes: an integer >= 1."""
    return _integer(text, 1, "")


def process_id(text: str) -> int:
    """A process id: an integer >= 1."""
    return _integer(text, 1, " (a process id)")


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


def positive_number(text: str) -> float:
    """A finite number > 0 (a frame rate, a replay speed)."""
    value = _number(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def pixels(text: str) -> int:
    """An image size [px]: an integer from 16 to 4096."""
    value = _integer(text, 16, " pixels")
    if value > 4096:
        raise argparse.ArgumentTypeError(f"must be at most 4096 pixels, got {value}")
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
    problem = _unwritable(path)
    if problem is not None:
        raise ConfigError(f"--out {path}: cannot write there ({problem})")
    return path


def output_file(path: Path, flag: str) -> Path:
    """A file to be written (``--png``, ``--video``): its folder created and checked writable.

    Raises:
        ConfigError: It names a folder, or its folder cannot be created or written.
    """
    if path.is_dir():
        raise ConfigError(f"{flag} {path}: is a folder, not a file")
    problem = _unwritable(path.parent)
    if problem is not None:
        raise ConfigError(f"{flag} {path}: cannot write in {path.parent} ({problem})")
    return path


def _unwritable(folder: Path) -> str | None:
    """Why ``folder`` cannot be created (with its parents) or written in; ``None``: it can."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".qp_psdapf_write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as error:
        return str(error.strerror or error)
    return None


def remove_if_empty(path: Path, existed: bool) -> None:
    """After a failed run: the output folder it created, if nothing is in it."""
    if existed or not path.is_dir():
        return
    for folder in sorted([path, *path.rglob("*")], key=lambda p: len(p.parts), reverse=True):
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
