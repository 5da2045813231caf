r"""How far the hand tracker lags a strike, and how still it keeps a hand at rest.

One strike of the adversarial suite (``experiments/strike_suite.py``: a direction, an
aim, a peak speed, a seed and a perception fault) is run once with ``qp_psdapf``; the
measurements the controller was given (``EpisodeLog.hand_measured`` at
``hand_measured_t``, arriving at each tick) are then replayed through a
:class:`~qp_psdapf.human.tracking.HandTracker` for each white acceleration
:math:`\sigma_a` (``TrackerConfig.acceleration_noise``) asked for, and its estimate at
every tick compared with the true hand:

* **at rest** (from 0.2 s to 0.05 s before the hand starts): the tracked speed of a
  still hand, the mean and the 95th percentile [m/s]; above ``path_min_speed`` (0.15
  m/s) it draws a path capsule where the noise points;
* **in the strike** (its first 0.35 s): the largest position error [m] and the mean
  of the true speed less the tracked one [m/s].

A larger :math:`\sigma_a` follows the strike sooner and keeps a resting hand less still:
the trade-off of ``docs/results.md``, "What keeps the near misses off".

Usage::

    python experiments/tracker_lag.py --direction above --speed 2.0 --seed 7 --fault noise \
        --accelerations 3,5,10 --out results/tracker_lag          # a few seconds

Writes ``summary.json`` and ``tracker_lag.png`` (tracked and true speed, position error).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from _common import RESULTS, print_rows
from strike_suite import FAULTS, sim_config

from qp_psdapf.human.tracking import HandTracker, TrackerConfig
from qp_psdapf.sim.log import EpisodeLog
from qp_psdapf.sim.methods import make_method
from qp_psdapf.sim.runner import run_episode
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model
from qp_psdapf.sim.strike import STRIKE_AIMS, STRIKE_DIRECTIONS

FloatArray = npt.NDArray[np.float64]

#: True speed [m/s] from which the hand is taken to have started.
STARTED = 0.05
#: How long the strike window lasts from the start [s].
STRIKE_WINDOW = 0.35
#: The resting window: from this time [s] to this long before the start [s].
REST_FROM, REST_GAP = 0.2, 0.05


def strike_log(
    direction: str,
    aim: str,
    speed: float,
    seed: int,
    fault: str,
    camera_noise: float | None = None,
) -> EpisodeLog:
    """One strike of the suite, run with ``qp_psdapf``: its log."""
    model = scenario_model()
    options = ScenarioOptions(direction=direction, aim=aim, hand_speed=speed)
    spec = build_scenario("strike", seed, options)
    sim = sim_config(fault, camera_noise)
    return run_episode(model, spec, make_method(model, "qp_psdapf"), sim)


def replay(log: EpisodeLog, config: TrackerConfig) -> tuple[FloatArray, FloatArray]:
    """The tracker's position [m] and velocity [m/s] at every tick, (N, 3) each.

    Fed the log's measurements as the controller was (each tick's latest, arriving at
    the tick); NaN where the tracker has seen nothing yet.
    """
    tracker = HandTracker(config)
    n = len(log.t)
    position, velocity = np.full((n, 3), np.nan), np.full((n, 3), np.nan)
    for k in range(n):
        now = float(log.t[k])
        tracker.update(float(log.hand_measured_t[k]), log.hand_measured[k], now)
        estimate = tracker.estimate(now)
        if estimate.state != "none":
            position[k], velocity[k] = estimate.position, estimate.velocity
    return position, velocity


def true_velocity(log: EpisodeLog) -> FloatArray:
    """The true hand's velocity [m/s] at every tick (central differences), (N, 3)."""
    return np.asarray(np.gradient(np.asarray(log.hand), np.asarray(log.t), axis=0))


