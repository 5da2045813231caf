"""The adversarial suite: a hand that comes at the arm, from every side, at every speed.

Every strike direction (qp_psdapf.sim.strike.STRIKE_DIRECTIONS) and aim (the parked
gripper, the moving arm's path), peak hand speeds 0.5-2.0 m/s, several seeds (seed 0
is the canonical strike, the others tilt it by up to 10 degrees, move its aim point by
up to 4 cm and its start by up to 0.15 s), each without and with each perception
fault, for each method. Every episode that goes below d_min is judged by the evasion
oracle (avoidable or not), and its contact closing speed recorded.

    python experiments/strike_suite.py --out results/strike_suite [--seeds 5] [--jobs 2]
    python experiments/strike_suite.py --methods qp_psdapf --variant damper_gain=0.1 ...
    python experiments/strike_suite.py --methods qp_psdapf --second-hands all --faults none

``--second-hands`` adds two-handed strikes: with each listed direction (``all``: every
other direction) a second hand strikes the gripper at the same time and speed
(``ScenarioOptions.second_hand``); the oracle judges them against both hands.

Writes metrics.csv (the contract's columns plus direction, aim, speed, fault), a
summary per method and fault (summary.json), a table on stdout and a figure
(strike_suite.png). ``--variant NAME=VALUE`` (repeatable) changes a ControllerConfig
field of the QP methods for an ablation (values are JSON: numbers, null, objects for
the nested configs such as tracker). ``--camera-noise M`` sets the camera's position
noise [m] (3 mm by default) for every fault but ``noise``, which sets its own (1 cm).
``--fault-spec NAME=JSON`` (repeatable) defines a fault of its own, as SimConfig
changes (``worse='{"latency": 0.1, "position_noise": 0.01}'``); ``--faults`` picks among
them all (default: every one defined).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from qp_psdapf.analysis import METRICS_COLUMNS, format_table, run_and_score
from qp_psdapf.core.exceptions import ConfigError, QpPsdapfError
from qp_psdapf.human.tracking import TrackerConfig
from qp_psdapf.qp import ControllerConfig, ProtectiveSeparation, SolverSettings
from qp_psdapf.sim.config import SimConfig
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model
from qp_psdapf.sim.strike import STRIKE_DIRECTIONS

#: The perception faults of the suite: name -> SimConfig changes.
FAULTS: dict[str, dict[str, float]] = {
    "none": {},
    "dropout": {"dropout": 0.5},
    "latency": {"latency": 0.1},
    "noise": {"position_noise": 0.01},
    "outliers": {"outlier_rate": 0.05},
}
SPEEDS = (0.5, 1.0, 1.5, 2.0)
METHODS = ("qp_psdapf", "mink_ca")
FIXED_AIM = ("headon", "chase")  # always at the path


def cases(
    seeds: list[int],
    faults: list[str],
    speeds: list[float],
    directions: list[str],
    seconds: list[str] | None = None,
) -> list:
    """Every (direction, aim, speed, seed, fault, second hand) of the suite.

    ``seconds``: the second hands' directions (``["all"]``: every other direction);
    ``None`` or empty: one hand (second hand ``None``).
    """
    out = []
    for direction in directions:
        aims = ("path",) if direction in FIXED_AIM else ("gripper", "path")
        if not seconds:
            others: list[str | None] = [None]
        elif seconds == ["all"]:
            others = [d for d in STRIKE_DIRECTIONS if d != direction]
        else:
            others = [d for d in seconds if d != direction]
        for aim in aims:
            for speed in speeds:
                for seed in seeds:
                    for fault in faults:
                        for second in others:
                            out.append((direction, aim, speed, seed, fault, second))
    return out


def controller_config(variant: dict[str, Any]) -> ControllerConfig:
    """A ControllerConfig with the ablation's fields changed (nested configs from dicts)."""
    nested = {
        "tracker": TrackerConfig,
        "separation": ProtectiveSeparation,
        "solver": SolverSettings,
    }
    changes = {
        k: (nested[k](**v) if k in nested and isinstance(v, dict) else v)
        for k, v in variant.items()
    }
    return dataclasses.replace(ControllerConfig(), **changes)


def sim_config(
    fault: str,
    camera_noise: float | None = None,
    faults: dict[str, dict[str, float]] | None = None,
) -> SimConfig:
    """The simulator's settings for one fault of ``faults`` (default :data:`FAULTS`).

    ``camera_noise``: the camera's position noise [m] instead of the default 3 mm, for
    every fault but those that set their own (``noise``); ``None``: the default.

    Raises:
        ValueError: A camera noise below zero or not finite, an unknown fault, or a
            fault's changes that are no valid :class:`SimConfig` (unknown fields, bad
            values).
    """
    faults = FAULTS if faults is None else faults
    if fault not in faults:
        raise ValueError(f"unknown fault {fault!r} (known: {', '.join(faults)})")
    changes: dict[str, float] = {}
    if camera_noise is not None:
        if not (math.isfinite(camera_noise) and camera_noise >= 0.0):
            raise ValueError(f"the camera noise must be >= 0 m, got {camera_noise!r}")
        changes["position_noise"] = camera_noise
    try:
        return dataclasses.replace(SimConfig(), **(changes | faults[fault]))
    except (TypeError, QpPsdapfError) as error:
        raise ValueError(f"fault {fault!r}: {error}") from None


