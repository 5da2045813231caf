"""Comparisons and Monte Carlo runs: every method on the same episodes, measured alike.

:func:`run_comparison` runs each method on one scenario and seed and writes, into
an output folder (every file written atomically):

* ``metrics.csv``: one row per method, the contract's columns
  (:data:`qp_psdapf.metrics.METRICS_COLUMNS`);
* ``logs/<method>.npz``: the episode logs (:class:`~qp_psdapf.sim.log.EpisodeLog`);
* ``figures/``: 3-D trajectories, the paper's panels per method, separation vs time.

:func:`run_montecarlo` runs randomised ``random`` episodes across processes and
writes one row per episode and method, plus a per-method summary.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from .. import metrics as mt
from ..core.atomic import write_text
from ..core.exceptions import ConfigError
from ..qp import ControllerConfig
from ..safety.oracle import EvasionOracle, OracleVerdict
from .log import EpisodeLog
from .methods import METHOD_NAMES, make_method
from .runner import EpisodeSpec, SimConfig, random_faults, run_episode
from .scenarios import ScenarioOptions, build_scenario, random_strike_options, scenario_model

DEFAULT_METHODS: tuple[str, ...] = ("apf", "sdapf", "psdapf", "qp_psdapf", "mink_ca")
MONTECARLO_METHODS: tuple[str, ...] = ("qp_psdapf", "mink_ca")


def parse_methods(
    text: str | Sequence[str] | None, default: Sequence[str] = DEFAULT_METHODS
) -> list[str]:
    """Method names from a comma-separated list (or a sequence); checked against the known ones."""
    if text is None:
        return list(default)
    names = [m.strip() for m in (text.split(",") if isinstance(text, str) else text) if m.strip()]
    if not names:
        raise ConfigError("no method given")
    unknown = [m for m in names if m not in METHOD_NAMES]
    if unknown:
        raise ConfigError(
            f"unknown method(s) {', '.join(unknown)}; known: {', '.join(METHOD_NAMES)}"
        )
    return list(dict.fromkeys(names))


@dataclass(frozen=True)
class ComparisonResult:
    """What :func:`run_comparison` produced.

    Attributes:
        out: The output folder.
        rows: One metrics row per method (dicts with the contract's columns).
        logs: The episode logs, by method.
        metrics_csv: Path of ``metrics.csv``.
        figures: Paths of the figures written (empty when matplotlib is missing).
    """

    out: Path
    rows: list[dict[str, Any]]
    logs: dict[str, EpisodeLog]
    metrics_csv: Path
    figures: list[Path]


def run_comparison(
    scenario: str,
    out: str | Path,
    *,
    seed: int = 0,
    methods: Sequence[str] = DEFAULT_METHODS,
    options: ScenarioOptions | None = None,
    sim: SimConfig | None = None,
    figures: bool = True,
    progress: Callable[[str], None] | None = None,
    oracle: bool = True,
    config: ControllerConfig | None = None,
) -> ComparisonResult:
    """Run every method on one scenario and seed; write metrics, logs and figures.

    Args:
        scenario: ``facial``, ``head_turn``, ``pick_place``, ``replay`` or ``random``.
        out: Output folder (created).
        seed: Random seed (the person, the face stream, the perception noise).
        methods: Method names (:data:`~qp_psdapf.sim.methods.METHOD_NAMES`).
        options: Scenario options (face CSV, hand data, hand speed, duration).
        sim: Simulation settings.
        figures: Draw the figures (needs matplotlib).
        progress: Called with each method's name before it runs.
        oracle: Run the evasion oracle on episodes that went below ``d_min``
            (``avoidable`` column; ``unknown`` without it).
        config: The controller's parameters (default :class:`ControllerConfig`); its
            ``separation`` gives every method, the scores and the figures ``d_min``.
    """
    out = Path(out)
    (out / "logs").mkdir(parents=True, exist_ok=True)
    model = scenario_model()
    logs: dict[str, EpisodeLog] = {}
    rows = []
    verdicts: dict[str, dict[str, Any]] = {}
    for name in methods:
        if progress is not None:
            progress(name)
        spec = build_scenario(scenario, seed, options)
        log, row, verdict = run_and_score(model, spec, name, sim, oracle, config)
        log.save(out / "logs" / f"{name}.npz")
        logs[name] = log
        rows.append(row)
        if verdict is not None:
            verdicts[name] = verdict_record(verdict)
    metrics_csv = mt.write_metrics_csv(rows, out / "metrics.csv")
    written: list[Path] = []
    if figures:
        written = _figures(list(logs.values()), out / "figures")
    _write_json(
        out / "run.json",
        {
            "scenario": scenario,
            "seed": seed,
            "methods": list(methods),
            "options": None if options is None else options.to_dict(),
            "perception": (sim or SimConfig()).faults(),
            "oracle": verdicts,
        },
    )
    return ComparisonResult(out, rows, logs, Path(metrics_csv), written)


def _figures(logs: list[EpisodeLog], folder: Path) -> list[Path]:
    try:
        from .. import plots
    except ImportError:  # pragma: no cover - matplotlib is optional
        return []
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    try:
        paths.append(plots.plot_trajectories_3d(logs, folder / "trajectories_3d.png"))
        paths.append(plots.plot_separation(logs, folder / "separation.png"))
        for log in logs:
            paths.append(plots.plot_paper_panels(log, folder / f"panels_{log.meta['method']}.png"))
    except ImportError:
        return paths
    return [Path(p) for p in paths]


def run_and_score(
    model: mujoco.MjModel,
    spec: EpisodeSpec,
    method: str,
    sim: SimConfig | None = None,
    oracle: bool = True,
    config: ControllerConfig | None = None,
) -> tuple[EpisodeLog, dict[str, Any], OracleVerdict | None]:
    """Run one method through one episode; its metrics row and the oracle's verdict.

    The oracle runs only when the separation went below ``d_min`` (and ``oracle``);
    ``config`` configures the QP methods (default :class:`ControllerConfig`).
    """
    cfg = sim or SimConfig()
    log = run_episode(model, spec, make_method(model, method, cfg.control_dt, config), cfg)
    verdict = None
    if oracle and bool(np.any(log.separation < float(log.meta["d_min"]))):
        verdict = _oracle(model).evaluate(log)
    avoidable: bool | str | None = "unknown" if verdict is None else verdict.avoidable
    return log, mt.episode_metrics(log, avoidable), verdict


def verdict_record(verdict: OracleVerdict) -> dict[str, Any]:
    """The oracle's verdict as JSON-friendly values (for ``run.json``)."""
    return {
        "avoidable": verdict.avoidable,
        "escape": verdict.escape,
        "fire_time": verdict.fire_time,
        "events": verdict.events,
        "reason": verdict.reason,
    }


_ORACLES: dict[int, EvasionOracle] = {}


def _oracle(model: mujoco.MjModel) -> EvasionOracle:
    """One oracle per model and process (building it solves the safe poses' IK)."""
    key = id(model)
    if key not in _ORACLES:
        _ORACLES[key] = EvasionOracle(model)
    return _ORACLES[key]


def _montecarlo_episode(
    args: tuple[
        int,
        str,
        tuple[str, ...],
        ScenarioOptions | None,
        SimConfig | None,
        bool,
        ControllerConfig | None,
    ],
) -> list[dict[str, Any]]:
    seed, scenario, methods, options, sim, oracle, config = args
    model = scenario_model()
    base = sim or SimConfig()
    if scenario == "strike":
        options = random_strike_options(seed, options)
        base = random_faults(seed, base)
    rows = []
    for name in methods:
        spec = build_scenario(scenario, seed, options)
        _, row, _ = run_and_score(model, spec, name, base, oracle, config)
        rows.append(row)
    return rows


def run_montecarlo(
    episodes: int,
    out: str | Path,
    *,
    jobs: int | None = None,
    methods: Sequence[str] = MONTECARLO_METHODS,
    first_seed: int = 0,
    options: ScenarioOptions | None = None,
    sim: SimConfig | None = None,
    progress: Callable[[int, int], None] | None = None,
    scenario: str = "random",
    oracle: bool = True,
    config: ControllerConfig | None = None,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], Path]:
    """Randomised episodes, ``jobs`` processes; one row per episode and method.

    Args:
        episodes: Number of episodes (seeds ``first_seed`` ...).
        out: Output folder.
        jobs: Worker processes (default: the cores).
        methods: Method names.
        first_seed: Seed of the first episode.
        options: Scenario options (fixed for every episode).
        sim: Simulation settings.
        progress: Called with ``(done, total)`` after each episode.
        scenario: ``"random"`` (a random person and task) or ``"strike"`` (a random
            strike: direction, aim, speed 0.5–2.0 m/s and one perception fault
            drawn per seed, :func:`~qp_psdapf.sim.strike.random_strike_options`,
            :func:`~qp_psdapf.sim.strike.random_faults`).
        oracle: Run the evasion oracle on episodes below ``d_min``.
        config: The controller's parameters (default :class:`ControllerConfig`), with
            the run's ``d_min``.

    Returns:
        ``(rows, summary, metrics_csv)``; ``summary.json`` is written beside
        ``metrics.csv``.
    """
    if scenario not in ("random", "strike"):
        raise ConfigError(f"montecarlo scenario must be 'random' or 'strike', got {scenario!r}")
    if episodes < 1:
        raise ConfigError("montecarlo needs at least one episode")
    jobs = jobs or os.cpu_count() or 1
    if jobs < 1:
        raise ConfigError("--jobs must be >= 1")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tasks = [
        (first_seed + i, scenario, tuple(methods), options, sim, oracle, config)
        for i in range(episodes)
    ]
    rows: list[dict[str, Any]] = []
    done = 0
    if jobs == 1:
        for task in tasks:
            rows.extend(_montecarlo_episode(task))
            done += 1
            if progress is not None:
                progress(done, episodes)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for result in pool.map(
                _montecarlo_episode, tasks, chunksize=max(1, episodes // (8 * jobs))
            ):
                rows.extend(result)
                done += 1
                if progress is not None:
                    progress(done, episodes)
    rows.sort(key=lambda r: (int(r["seed"]), str(r["method"])))
    metrics_csv = Path(mt.write_metrics_csv(rows, out / "metrics.csv"))
    summary = mt.summarise(rows)
    _write_json(out / "summary.json", summary)
    return rows, summary, metrics_csv


def _write_json(path: Path, value: Any) -> None:
    write_text(path, json.dumps(value, indent=2, default=str) + "\n")
