"""Paper Fig. 4: a head turn at t = 2.5 s, then the hand crosses the arm's path."""

from __future__ import annotations

import argparse

from _common import RESULTS, print_rows

from qp_psdapf.analysis import DEFAULT_METHODS, run_comparison
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.sim.scenarios import ScenarioOptions

COLUMNS = [
    "method",
    "success",
    "time_to_goal_s",
    "min_separation_m",
    "below_dmin_s",
    "sharp_turns",
    "fall_backs",
    "rms_jerk",
    "path_length_m",
]


#: The paper's figures: the psychological limits as the paper has them, wherever the arm is.
PAPER = ControllerConfig(psych="paper")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--hand-speed", type=float, default=None)
    args = parser.parse_args()
    out = RESULTS / "fig4_head_turn"
    result = run_comparison(
        "head_turn",
        out,
        seed=args.seed,
        methods=[*DEFAULT_METHODS, "qp_no_prediction"],
        options=ScenarioOptions(hand_speed=args.hand_speed),
        config=PAPER,
    )
    print_rows(result.rows, COLUMNS)
    print(f"figures: {out / 'figures'}")


if __name__ == "__main__":
    main()