def lag_summary(log: EpisodeLog, position: FloatArray, velocity: FloatArray) -> dict[str, float]:
    """The resting and strike figures of the module docstring for one replay."""
    t = np.asarray(log.t)
    speed = np.linalg.norm(true_velocity(log), axis=1)
    moving = np.flatnonzero(speed > STARTED)
    if moving.size == 0:
        raise ValueError("the hand never moves in this episode")
    start = float(t[moving[0]])
    tracked = np.linalg.norm(velocity, axis=1)
    rest = (t >= REST_FROM) & (t <= start - REST_GAP) & np.isfinite(tracked)
    strike = (t >= start) & (t < start + STRIKE_WINDOW) & np.isfinite(tracked)
    error = np.linalg.norm(position - np.asarray(log.hand), axis=1)
    return {
        "start_s": start,
        "rest_speed_mean": float(np.mean(tracked[rest])) if rest.any() else math.nan,
        "rest_speed_p95": float(np.percentile(tracked[rest], 95)) if rest.any() else math.nan,
        "strike_max_error_m": float(np.max(error[strike])),
        "strike_speed_lag": float(np.mean(speed[strike] - tracked[strike])),
    }


def figure(
    log: EpisodeLog,
    replays: dict[float, tuple[FloatArray, FloatArray]],
    start: float,
    path: Path,
    title: str,
) -> Path | None:
    """True and tracked speed, and the position error, against time (``start`` [s]:
    when the hand starts, :func:`lag_summary`'s ``start_s``)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover
        return None
    t = np.asarray(log.t)
    window = (t > start - 0.5) & (t < start + 0.6)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    top.plot(t[window], np.linalg.norm(true_velocity(log), axis=1)[window], "k", label="true")
    for sigma, (position, velocity) in replays.items():
        label = f"σ_a = {sigma:g} m/s²"
        top.plot(t[window], np.linalg.norm(velocity, axis=1)[window], label=label)
        error = np.linalg.norm(position - np.asarray(log.hand), axis=1)
        bottom.plot(t[window], 100 * error[window], label=label)
    for axis in (top, bottom):
        axis.axvspan(start, start + STRIKE_WINDOW, color="0.9", zorder=0)
        axis.grid(alpha=0.3)
    top.axhline(0.15, color="0.5", ls=":", label="path_min_speed")
    top.set_ylabel("hand speed [m/s]")
    top.legend(fontsize=8)
    top.set_title(title, fontsize=10)
    bottom.set_ylabel("position error [cm]")
    bottom.set_xlabel("t [s]")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--direction", default="above", choices=STRIKE_DIRECTIONS)
    parser.add_argument("--aim", default="gripper", choices=STRIKE_AIMS)
    parser.add_argument("--speed", type=float, default=2.0, help="peak hand speed [m/s]")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fault", default="none", choices=list(FAULTS))
    parser.add_argument("--camera-noise", type=float, default=None, metavar="M")
    parser.add_argument(
        "--accelerations", default="5,10", help="comma-separated sigma_a values [m/s²]"
    )
    parser.add_argument("--out", type=Path, default=RESULTS / "tracker_lag")
    args = parser.parse_args(argv)
    try:
        sigmas = [float(s) for s in args.accelerations.split(",") if s]
        configs = {s: TrackerConfig(acceleration_noise=s) for s in sigmas}
    except ValueError as error:
        parser.error(f"--accelerations: {error}")
    if not sigmas:
        parser.error("--accelerations: give at least one value")
    if not (math.isfinite(args.speed) and args.speed > 0.0):
        parser.error(f"--speed must be > 0 m/s, got {args.speed}")
    try:
        log = strike_log(
            args.direction, args.aim, args.speed, args.seed, args.fault, args.camera_noise
        )
    except ValueError as error:
        parser.error(str(error))
    replays = {s: replay(log, c) for s, c in configs.items()}
    rows: list[dict[str, Any]] = []
    for sigma, (position, velocity) in replays.items():
        summary = lag_summary(log, position, velocity)
        rows.append({"acceleration_noise": sigma} | {k: round(v, 4) for k, v in summary.items()})
    print_rows(rows, list(rows[0]))
    args.out.mkdir(parents=True, exist_ok=True)
    case = {k: getattr(args, k) for k in ("direction", "aim", "speed", "seed", "fault")}
    record = {"case": case | {"camera_noise": args.camera_noise}, "replays": rows}
    (args.out / "summary.json").write_text(json.dumps(record, indent=2) + "\n")
    title = f"{args.direction} {args.aim} {args.speed:g} m/s, seed {args.seed}, {args.fault}"
    path = figure(log, replays, rows[0]["start_s"], args.out / "tracker_lag.png", title)
    print(f"summary: {args.out / 'summary.json'}" + (f"; figure: {path}" if path else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
