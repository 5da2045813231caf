"""How much faster than real time the closed loop runs: a 20 s scenario per method."""

from __future__ import annotations

import argparse
import time

from qp_psdapf.sim.methods import METHOD_NAMES, make_method
from qp_psdapf.sim.runner import run_episode
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="facial")
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    model = scenario_model()
    for method in METHOD_NAMES:
        # Built, and run once briefly, before the clock starts: the constructor's warm-up
        # tick and the simulator's kernels (loaded, or compiled, at their first use) are
        # not the loop's cost (as qp_psdapf.benchmark.realtime_factors).
        controller = make_method(model, method)
        warm_up = ScenarioOptions(duration=min(args.duration, 0.3))
        run_episode(model, build_scenario(args.scenario, 0, warm_up), controller)
        spec = build_scenario(args.scenario, 0, ScenarioOptions(duration=args.duration))
        start = time.perf_counter()
        log = run_episode(model, spec, controller)
        wall = time.perf_counter() - start
        print(
            f"{method:18s} {args.duration:.0f} s simulated in {wall:6.2f} s wall: "
            f"{args.duration / wall:6.1f}x real time (method tick median "
            f"{sorted(log.tick_us)[len(log) // 2]:.0f} us)",
            flush=True,
        )


if __name__ == "__main__":
    main()
