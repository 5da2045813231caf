"""Paper Figs. 5–6: stapler to the person's right while they move the cup to their left."""

from __future__ import annotations

import argparse

from _common import RESULTS, print_rows

from qp_psdapf.analysis import DEFAULT_METHODS, run_comparison
from qp_psdapf.qp import ControllerConfig

COLUMNS = [
    "method",
    "success",
    "time_to_goal_s",
    "min_separation_m",
    "below_dmin_s",
    "sharp_turns",
    "fall_backs",
    "rms_jerk",
    "mean_speed_normal",
    "mean_speed_abnormal",
]


#: The paper's figures: the psychological limits as the paper has them, wherever the arm is.
PAPER = ControllerConfig(psych="paper")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    out = RESULTS / "fig5_6_pick_place"
    result = run_comparison(
        "pick_place",
        out,
        seed=args.seed,
        methods=[*DEFAULT_METHODS, "qp_no_prediction"],
        config=PAPER,
    )
    print_rows(result.rows, COLUMNS)
    print(f"figures: {out / 'figures'}")


if __name__ == "__main__":
    main()
