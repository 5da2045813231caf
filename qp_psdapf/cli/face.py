"""``qp-psdapf face``: summarise one OpenFace CSV (frames, face lost, expressions, attention)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from ..human import (
    DEFAULT_MIN_CONFIDENCE,
    AttentionCalibration,
    AttentionEstimator,
    Expression,
    HumanStateEstimator,
    read_openface,
    summarise,
)
from ..human.summary import EXPRESSION_KEYS, FaceSummary
from .summaries import SUMMARIES

HELP = SUMMARIES["face"]


def _au_scale(text: str) -> float | str:
    if text == "auto":
        return text
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 'auto' or a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"the AU scale must be > 0, got {text!r}")
    return value


def _confidence(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {text!r}")
    return value


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the subcommand and its arguments."""
    parser: argparse.ArgumentParser = subparsers.add_parser("face", help=HELP, description=HELP)
    parser.add_argument("file", metavar="FILE", help="OpenFace FeatureExtraction CSV file")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument(
        "--face-id", type=int, default=None, help="face to read from a multi-face file"
    )
    parser.add_argument(
        "--au-scale",
        type=_au_scale,
        default="auto",
        help="top of the file's AU scale: 5 (OpenFace), 1 (rescaled) or auto (default)",
    )
    parser.add_argument(
        "--min-confidence",
        type=_confidence,
        default=DEFAULT_MIN_CONFIDENCE,
        help=f"confidence below which the face counts as lost (default {DEFAULT_MIN_CONFIDENCE})",
    )
    parser.add_argument(
        "--center-window",
        nargs=2,
        type=float,
        metavar=("START", "STOP"),
        default=None,
        help="take the head/gaze centre (P_c) as the median over this time window [s] "
        "(default: 0, i.e. the camera is where the person looks when attentive)",
    )
    parser.add_argument(
        "--drop-truncated-last-row",
        action="store_true",
        help="read a file whose last row was cut short by dropping that row",
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Read the file, summarise it, print a table or JSON; 0 on success.

    Raises:
        InputFileError: For a malformed file (the dispatcher prints it and exits 2).
    """
    track = read_openface(
        args.file,
        face_id=args.face_id,
        min_confidence=args.min_confidence,
        drop_truncated_last_row=args.drop_truncated_last_row,
    )
    attention = None
    if args.center_window is not None:
        start, stop = args.center_window
        attention = AttentionEstimator(AttentionCalibration.from_track(track, start, stop))
    summary = summarise(track, HumanStateEstimator(attention=attention), au_scale=args.au_scale)
    if args.json:
        json.dump(summary.to_dict(), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(format_table(summary))
    return 0


def format_table(summary: FaceSummary) -> str:
    """The human-readable summary printed without ``--json``."""
    rows: list[tuple[str, str]] = [("file", summary.path)]
    kind = "image sequence" if summary.image_sequence else f"{summary.duration:.2f} s"
    rows.append(("frames", f"{summary.frames} ({kind})"))
    pct = 100.0 * summary.valid_frames / summary.frames if summary.frames else 0.0
    rows.append(("valid frames", f"{summary.valid_frames} ({pct:.1f} %)"))
    rows.append(("face lost", f"{100.0 * summary.face_lost_fraction:.1f} %"))
    for reason, count in sorted(summary.lost_reasons.items(), key=lambda kv: -kv[1]):
        rows.append(("  lost because", f"{reason}: {count}"))
    if summary.expression_available:
        scale = "0-5 (OpenFace)" if summary.au_scale == 5.0 else f"0-{summary.au_scale:g}"
        rows.append(("AU scale", scale))
        for x in (Expression.NEUTRAL, Expression.HAPPY, Expression.SAD, Expression.SURPRISE):
            rows.append((f"  {EXPRESSION_KEYS[x]}", str(summary.expressions[x])))
    else:
        rows.append(("expressions", "n/a (no AU columns)"))
    if summary.attention_available:
        gaze = " (gaze angles derived from gaze vectors)" if summary.gaze_angle_derived else ""
        events = summary.attention_events
        rows.append(("attention events", f"{len(events)}{gaze}"))
        for e in events:
            what = (
                f"turn {e.direction} {math.degrees(e.peak_angle):.0f} deg"
                if e.cause == "turn"
                else "face lost"
            )
            rows.append(("", f"{e.start:8.3f} - {e.end:8.3f} s  {what}"))
    else:
        rows.append(("attention events", "n/a (no gaze or head-pose columns)"))
    width = max(len(k) for k, _ in rows)
    return "".join(f"{k:<{width}}  {v}\n" for k, v in rows)
