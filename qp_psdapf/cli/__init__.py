"""The ``qp-psdapf`` command line.

Each subcommand lives in its own module of this package and exposes two
functions: ``add_parser(subparsers)`` registers its arguments and
``run(args) -> int`` carries it out and returns the exit status.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from importlib import import_module

from .. import __version__
from ..core.exceptions import QpPsdapfError
from .progress import progress_bar
from .summaries import SUMMARIES

__all__ = ["SUBCOMMANDS", "build_parser", "main", "progress_bar"]

#: Subcommand name -> module (in this package) implementing it.
SUBCOMMANDS: dict[str, str] = {
    "compare": "compare",
    "bench": "bench",
    "face": "face",
    "montecarlo": "montecarlo",
    "config": "config",
    "view": "view",
}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """Build the argument parser.

    Args:
        only: Register this subcommand's arguments alone (the others as their one-line
            help, so that ``qp-psdapf --help`` imports no simulator); ``""``: none of
            them; ``None``: every subcommand in full.
    """
    parser = argparse.ArgumentParser(
        prog="qp-psdapf",
        description=(
            "P-SDAPF as a QP controller: drive a TIAGo arm beside a person, slowing for "
            "their face and attention and keeping a hard separation from their hand."
        ),
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    subparsers.required = True
    for name, module_name in SUBCOMMANDS.items():
        if only is not None and name != only:
            subparsers.add_parser(name, help=SUMMARIES[name], description=SUMMARIES[name])
            continue
        module = import_module(f".{module_name}", __name__)
        sub = module.add_parser(subparsers)
        sub.set_defaults(_run=module.run)
    return parser


def _subcommand(argv: Sequence[str]) -> str:
    """The subcommand ``argv`` names (its first word), or ``""`` when it names none."""
    first = next((word for word in argv if not word.startswith("-")), "")
    return first if first in SUBCOMMANDS else ""


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``qp-psdapf`` console script.

    Args:
        argv: Arguments without the program name; ``None`` reads ``sys.argv``.

    Returns:
        The process exit status: 0 on success, 1 on a failed run, 2 on bad usage
        or bad input.
    """
    words = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(only=_subcommand(words))
    try:
        args = parser.parse_args(words)
    except SystemExit as exit_:  # argparse's --help (0) and its usage errors (2)
        return int(exit_.code or 0) if not isinstance(exit_.code, str) else 2
    try:
        status: int = args._run(args)
    except QpPsdapfError as error:
        print(f"qp-psdapf {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"qp-psdapf {args.command}: interrupted", file=sys.stderr)
        return 130
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
