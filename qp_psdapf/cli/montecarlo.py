"""``qp-psdapf montecarlo``.

Randomised episodes across processes; one metrics row each and a summary.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path
from typing import Any

from ..analysis.methods import MONTECARLO_METHODS, parse_methods
from ..analysis.montecarlo import run_montecarlo
from ..analysis.plots import plot_montecarlo
from ..analysis.tables import format_table
from ..sim.scenarios import ScenarioOptions
from .progress import progress_bar
from .sim_args import (
    add_controller_arguments,
    add_perception_arguments,
    controller_config,
    duration,
    hand_speed,
    jobs,
    output_folder,
    remove_if_empty,
    seed,
    sim_config,
)

HELP = "Randomised episodes across processes; one metrics row each and a summary."


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the subcommand and its arguments."""
    parser: argparse.ArgumentParser = subparsers.add_parser(
        "montecarlo", help=HELP, description=HELP
    )
    parser.add_argument("--episodes", type=int, required=True, help="number of random episodes")
    parser.add_argument(
        "--jobs", type=jobs, default=None, help="worker processes (default: the cores)"
    )
    parser.add_argument(
        "--out", type=Path, default=Path("results/montecarlo"), help="output folder"
    )
    parser.add_argument(
        "--methods", default=None, help="comma-separated methods (default qp_psdapf,mink_ca)"
    )
    parser.add_argument(
        "--seed", type=seed, default=0, help="seed of the first episode (default 0)"
    )
    parser.add_argument(
        "--hand-speed",
        type=hand_speed,
        default=None,
        metavar="M_PER_S",
        help="peak hand speed of the random reaches [m/s] (random per episode otherwise)",
    )
    parser.add_argument(
        "--duration", type=duration, default=None, metavar="S", help="episode length [s]"
    )
    parser.add_argument(
        "--scenario",
        choices=("random", "strike"),
        default="random",
        help="random: a random person and task; strike: a random strike (direction, aim, "
        "speed 0.5-2.0 m/s, one perception fault per episode) (default random)",
    )
    add_perception_arguments(parser)
    add_controller_arguments(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the episodes and print the per-method summary."""
    if args.episodes < 1:
        print("qp-psdapf montecarlo: --episodes must be >= 1", file=sys.stderr)
        return 2
    methods = parse_methods(args.methods, MONTECARLO_METHODS)
    existed = Path(args.out).exists()
    output_folder(Path(args.out))
    workers = args.jobs or os.cpu_count() or 1
    options = ScenarioOptions(hand_speed=args.hand_speed, duration=args.duration)
    sim = sim_config(args)
    config = controller_config(args)
    try:
        with progress_bar(args.episodes, f"montecarlo {args.scenario}") as bar:
            rows, summary, csv = run_montecarlo(
                args.episodes,
                args.out,
                jobs=workers,
                methods=methods,
                first_seed=args.seed,
                options=options,
                sim=sim,
                progress=lambda done, total: bar.update(1),
                scenario=args.scenario,
                oracle=not args.no_oracle,
                config=config,
            )
    except BaseException:
        remove_if_empty(Path(args.out), existed)  # a failed run leaves no empty folder
        raise
    print(
        format_table(
            summary, list(summary[0].keys()) if summary else [], shutil.get_terminal_size().columns
        )
    )
    print(f"metrics: {csv}")
    print(f"summary: {Path(args.out) / 'summary.json'}")
    try:
        figure = plot_montecarlo(rows, Path(args.out) / "montecarlo.png", config.separation.d_min)
        print(f"figure: {figure}")
    except ImportError as error:  # matplotlib is optional (MissingDependencyError)
        print(f"no figure: {error}")
    return 0