def run_case(
    case: tuple[str, str, float, int, str, str | None],
    methods: tuple[str, ...],
    variant: dict[str, Any] | None = None,
    camera_noise: float | None = None,
    faults: dict[str, dict[str, float]] | None = None,
    tilt: float | None = None,
) -> list[dict]:
    direction, aim, speed, seed, fault, second = case
    model = scenario_model()
    options = ScenarioOptions(
        direction=direction, aim=aim, hand_speed=speed, second_hand=second, strike_tilt=tilt
    )
    sim = sim_config(fault, camera_noise, faults)
    config = controller_config(variant or {})
    rows = []
    for method in methods:
        spec = build_scenario("strike", seed, options)
        _, row, verdict = run_and_score(model, spec, method, sim, config=config)
        row.update(
            direction=direction,
            aim=aim,
            speed=speed,
            fault=fault,
            second_hand=second or "",
            escape=None if verdict is None else verdict.escape,
            reason="" if verdict is None else verdict.reason,
        )
        rows.append(row)
    return rows


def _worker(args: tuple) -> list[dict]:
    case, methods, variant, camera_noise, faults, tilt = args
    return run_case(case, methods, variant, camera_noise, faults, tilt)


def summarise(rows: list[dict]) -> list[dict[str, Any]]:
    """Per method and fault: episodes, below d_min, avoidable, closing speed at contact."""
    out = []
    keys = sorted({(r["method"], r["fault"]) for r in rows}, key=lambda k: (k[0], k[1]))
    for method, fault in keys:
        group = [r for r in rows if r["method"] == method and r["fault"] == fault]
        below = [r for r in group if r["below_dmin_s"] > 0.0]
        avoidable = [r for r in below if r["avoidable"] == "true"]
        unavoidable = [r for r in below if r["avoidable"] == "false"]
        closing = [r["contact_closing_speed"] for r in unavoidable]
        out.append(
            {
                "method": method,
                "fault": fault,
                "episodes": len(group),
                "below_dmin": len(below),
                "avoidable": len(avoidable),
                "unavoidable": len(unavoidable),
                "unknown": len(below) - len(avoidable) - len(unavoidable),
                "unavoidable_closing_gt_0": sum(c > 0.0 for c in closing),
                "max_closing_unavoidable": max(closing) if closing else float("nan"),
                "min_separation_m": min(r["min_separation_m"] for r in group),
            }
        )
    return out


