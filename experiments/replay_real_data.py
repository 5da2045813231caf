"""The replay scenario: a real OpenFace recording and a real hand trajectory (../shared/data)."""

from __future__ import annotations

import argparse
from pathlib import Path

from _common import RESULTS, print_rows

from qp_psdapf.analysis import DEFAULT_METHODS, run_comparison
from qp_psdapf.sim.scenarios import ScenarioOptions

COLUMNS = [
    "method",
    "success",
    "min_separation_m",
    "below_dmin_s",
    "sharp_turns",
    "fall_backs",
    "mean_speed_normal",
    "mean_speed_abnormal",
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--face-csv", type=Path, default=None)
    parser.add_argument("--hand-data", type=Path, default=None)
    parser.add_argument("--index", type=int, default=0)
    args = parser.parse_args()
    options = ScenarioOptions(
        face_csv=args.face_csv, hand_data=args.hand_data, hand_data_index=args.index
    )
    out = RESULTS / "replay"
    result = run_comparison("replay", out, methods=list(DEFAULT_METHODS), options=options)
    print_rows(result.rows, COLUMNS)


if __name__ == "__main__":
    main()
