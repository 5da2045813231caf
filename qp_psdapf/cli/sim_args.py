"""Command-line arguments shared by ``compare`` and ``montecarlo``: faults and the controller."""

from __future__ import annotations

import argparse
import dataclasses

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
