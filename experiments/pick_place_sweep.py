"""Pick and place as the paper ran it, over seeds and hand speeds (paper Figs. 5-6).

The person moves the cup to their left while TIAGo places the stapler at their right,
over the same part of the table. Seed 0 is the scripted run of the paper's figures;
every other seed draws when the person looks and carries, how far they turn and where
the cup is (``qp_psdapf.sim.scenarios.paper.pick_place``). The paper's claim: P-SDAPF
moves more smoothly than SDAPF (fewer sharp turns) and without fall-backs (progress
reversals). ``qp_psdapf`` runs with the paper's psychological rule (``psych="paper"``).

    python experiments/pick_place_sweep.py --seeds 20 --speeds 0.4,0.6,0.9

Writes results/pick_place_sweep/{metrics.csv,rows.json,summary.json,pick_place_sweep.png}
(``--replot`` redraws the figure from rows.json).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from _common import RESULTS, print_rows

from qp_psdapf.analysis import run_and_score, write_metrics_csv
from qp_psdapf.cli import progress_bar
from qp_psdapf.qp import ControllerConfig
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model

METHODS = ("sdapf", "psdapf", "qp_psdapf", "qp_no_prediction")
PAPER = ControllerConfig(psych="paper")


def run_case(case: tuple[int, float]) -> list[dict[str, Any]]:
    """Every method on one seed and hand speed."""
    seed, speed = case
    model = scenario_model()
    rows = []
    for method in METHODS:
        spec = build_scenario("pick_place", seed, ScenarioOptions(hand_speed=speed))
        _, row, _ = run_and_score(model, spec, method, oracle=False, config=PAPER)
        row["hand_speed"] = speed
        rows.append(row)
    return rows


def summarise(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per method and hand speed: success, sharp turns and fall-backs (median, mean, max)."""
    out = []
    for speed in sorted({r["hand_speed"] for r in rows}):
        for method in METHODS:
            group = [r for r in rows if r["method"] == method and r["hand_speed"] == speed]
            turns = np.array([r["sharp_turns"] for r in group], dtype=float)
            backs = np.array([r["fall_backs"] for r in group], dtype=float)
            out.append(
                {
                    "method": method,
                    "hand_speed": speed,
                    "episodes": len(group),
                    "success": float(np.mean([bool(r["success"]) for r in group])),
                    "sharp_turns_median": float(np.median(turns)),
                    "sharp_turns_mean": float(turns.mean()),
                    "fall_backs_median": float(np.median(backs)),
                    "fall_backs_mean": float(backs.mean()),
                    "fall_backs_max": float(backs.max()),
                    "episodes_with_fall_back": int((backs > 0).sum()),
                    "min_separation_m": float(min(r["min_separation_m"] for r in group)),
                }
            )
    return out


def figure(rows: list[dict[str, Any]], path: Path) -> Path | None:
    """Sharp turns and fall-backs per method, one box per hand speed."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    speeds = sorted({r["hand_speed"] for r in rows})
    fig, (turns_ax, backs_ax) = plt.subplots(1, 2, figsize=(12, 4.5))
    colours = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    width = len(METHODS) + 1
    for m, (method, colour) in enumerate(zip(METHODS, colours, strict=True)):
        group = [
            [r for r in rows if r["method"] == method and r["hand_speed"] == s] for s in speeds
        ]
        positions = [i * width + m for i in range(len(speeds))]
        box = turns_ax.boxplot(
            [[r["sharp_turns"] for r in g] for g in group],
            positions=positions,
            widths=0.8,
            patch_artist=True,
        )
        for patch in box["boxes"]:
            patch.set_facecolor(colour)
            patch.set_alpha(0.5)
        turns_ax.plot([], [], color=colour, lw=8, alpha=0.5, label=method)
        backs_ax.bar(
            positions,
            [sum(r["fall_backs"] > 0 for r in g) for g in group],
            width=0.8,
            color=colour,
            alpha=0.7,
            label=method,
        )
    centres = [i * width + (len(METHODS) - 1) / 2 for i in range(len(speeds))]
    for ax, label in ((turns_ax, "sharp turns (> 45°) per episode"),
                      (backs_ax, "episodes with a fall-back")):  # fmt: skip
        ax.set_xticks(centres, [f"hand {s:g} m/s" for s in speeds])
        ax.set_ylabel(label)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize=9)
    n = len({r["seed"] for r in rows})
    fig.suptitle(f"Pick and place, {n} seeds per hand speed (paper Figs. 5-6)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="seeds 0 .. N-1 (default 20)")
    parser.add_argument("--speeds", default="0.4,0.6,0.9", help="peak hand speeds [m/s]")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=RESULTS / "pick_place_sweep")
    parser.add_argument(
        "--replot", action="store_true", help="only redraw the figure from OUT/metrics.csv"
    )
    args = parser.parse_args()
    if args.replot:
        rows = json.loads((args.out / "rows.json").read_text())
        print(figure(rows, args.out / "pick_place_sweep.png"))
        return 0
    speeds = [float(s) for s in args.speeds.split(",")]
    cases = [(seed, speed) for speed in speeds for seed in range(args.seeds)]
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    rows: list[dict[str, Any]] = []
    with progress_bar(len(cases), "pick_place") as bar, ProcessPoolExecutor(args.jobs) as pool:
        for result in pool.map(run_case, cases):
            rows.extend(result)
            bar.update(1)
    write_metrics_csv(rows, args.out / "metrics.csv")
    (args.out / "rows.json").write_text(json.dumps(rows, default=float) + "\n")
    summary = summarise(rows)
    elapsed = time.perf_counter() - started
    record = {"seeds": args.seeds, "speeds": speeds, "summary": summary, "seconds": elapsed}
    (args.out / "summary.json").write_text(json.dumps(record, indent=2) + "\n")
    print_rows(summary, list(summary[0]))
    print(f"{len(rows)} episodes in {elapsed:.0f} s; metrics: {args.out / 'metrics.csv'}")
    path = figure(rows, args.out / "pick_place_sweep.png")
    if path:
        print(f"figure: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
