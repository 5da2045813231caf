"""The Monte Carlo table: randomised episodes, qp_psdapf against stock mink (and others)."""

from __future__ import annotations

import argparse
import time

from _common import RESULTS, print_rows

from qp_psdapf.analysis import plot_montecarlo, run_montecarlo
from qp_psdapf.cli import progress_bar
from qp_psdapf.qp import ControllerConfig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=None)
    parser.add_argument("--methods", default="qp_psdapf,mink_ca")
    args = parser.parse_args()
    config = ControllerConfig()  # its separation: the d_min of the runs and of the figure
    start = time.perf_counter()
    with progress_bar(args.episodes, "montecarlo") as bar:
        rows, summary, csv = run_montecarlo(
            args.episodes,
            RESULTS / "montecarlo",
            jobs=args.jobs,
            methods=args.methods.split(","),
            progress=lambda done, total: bar.update(1),
            config=config,
        )
    elapsed = time.perf_counter() - start
    print_rows(summary, list(summary[0].keys()))
    print(
        f"{args.episodes} episodes x {len(args.methods.split(','))} methods in {elapsed:.0f} s "
        f"({len(rows)} rows) -> {csv}"
    )
    try:
        figure = RESULTS / "montecarlo" / "montecarlo.png"
        print(plot_montecarlo(rows, figure, d_min=config.separation.d_min))
    except ImportError:  # matplotlib is optional
        pass


if __name__ == "__main__":
    main()