def figure(rows: list[dict], path: Path, d_min: float) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    directions = [d for d in STRIKE_DIRECTIONS if any(r["direction"] == d for r in rows)]
    speeds = sorted({r["speed"] for r in rows})
    methods = sorted({r["method"] for r in rows})
    fig, axes = plt.subplots(1, len(methods), figsize=(5.5 * len(methods), 4.2), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, method in zip(axes, methods, strict=True):
        for i, direction in enumerate(directions):
            for j, speed in enumerate(speeds):
                group = [
                    r
                    for r in rows
                    if r["method"] == method and r["direction"] == direction and r["speed"] == speed
                ]
                if not group:
                    continue
                x = i + (j - (len(speeds) - 1) / 2) * 0.18
                values = [100 * r["min_separation_m"] for r in group]
                colours = ["tab:red" if r["avoidable"] == "true" else "tab:gray" for r in group]
                ax.scatter([x] * len(values), values, s=8, c=colours, alpha=0.6)
        ax.axhline(100 * d_min, color="k", lw=0.8, ls="--", label="d_min")
        ax.set_xticks(range(len(directions)), directions, rotation=35, ha="right")
        ax.set_title(f"{method}: true minimum separation (red: avoidable violation)")
        ax.set_ylabel("min separation [cm]")
        ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run_all(
    todo: list,
    methods: tuple[str, ...],
    variant: dict[str, Any],
    jobs: int,
    camera_noise: float | None = None,
    faults: dict[str, dict[str, float]] | None = None,
    tilt: float | None = None,
) -> list[dict]:
    """Every case across ``jobs`` processes, with a progress bar when tqdm is installed."""
    rows: list[dict] = []
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        tqdm = None
    bar = tqdm(total=len(todo), desc="strike suite", file=sys.stderr) if tqdm else None
    with ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:
        for result in pool.map(
            _worker,
            [(c, methods, variant, camera_noise, faults, tilt) for c in todo],
            chunksize=4,
        ):
            rows.extend(result)
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    return rows


def write_csv(rows: list[dict], path: Path) -> None:
    """The contract's columns plus the suite's (direction, aim, speed, fault, second hand, ...)."""
    extra = ("direction", "aim", "speed", "fault", "second_hand", "escape", "reason")
    header = list(METRICS_COLUMNS) + list(extra)
    lines = [",".join(header)]
    for r in rows:
        cells = []
        for c in header:
            v = r[c]
            text = "" if v is None else str(v)
            if isinstance(v, float) and np.isnan(v) and c == "contact_closing_speed":
                text = ""
            cells.append('"' + text.replace('"', "'") + '"' if "," in text else text)
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/strike_suite"))
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--methods", default=",".join(METHODS))
    parser.add_argument(
        "--faults", default=None, help="comma-separated faults (default: every one defined)"
    )
    parser.add_argument(
        "--fault-spec",
        action="append",
        default=[],
        metavar="NAME=JSON",
        help="define a fault: SimConfig changes, e.g. "
        'worse=\'{"latency": 0.1, "position_noise": 0.01}\' (repeatable)',
    )
    parser.add_argument("--speeds", default=",".join(str(s) for s in SPEEDS))
    parser.add_argument("--directions", default=",".join(STRIKE_DIRECTIONS))
    parser.add_argument(
        "--variant",
        action="append",
        default=[],
        metavar="FIELD=JSON",
        help="change a ControllerConfig field of the QP methods (an ablation)",
    )
    parser.add_argument(
        "--seed-list", default=None, help="comma-separated seeds instead of 0..--seeds-1"
    )
    parser.add_argument(
        "--second-hands",
        default="",
        help="two-handed strikes: the second hand's directions, comma-separated, or 'all'",
    )
    parser.add_argument(
        "--camera-noise",
        type=float,
        default=None,
        metavar="M",
        help="the camera's position noise [m] for every fault but noise "
        f"(default {SimConfig().position_noise})",
    )
    parser.add_argument(
        "--tilt",
        type=float,
        default=None,
        metavar="DEG",
        help="the largest tilt of a perturbed strike's direction [deg] (seeds other than 0; "
        "default 10): 30 and more reach between the fixed directions",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        ScenarioOptions(strike_tilt=args.tilt)
    except ConfigError as error:
        parser.error(f"--tilt: {error}")
    faults = dict(FAULTS)
    for item in args.fault_spec:
        name, _, value = item.partition("=")
        try:
            changes = json.loads(value)
        except json.JSONDecodeError as error:
            parser.error(f"--fault-spec {item!r}: not JSON ({error})")
        if not (name and isinstance(changes, dict)):
            parser.error(f"--fault-spec {item!r}: give NAME={{SimConfig field: value, ...}}")
        faults[name] = changes
    chosen = list(faults) if args.faults is None else [f for f in args.faults.split(",") if f]
    try:  # refused here, not in every worker
        for fault in chosen:
            sim_config(fault, args.camera_noise, faults)
    except ValueError as error:
        parser.error(str(error))
    variant = {}
    for item in args.variant:
        name, _, value = item.partition("=")
        variant[name] = json.loads(value)
    methods = tuple(m for m in args.methods.split(",") if m)
    seeds = (
        [int(x) for x in args.seed_list.split(",")] if args.seed_list else list(range(args.seeds))
    )
    todo = cases(
        seeds,
        chosen,
        [float(s) for s in args.speeds.split(",") if s],
        [d for d in args.directions.split(",") if d],
        [d for d in args.second_hands.split(",") if d],
    )
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    rows = run_all(todo, methods, variant, args.jobs, args.camera_noise, faults, args.tilt)
    elapsed = time.perf_counter() - started
    write_csv(rows, args.out / "metrics.csv")
    summary = summarise(rows)
    record = {
        "variant": variant,
        "seeds": seeds,
        "camera_noise": args.camera_noise,
        "tilt": args.tilt,
        "faults": {f: faults[f] for f in chosen},
        "summary": summary,
        "seconds": elapsed,
    }
    (args.out / "summary.json").write_text(json.dumps(record, indent=2) + "\n")
    print(format_table(summary))
    print(f"{len(rows)} episodes in {elapsed:.0f} s; metrics: {args.out / 'metrics.csv'}")
    path = figure(rows, args.out / "strike_suite.png", controller_config(variant).separation.d_min)
    if path:
        print(f"figure: {path}")
    avoidable = [r for r in rows if r["method"] == "qp_psdapf" and r["avoidable"] == "true"]
    for r in avoidable[:40]:
        print(
            f"  avoidable: {r['direction']} {r['aim']} {r['speed']} seed {r['seed']} "
            f"{r['fault']}{' + ' + r['second_hand'] if r['second_hand'] else ''}: "
            f"{100 * r['min_separation_m']:.1f} cm ({r['reason']})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
