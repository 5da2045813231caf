"""``qp-psdapf montecarlo``.

Randomised episodes across processes; one metrics row each and a summary.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..analysis.backend import BACKENDS
from ..analysis.methods import MONTECARLO_METHODS, parse_methods
from ..analysis.metrics_csv import read_metrics_csv
from ..analysis.montecarlo import run_montecarlo
from ..analysis.plots import plot_montecarlo
from ..analysis.tables import format_table
from ..core.exceptions import QpPsdapfError
from .progress import progress_bar
from .sim_args import (
    add_config_argument,
    add_controller_arguments,
    add_perception_arguments,
    apply_config_file,
    controller_config,
    duration,
    hand_speed,
    jobs,
    output_folder,
    remove_if_empty,
    scenario_options,
    seed,
    sim_config,
)
from .summaries import SUMMARIES

HELP = SUMMARIES["montecarlo"]

SCENARIOS = ("random", "strike")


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
        "--seed", type=seed, default=None, help="seed of the first episode (default 0)"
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
        choices=SCENARIOS,
        default=None,
        help="random: a random person and task; strike: a random strike (direction, aim, "
        "speed 0.5-2.0 m/s, one perception fault per episode) (default random)",
    )
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default="process",
        help="what runs the episodes: process (a local process pool) or ray (Ray tasks, "
        "pip install 'qp-psdapf[cluster]') (default process)",
    )
    parser.add_argument(
        "--address",
        default=None,
        metavar="ADDR",
        help="with --backend ray: an existing Ray cluster (auto, HOST:PORT, ray://HOST:PORT; "
        "default: start a local Ray of --jobs CPUs)",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="carry on the interrupted run in --out: keep its rows, run the missing episodes",
    )
    add_perception_arguments(parser)
    add_controller_arguments(parser)
    add_config_argument(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the episodes and print the per-method summary."""
    if args.episodes < 1:
        print("qp-psdapf montecarlo: --episodes must be >= 1", file=sys.stderr)
        return 2
    if args.address is not None and args.backend != "ray":
        print("qp-psdapf montecarlo: --address needs --backend ray", file=sys.stderr)
        return 2
    apply_config_file(args, SCENARIOS, "random")  # defaults < --config < the flags given
    methods = parse_methods(args.methods, MONTECARLO_METHODS)
    existed = Path(args.out).exists()
    output_folder(Path(args.out))
    workers = args.jobs or os.cpu_count() or 1
    options = scenario_options(args)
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
                progress=_advance(bar),
                scenario=args.scenario,
                oracle=not args.no_oracle,
                config=config,
                backend=args.backend,
                address=args.address,
                resume=args.resume,
                config_file=args.config,
            )
    except KeyboardInterrupt:
        print(_interrupted(Path(args.out)), file=sys.stderr)
        return 130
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


def _advance(bar: Any) -> Callable[[int, int], None]:
    """A progress callback moving ``bar`` to ``done`` (a resumed run starts part way)."""
    shown = [0]

    def advance(done: int, total: int) -> None:
        del total
        bar.update(done - shown[0])
        shown[0] = done

    return advance


def _interrupted(out: Path) -> str:
    """What an interrupted run says: what it kept and how to carry on."""
    try:
        rows = read_metrics_csv(out / "metrics.csv")
    except QpPsdapfError:
        rows = []
    kept = len({r["seed"] for r in rows})
    return (
        f"qp-psdapf montecarlo: interrupted; {kept} finished episode(s) kept in "
        f"{out / 'metrics.csv'}: run the same command with --resume to carry on"
    )
