"""One line per subcommand: what ``qp-psdapf --help`` lists, with nothing heavy imported.

Each subcommand's module takes its ``HELP`` from here, so the list and the
subcommand's own ``--help`` say the same thing.
"""

from __future__ import annotations

__all__ = ["SUMMARIES"]

#: Subcommand name -> its one-line description.
SUMMARIES: dict[str, str] = {
    "compare": "Run every method on one scenario and seed; write metrics.csv, logs and figures.",
    "bench": "Time the QP-P-SDAPF tick against stock mink.solve_ik (OSQP, DAQP) in one run.",
    "face": "Summarise one OpenFace CSV: frames, face lost, expressions, attention events.",
    "montecarlo": "Randomised episodes across processes; one metrics row each and a summary.",
    "config": "Print the run configuration (every default, with units) as a ready TOML file.",
    "view": "Replay a saved episode log: interactive viewer, MP4 video or a PNG still.",
}
