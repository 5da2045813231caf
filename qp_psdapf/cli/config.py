"""``qp-psdapf config``: print the run's configuration as a ready TOML file.

``qp-psdapf config > run.toml`` writes every key at its default, with its unit and
a one-line description; ``compare --config run.toml`` and ``montecarlo --config
run.toml`` read it back (:mod:`qp_psdapf.cli.config_file`). ``--check FILE`` reads
a file, reports what is wrong with it, and prints the complete configuration it
gives; ``--markdown`` prints the keys as the tables of ``docs/configuration.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..core.atomic import write_text
from ..core.exceptions import ConfigError
from .config_file import load_run_file
from .config_render import render_markdown, render_toml
from .summaries import SUMMARIES

HELP = SUMMARIES["config"]


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the subcommand and its arguments."""
    parser: argparse.ArgumentParser = subparsers.add_parser(
        "config",
        help=HELP,
        description=HELP + " Use it with `qp-psdapf compare --config FILE` (or montecarlo).",
    )
    parser.add_argument(
        "--out", type=Path, default=None, metavar="FILE", help="write it to FILE, not stdout"
    )
    what = parser.add_mutually_exclusive_group()
    what.add_argument(
        "--check",
        type=Path,
        default=None,
        metavar="FILE",
        help="read FILE, report its errors, and print the complete configuration it gives",
    )
    what.add_argument(
        "--markdown",
        action="store_true",
        help="the keys as Markdown tables (key, default, unit, description)",
    )
    return parser


def run(args: argparse.Namespace) -> int:
    """Print (or write) the configuration."""
    if args.markdown:
        text = render_markdown()
    else:
        text = render_toml(None if args.check is None else load_run_file(args.check))
    if args.out is None:
        sys.stdout.write(text)
    else:
        try:
            write_text(args.out, text)
        except OSError as error:
            raise ConfigError(f"--out {args.out}: cannot write it ({error})") from None
        print(f"config: {args.out}", file=sys.stderr)
    return 0
