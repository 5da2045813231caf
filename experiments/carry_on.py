r"""The arm's carry-on: one strike run with and without it (``ControllerConfig.carry_on``).

The person's rows count the robot's share of ISO/TS 15066,
:math:`(T_r + T_s/2)\,v_r`, for the commanded closing speed; with the carry-on they also
count it for the speed a robot point is *measured* to close at past its command (the
servos' lag, the momentum of an escape the command has turned from). One strike of the
adversarial suite (``experiments/strike_suite.py``) is run with ``qp_psdapf`` both
ways, for each perception fault asked for, and compared:

* the smallest true separation [m] and when;
* the largest speed the arm closed on the person at [m/s] (``EpisodeLog.closing_speed``)
  while within ``2 d_min`` of them;
* the largest joint speed measured past the commanded one there [rad/s] (the norm of
  :math:`\dot q_m` less that of the servos' reference rate), the carry-on itself.

The default strike is the one that found it: a hand at 0.1 m/s stops on the arm's path;
an escape from its path leaps, and without the carry-on the arm runs on into the
person's forearm (4.5 cm, below ``d_min``).

Usage::

    python experiments/carry_on.py --faults none,dropout --out results/carry_on   # seconds

Writes ``summary.json`` and ``carry_on_<fault>.png`` (separation and closing speed against
time).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from _common import RESULTS, print_rows
from strike_suite import FAULTS, sim_config

from qp_psdapf.analysis.plots.common import save_figure
from qp_psdapf.core.atomic import atomic_open
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.sim.log import EpisodeLog
from qp_psdapf.sim.methods import make_method
from qp_psdapf.sim.runner import run_episode
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model
from qp_psdapf.sim.strike import STRIKE_AIMS, STRIKE_DIRECTIONS

#: The figure's window about the smallest separation without the carry-on [s].
BEFORE, AFTER = 0.4, 0.3


def strike_logs(
    direction: str, aim: str, speed: float, seed: int, fault: str
) -> dict[bool, EpisodeLog]:
    """The strike run with ``qp_psdapf``, with the carry-on (``True``) and without."""
    model = scenario_model()
    options = ScenarioOptions(direction=direction, aim=aim, hand_speed=speed)
    spec = build_scenario("strike", seed, options)
    sim = sim_config(fault)
    return {
        carry: run_episode(
            model,
            spec,
            make_method(model, "qp_psdapf", config=ControllerConfig(carry_on=carry)),
            sim,
        )
        for carry in (True, False)
    }


def carry_summary(log: EpisodeLog, d_min: float) -> dict[str, float]:
    """The figures of the module docstring for one run."""
    t = np.asarray(log.t)
    separation = np.asarray(log.separation)
    k = int(np.argmin(separation))
    near = separation < 2.0 * d_min
    closing = np.asarray(log.closing_speed)
    commanded = np.gradient(np.asarray(log.reference), t, axis=0)
    past = np.linalg.norm(np.asarray(log.qvel)[:, : commanded.shape[1]], axis=1) - np.linalg.norm(
        commanded, axis=1
    )
    return {
        "min_separation_m": float(separation[k]),
        "min_at_s": float(t[k]),
        "max_closing_near_m_s": float(np.max(closing[near])) if near.any() else math.nan,
        "max_joint_speed_past_command_rad_s": float(np.max(past[near])) if near.any() else 0.0,
    }


def figure(logs: dict[bool, EpisodeLog], d_min: float, path: Path, title: str) -> Path | None:
    """Separation and the arm's closing speed against time, both runs."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover
        return None
    centre = float(logs[False].t[int(np.argmin(logs[False].separation))])
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for carry, log in logs.items():
        t = np.asarray(log.t)
        window = (t > centre - BEFORE) & (t < centre + AFTER)
        label = "with the carry-on" if carry else "without"
        top.plot(t[window], 100 * np.asarray(log.separation)[window], label=label)
        bottom.plot(t[window], np.asarray(log.closing_speed)[window], label=label)
    top.axhline(100 * d_min, color="k", ls=":", label="d_min")
    top.set_ylabel("true separation [cm]")
    top.set_title(title, fontsize=10)
    bottom.axhline(0.0, color="0.5", lw=0.8)
    bottom.set_ylabel("arm closing on the person [m/s]")
    bottom.set_xlabel("t [s]")
    for axis in (top, bottom):
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--direction", default="person", choices=STRIKE_DIRECTIONS)
    parser.add_argument("--aim", default="path", choices=STRIKE_AIMS)
    parser.add_argument("--speed", type=float, default=0.1, help="peak hand speed [m/s]")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--faults", default="none,dropout", help="comma-separated faults")
    parser.add_argument("--out", type=Path, default=RESULTS / "carry_on")
    args = parser.parse_args(argv)
    faults = [f for f in args.faults.split(",") if f]
    unknown = [f for f in faults if f not in FAULTS]
    if unknown or not faults:
        parser.error(f"--faults: unknown {unknown}; known: {', '.join(FAULTS)}")
    if not (math.isfinite(args.speed) and args.speed > 0.0):
        parser.error(f"--speed must be > 0 m/s, got {args.speed}")
    d_min = ControllerConfig().separation.d_min
    rows: list[dict[str, Any]] = []
    figures = []
    for fault in faults:
        logs = strike_logs(args.direction, args.aim, args.speed, args.seed, fault)
        for carry, log in logs.items():
            summary = carry_summary(log, d_min)
            rows.append(
                {"fault": fault, "carry_on": carry} | {k: round(v, 4) for k, v in summary.items()}
            )
        title = f"{args.direction} {args.aim} {args.speed:g} m/s, seed {args.seed}, {fault}"
        path = figure(logs, d_min, args.out / f"carry_on_{fault}.png", title)
        if path is not None:
            figures.append(str(path))
    print_rows(rows, list(rows[0]))
    case = {k: getattr(args, k) for k in ("direction", "aim", "speed", "seed")}
    with atomic_open(args.out / "summary.json") as handle:
        handle.write(json.dumps({"case": case, "runs": rows}, indent=2) + "\n")
    print(f"summary: {args.out / 'summary.json'}; figures: {', '.join(figures) or 'none'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
