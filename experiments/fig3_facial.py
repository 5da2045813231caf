"""Paper Fig. 3: expression changes at t = 2 s and 13 s slow the arm (SDAPF vs P-SDAPF vs QP)."""

from __future__ import annotations

import argparse

from _common import RESULTS, print_rows

from qp_psdapf.analysis import run_comparison
from qp_psdapf.qp import ControllerConfig

COLUMNS = [
    "method",
    "success",
    "time_to_goal_s",
    "mean_speed_normal",
    "mean_speed_abnormal",
    "min_step",
    "min_separation_m",
    "rms_jerk",
]


#: The paper's figures: the psychological limits as the paper has them, wherever the arm is.
PAPER = ControllerConfig(psych="paper")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    out = RESULTS / "fig3_facial"
    result = run_comparison(
        "facial", out, seed=args.seed, methods=["sdapf", "psdapf", "qp_psdapf"], config=PAPER
    )
    print_rows(result.rows, COLUMNS)
    print(f"figures: {out / 'figures'}")


if __name__ == "__main__":
    main()
