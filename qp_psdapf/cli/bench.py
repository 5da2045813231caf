"""``qp-psdapf bench``.

Time the QP-P-SDAPF tick against stock mink.solve_ik (OSQP, DAQP) in one run.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..benchmark import run_benchmark
from .progress import progress_bar
from .summaries import SUMMARIES

HELP = SUMMARIES["bench"]


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the subcommand and its arguments."""
    parser: argparse.ArgumentParser = subparsers.add_parser("bench", help=HELP, description=HELP)
    parser.add_argument(
        "--ticks", type=int, default=2000, help="control ticks per method (default 2000)"
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print it."""
    if args.ticks < 10:
        print("qp-psdapf bench: --ticks must be at least 10", file=sys.stderr)
        return 2
    with progress_bar(args.ticks, "bench", disable=args.json) as bar:
        result = run_benchmark(args.ticks, progress=lambda _k: bar.update(1))
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    rows = [
        ("qp_psdapf (persistent OSQP)", result.qp_psdapf_median_us, result.qp_psdapf_p99_us),
        ("qp_psdapf (DAQP, direct)", result.qp_psdapf_daqp_median_us, result.qp_psdapf_daqp_p99_us),
        ("stock mink.solve_ik, OSQP", result.mink_osqp_median_us, result.mink_osqp_p99_us),
        ("stock mink.solve_ik, DAQP", result.mink_daqp_median_us, result.mink_daqp_p99_us),
    ]
    print(f"{'controller tick':32s} {'median [us]':>12s} {'p99 [us]':>10s}")
    for name, median, p99 in rows:
        print(f"{name:32s} {median:12.1f} {p99:10.1f}")
    print(
        f"speed-up vs stock mink (OSQP): {result.speedup_vs_mink_osqp:.1f}x, "
        f"vs stock mink (DAQP): {result.speedup_vs_mink_daqp:.2f}x"
    )
    parts = ", ".join(f"{k} {v:.1f}" for k, v in result.breakdown_median_us.items())
    print(f"qp_psdapf tick breakdown, medians [us]: {parts}")
    print(
        f"separation rows (median) {result.rows_median:.0f}; elastic ticks {result.elastic_ticks}; "
        f"fallbacks {result.fallbacks}; OSQP refinements {result.osqp_refinements}; "
        f"unfinished OSQP ticks answered by DAQP {result.daqp_exact_answers}; "
        f"hard ticks the last active set answered {result.kept_active_sets}"
    )
    scaling = ", ".join(f"{k} {v:.1f}" for k, v in (result.scaling or {}).items())
    print(f"first tick {result.first_tick_us:.0f} us; tick median by people [us]: {scaling}")
    print(
        f"closed loop, 20 s head_turn: {result.realtime_factor:.1f}x real time with qp_psdapf, "
        f"{result.realtime_factor_null:.1f}x with a controller that does nothing"
    )
    return 0
