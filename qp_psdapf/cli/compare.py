"""``qp-psdapf compare``.

Run every method on one scenario and seed; write metrics.csv, logs and figures.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from ..analysis.comparison import ComparisonResult, run_comparison
from ..analysis.methods import parse_methods
from ..analysis.metrics_csv import METRICS_COLUMNS
from ..analysis.tables import format_table
from ..core.exceptions import ConfigError
from ..sim.config import SimConfig
from ..sim.scenarios import ScenarioOptions
from .progress import progress_bar
from .sim_args import (
    add_config_argument,
    add_controller_arguments,
    add_perception_arguments,
    apply_config_file,
    controller_config,
    duration,
    hand_speed,
    output_folder,
    process_id,
    remove_if_empty,
    scenario_options,
    seed,
    sim_config,
)
from .summaries import SUMMARIES

HELP = SUMMARIES["compare"]

SCENARIOS = ("facial", "head_turn", "pick_place", "replay", "random", "strike")
DIRECTIONS = ("person", "above", "below", "left", "right", "behind_above", "headon", "chase")


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the subcommand and its arguments."""
    parser: argparse.ArgumentParser = subparsers.add_parser("compare", help=HELP, description=HELP)
    parser.add_argument(
        "--scenario",
        default=None,
        choices=SCENARIOS,
        help="the experiment to run (required, here or as name in --config's [scenario])",
    )
    parser.add_argument("--seed", type=seed, default=None, help="random seed (default 0)")
    parser.add_argument(
        "--methods",
        default=None,
        help="comma-separated methods (default apf,sdapf,psdapf,qp_psdapf,mink_ca; also "
        "qp_no_prediction, qp_no_psych, mink_ca_margin)",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="output folder (default results/<scenario>)"
    )
    parser.add_argument(
        "--face-csv", type=Path, default=None, help="replay this OpenFace CSV as the face"
    )
    parser.add_argument(
        "--follow",
        action="store_true",
        help="follow --face-csv while OpenFace writes it (a live face; the file may not exist "
        "yet): each tick waits for its rows, a writer silent for --follow-stall counts as a "
        "lost face",
    )
    parser.add_argument(
        "--follow-pid",
        type=process_id,
        default=None,
        metavar="PID",
        help="the process writing --face-csv (OpenFace's FeatureExtraction): its exit ends the "
        "recording (without it, every silence is a stall)",
    )
    parser.add_argument(
        "--follow-stall",
        type=duration,
        default=None,
        metavar="S",
        help="silence after which the followed writer counts as stalled, the face as lost "
        "[s] (default 1)",
    )
    parser.add_argument(
        "--hand-data",
        type=Path,
        default=None,
        help="replay this real hand trajectory (--scenario replay; default: the KTH handover "
        "under $QP_PSDAPF_DATA/hand_motion, or ../shared/data beside the checkout)",
    )
    parser.add_argument(
        "--hand-speed",
        type=hand_speed,
        default=None,
        metavar="M_PER_S",
        help="peak speed of the person's hand reaches [m/s] (scenario default otherwise)",
    )
    parser.add_argument(
        "--duration", type=duration, default=None, metavar="S", help="episode length [s]"
    )
    strike = parser.add_argument_group("the strike scenario (a hand that comes at the arm)")
    strike.add_argument(
        "--direction",
        choices=DIRECTIONS,
        default=None,
        help="where the hand comes from (default person)",
    )
    strike.add_argument(
        "--aim",
        choices=("gripper", "path"),
        default=None,
        help="through the parked gripper, or through the moving arm's path (default gripper)",
    )
    strike.add_argument(
        "--second-hand",
        choices=DIRECTIONS,
        default=None,
        metavar="DIRECTION",
        help="a second hand strikes the gripper at the same time, from DIRECTION "
        "(one of the --direction choices; guarded by qp_psdapf through Observation.others)",
    )
    add_perception_arguments(parser)
    add_controller_arguments(parser)
    add_config_argument(parser)
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.add_argument(
        "--video",
        action="store_true",
        help="also write each episode as an MP4, <out>/videos/<method>.mp4 (offscreen MuJoCo, "
        "30 fps; needs pip install 'qp-psdapf[video]')",
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the comparison and print the metrics table."""
    given = apply_config_file(args, SCENARIOS).options  # defaults < --config < the flags
    methods = parse_methods(args.methods)
    if (args.hand_data or given.hand_data) is not None and args.scenario != "replay":
        raise ConfigError(f"--hand-data is read by --scenario replay only, not {args.scenario}")
    if (args.follow or given.follow) and args.scenario == "replay":
        raise ConfigError(
            "--follow: --scenario replay drives the person's head from the whole recording; "
            "follow a live face with another scenario (head_turn, facial, ...)"
        )
    if (args.follow_pid is not None or args.follow_stall is not None) and not (
        args.follow or given.follow
    ):
        raise ConfigError("--follow-pid and --follow-stall are read with --follow only")
    options = scenario_options(args)
    sim = sim_config(args)
    folder = args.out or Path("results") / args.scenario
    existed = folder.exists()
    out = output_folder(folder)
    try:
        result = _run(args, out, methods, options, sim)
    except BaseException:
        remove_if_empty(out, existed)  # a failed run leaves no empty folder behind
        raise
    columns = [c for c in METRICS_COLUMNS if c not in ("scenario", "seed")]
    print(format_table(result.rows, columns, shutil.get_terminal_size().columns))
    print(f"metrics: {result.metrics_csv}")
    print(f"logs:    {result.out / 'logs'}")
    if result.figures:
        print(f"figures: {result.figures[0].parent}")
    else:
        print(
            "figures: none (skipped, or matplotlib missing: pip install 'qp-psdapf[experiments]')",
            file=sys.stderr,
        )
    if result.videos:
        print(f"videos:  {result.videos[0].parent}")
    return 0


def _run(
    args: argparse.Namespace,
    out: Path,
    methods: list[str],
    options: ScenarioOptions,
    sim: SimConfig,
) -> ComparisonResult:
    """The comparison behind a progress bar."""
    with progress_bar(len(methods), f"compare {args.scenario}") as bar, ExitStack() as stack:
        started: list[str] = []
        video_bar: list[Any] = []

        def video_progress(drawn: int, total: int) -> None:
            if not video_bar:
                video_bar.append(stack.enter_context(progress_bar(total, "videos")))
            video_bar[0].update(1)

        def progress(name: str) -> None:
            if started:
                bar.update(1)
            started.append(name)
            bar.set_postfix_str(name)

        result = run_comparison(
            args.scenario,
            out,
            seed=args.seed,
            methods=methods,
            options=options,
            sim=sim,
            figures=not args.no_figures,
            progress=progress,
            oracle=not args.no_oracle,
            config=controller_config(args),
            config_file=args.config,
            video=args.video,
            video_progress=video_progress,
        )
        bar.update(1)
    return result
