"""Monte Carlo runs: randomised episodes across processes, every method on each.

:func:`run_montecarlo` writes one ``metrics.csv`` row per episode and method and a
per-method summary (``summary.json``, :func:`~qp_psdapf.analysis.summary.summarise`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from ..core.exceptions import ConfigError
from ..qp import ControllerConfig
from ..sim.config import SimConfig, random_faults
from ..sim.scenarios import ScenarioOptions, build_scenario, random_strike_options, scenario_model
from .methods import MONTECARLO_METHODS
from .metrics_csv import write_metrics_csv
from .records import clear_previous_run, provenance, write_json
from .scoring import run_and_score
from .summary import summarise

__all__ = ["run_montecarlo"]

#: Rows so far are written to ``metrics.csv`` at most this often while a run goes on [s].
FLUSH_PERIOD = 2.0

_Task = tuple[
    int,
    str,
    tuple[str, ...],
    ScenarioOptions | None,
    SimConfig | None,
    bool,
    ControllerConfig | None,
]
"""One episode of a run: seed, scenario, methods, options, sim, oracle, config."""


def _montecarlo_episode(args: _Task) -> list[dict[str, Any]]:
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
            drawn per seed, :func:`~qp_psdapf.sim.scenarios.random_strike_options`,
            :func:`~qp_psdapf.sim.config.random_faults`).
        oracle: Run the evasion oracle on episodes below ``d_min``.
        config: The controller's parameters (default :class:`ControllerConfig`), with
            the run's ``d_min``.

    Returns:
        ``(rows, summary, metrics_csv)``; ``summary.json`` is written beside
        ``metrics.csv``.

    Raises:
        ConfigError: An unknown scenario, no episode, or fewer than one job.
    """
    if scenario not in ("random", "strike"):
        raise ConfigError(f"montecarlo scenario must be 'random' or 'strike', got {scenario!r}")
    if episodes < 1:
        raise ConfigError("montecarlo needs at least one episode")
    jobs = jobs or os.cpu_count() or 1
    if jobs < 1:
        raise ConfigError("--jobs must be >= 1")
    out = Path(out)
    clear_previous_run(out, ("metrics.csv", "summary.json", "run.json", "montecarlo.png"), ())
    out.mkdir(parents=True, exist_ok=True)
    tasks: list[_Task] = [
        (first_seed + i, scenario, tuple(methods), options, sim, oracle, config)
        for i in range(episodes)
    ]
    rows = _run_episodes(tasks, jobs, out / "metrics.csv", progress)
    metrics_csv = _write_sorted(rows, out / "metrics.csv")
    summary = summarise(rows)
    write_json(out / "summary.json", summary)
    write_json(
        out / "run.json",
        {
            "scenario": scenario,
            "episodes": episodes,
            "first_seed": first_seed,
            "methods": list(methods),
            "options": None if options is None else options.to_dict(),
            "perception": (sim or SimConfig()).faults(),
            **provenance(config),
        },
    )
    return rows, summary, metrics_csv


def _write_sorted(rows: list[dict[str, Any]], path: Path) -> Path:
    rows.sort(key=lambda r: (int(r["seed"]), str(r["method"])))
    return Path(write_metrics_csv(rows, path))


def _run_episodes(
    tasks: list[_Task],
    jobs: int,
    csv: Path,
    progress: Callable[[int, int], None] | None,
) -> list[dict[str, Any]]:
    """Every task's rows, as episodes finish; ``csv`` holds the finished ones as it goes.

    An interruption (Ctrl-C) cancels what has not started, keeps what has finished
    in ``csv``, and is raised again.
    """
    rows: list[dict[str, Any]] = []
    flushed = time.monotonic()
    episodes = 0

    def finished(result: list[dict[str, Any]]) -> None:
        nonlocal flushed, episodes
        rows.extend(result)
        episodes += 1
        if progress is not None:
            progress(episodes, len(tasks))
        if time.monotonic() - flushed >= FLUSH_PERIOD:
            _write_sorted(rows, csv)
            flushed = time.monotonic()

    try:
        if jobs == 1:
            for task in tasks:
                finished(_montecarlo_episode(task))
            return rows
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            pending: set[Future[list[dict[str, Any]]]] = {
                pool.submit(_montecarlo_episode, task) for task in tasks
            }
            try:
                while pending:
                    done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                    for future in done:
                        finished(future.result())
            except BaseException:
                for future in pending:
                    future.cancel()
                pool.shutdown(wait=False, cancel_futures=True)
                raise
        return rows
    except BaseException:
        if rows:
            _write_sorted(rows, csv)  # what finished is kept
        raise
