"""How much faster than real time the closed loop runs: a 20 s scenario per method."""

from __future__ import annotations

import argparse

from qp_psdapf.benchmark import timed_episode
from qp_psdapf.sim.methods import METHOD_NAMES, make_method
from qp_psdapf.sim.scenarios import scenario_model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="facial")
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    model = scenario_model()
    for method in METHOD_NAMES:
        # Built before the clock starts (its warm-up tick is not the loop's cost).
        controller = make_method(model, method)
        wall, log = timed_episode(model, controller, args.scenario, args.duration)
        print(
            f"{method:18s} {args.duration:.0f} s simulated in {wall:6.2f} s wall: "
            f"{args.duration / wall:6.1f}x real time (method tick median "
            f"{sorted(log.tick_us)[len(log) // 2]:.0f} us)",
            flush=True,
        )


if __name__ == "__main__":
    main()
