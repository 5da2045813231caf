"""Minimum separation against the person's hand speed, every scripted scenario, several seeds.

The must-show of the experiments: ``qp_psdapf`` never below ``d_min`` at hand
speeds up to (at least) 1.0 m/s; stock mink's collision avoidance does go below.
"""

from __future__ import annotations

import argparse
import json

from _common import RESULTS

from qp_psdapf.analysis import episode_metrics, plot_hand_speed_sweep
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.sim.methods import make_method
from qp_psdapf.sim.runner import run_episode
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--speeds", default="0.25,0.5,0.75,1.0,1.25")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--methods", default="qp_psdapf,mink_ca,sdapf,psdapf")
    args = parser.parse_args()
    model = scenario_model()
    config = ControllerConfig()  # its separation: the d_min of the runs and of the figure
    speeds = [float(v) for v in args.speeds.split(",")]
    methods = args.methods.split(",")
    table = []
    for scenario in ("facial", "head_turn", "pick_place"):
        for speed in speeds:
            for method in methods:
                worst, below = float("inf"), 0.0
                for seed in range(args.seeds):
                    spec = build_scenario(scenario, seed, ScenarioOptions(hand_speed=speed))
                    row = episode_metrics(
                        run_episode(model, spec, make_method(model, method, config=config))
                    )
                    worst = min(worst, row["min_separation_m"])
                    below += row["below_dmin_s"]
                table.append(
                    {
                        "scenario": scenario,
                        "hand_speed": speed,
                        "method": method,
                        "min_separation_m": worst,
                        "below_dmin_s": below,
                    }
                )
                print(
                    f"{scenario:10s} {speed:5.2f} m/s {method:10s} min sep {worst:+.3f} m, "
                    f"below d_min {below:.2f} s over {args.seeds} seeds",
                    flush=True,
                )
    out = RESULTS / "hand_speed_sweep.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(table, indent=2))
    print(f"written {out}")
    try:
        figure = RESULTS / "hand_speed_sweep.png"
        print(plot_hand_speed_sweep(table, figure, d_min=config.separation.d_min))
    except ImportError:  # matplotlib is optional
        pass


if __name__ == "__main__":
    main()
