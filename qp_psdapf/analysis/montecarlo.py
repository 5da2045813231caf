"""Monte Carlo runs: randomised episodes on a process pool or Ray, every method on each.

:func:`run_montecarlo` writes one ``metrics.csv`` row per episode and method and a
per-method summary (``summary.json``, :func:`~qp_psdapf.analysis.summary.summarise`).
The episodes run on a backend (:mod:`~qp_psdapf.analysis.backend`): local processes
(:class:`~qp_psdapf.analysis.process_backend.ProcessBackend`, the default) or Ray
tasks (:class:`~qp_psdapf.analysis.ray_backend.RayBackend`). Whatever the order they
finish in, the rows are stored sorted by seed then method, so a run's ``metrics.csv``
depends only on its seeds; an interrupted run keeps its finished rows and
``resume=True`` runs only the missing ones (:mod:`~qp_psdapf.analysis.resume`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..core.exceptions import ConfigError
from ..qp import ControllerConfig
from ..sim.config import SimConfig
from ..sim.scenarios import ScenarioOptions
from .backend import BACKENDS, EpisodeBackend
from .episodes import EpisodeTask
from .methods import MONTECARLO_METHODS
from .metrics_csv import write_metrics_csv
from .process_backend import ProcessBackend
from .ray_backend import RayBackend, check_reachable, import_ray
from .records import clear_previous_run, copy_config_file, provenance, write_json
from .resume import resumed_rows
from .summary import summarise

__all__ = ["FLUSH_PERIOD", "RUN_FILES", "run_montecarlo"]

#: Rows so far are written to ``metrics.csv`` at most this often while a run goes on [s].
FLUSH_PERIOD = 2.0

#: The files a run writes in its folder (a new run clears an earlier one's).
RUN_FILES = ("metrics.csv", "summary.json", "run.json", "montecarlo.png")

#: The temporary files an atomic write killed half way may leave (cleared too).
STALE_PATTERNS = tuple(f".{name}.*.tmp" for name in RUN_FILES)

Progress = Callable[[int, int], None]


def run_montecarlo(
    episodes: int,
    out: str | Path,
    *,
    jobs: int | None = None,
    methods: Sequence[str] = MONTECARLO_METHODS,
    first_seed: int = 0,
    options: ScenarioOptions | None = None,
    sim: SimConfig | None = None,
    progress: Progress | None = None,
    scenario: str = "random",
    oracle: bool = True,
    config: ControllerConfig | None = None,
    backend: str = "process",
    address: str | None = None,
    resume: bool = False,
    config_file: str | Path | None = None,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], Path]:
    """Randomised episodes on ``jobs`` workers; one row per episode and method.

    ``run.json`` is written before the first episode, the finished rows go to
    ``metrics.csv`` as the run goes on (at most every :data:`FLUSH_PERIOD`, and at
    once on an interruption), and at the end ``metrics.csv`` holds every row sorted
    by seed then method (in ``methods`` order) and ``summary.json`` the summary.

    Args:
        episodes: Number of episodes (seeds ``first_seed`` ...).
        out: Output folder.
        jobs: Workers: processes, or the CPUs of the local Ray (default: the cores).
        methods: Method names.
        first_seed: Seed of the first episode.
        options: Scenario options (fixed for every episode).
        sim: Simulation settings.
        progress: Called with ``(done, total)`` episodes after each one finishes
            (``done`` counts the episodes a resumed run kept; it is also called
            once before the first new one when there are some).
        scenario: ``"random"`` (a random person and task) or ``"strike"`` (a random
            strike: direction, aim, speed 0.5–2.0 m/s and one perception fault
            drawn per seed, :func:`~qp_psdapf.sim.scenarios.random_strike_options`,
            :func:`~qp_psdapf.sim.config.random_faults`).
        oracle: Run the evasion oracle on episodes below ``d_min``.
        config: The controller's parameters (default :class:`ControllerConfig`), with
            the run's ``d_min``.
        backend: ``"process"`` (a local process pool) or ``"ray"`` (Ray tasks; needs
            ``pip install 'qp-psdapf[cluster]'``).
        address: With ``backend="ray"``: an existing Ray cluster's address
            (``None``: start a local Ray for the run).
        resume: Carry on the run in ``out``: keep its finished rows and run only
            the missing episodes (``out`` must hold the same run, or none).
            Otherwise an earlier run's files in ``out`` are removed first.
        config_file: The ``--config`` TOML file the run was given: copied into
            ``out`` as ``config.toml``, its path recorded in ``run.json``.

    Returns:
        ``(rows, summary, metrics_csv)``; ``summary.json`` is written beside
        ``metrics.csv``.

    Raises:
        ConfigError: An unknown scenario or backend, no episode, fewer than one
            job, an address without Ray, or ``resume`` on a folder holding a
            different run (the message says what differs).
        MissingDependencyError: ``backend="ray"`` without Ray installed.
        KeyboardInterrupt: The run was interrupted; its finished rows are in
            ``metrics.csv`` (``resume=True`` carries on).
    """
    _check(episodes, scenario, backend, address, jobs)
    jobs = jobs or os.cpu_count() or 1
    out = Path(out)
    methods = tuple(methods)
    record = {
        "scenario": scenario,
        "episodes": episodes,
        "first_seed": first_seed,
        "methods": list(methods),
        "options": None if options is None else options.to_dict(),
        "perception": (sim or SimConfig()).faults(),
        "oracle": oracle,
        "backend": backend,
        **provenance(config, sim, config_file),
    }
    seeds = range(first_seed, first_seed + episodes)
    kept = resumed_rows(out, record, [(s, m) for s in seeds for m in methods]) if resume else []
    copy_config_file(out, config_file)
    clear_previous_run(out, () if resume else RUN_FILES, STALE_PATTERNS)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "run.json", record)
    csv = out / "metrics.csv"
    order = _order(methods)
    if resume:
        _write_sorted(kept, csv, order)
    tasks = _missing_tasks(kept, seeds, methods, scenario, options, sim, oracle, config)
    rows = list(kept)
    if tasks:
        done = episodes - len(tasks)
        if done and progress is not None:
            progress(done, episodes)
        runner = _open_backend(backend, jobs, address)
        rows += _run_episodes(runner, tasks, csv, order, progress, (done, episodes), kept)
    metrics_csv = _write_sorted(rows, csv, order)
    summary = summarise(rows)
    write_json(out / "summary.json", summary)
    return rows, summary, metrics_csv


def _check(
    episodes: int, scenario: str, backend: str, address: str | None, jobs: int | None
) -> None:
    """ConfigError (MissingDependencyError for Ray) before anything is touched."""
    if scenario not in ("random", "strike"):
        raise ConfigError(f"montecarlo scenario must be 'random' or 'strike', got {scenario!r}")
    if episodes < 1:
        raise ConfigError("montecarlo needs at least one episode")
    if jobs is not None and jobs < 1:
        raise ConfigError("--jobs must be >= 1")
    if backend not in BACKENDS:
        raise ConfigError(f"montecarlo backend must be one of {BACKENDS}, got {backend!r}")
    if address is not None and backend != "ray":
        raise ConfigError("--address is a Ray cluster's: it needs --backend ray")
    if backend == "ray":
        import_ray()  # MissingDependencyError, with the command that installs it
        if address is not None:
            check_reachable(address)  # nobody there: said now, not after a minute


def _open_backend(backend: str, jobs: int, address: str | None) -> EpisodeBackend:
    if backend == "ray":
        return RayBackend(jobs, address)
    return ProcessBackend(jobs)


def _order(methods: Sequence[str]) -> Callable[[dict[str, Any]], tuple[int, int]]:
    """The sort key of the rows: seed, then the method's place in ``methods``."""
    place = {name: i for i, name in enumerate(methods)}
    return lambda row: (int(row["seed"]), place.get(str(row["method"]), len(place)))


def _missing_tasks(
    kept: list[dict[str, Any]],
    seeds: range,
    methods: tuple[str, ...],
    scenario: str,
    options: ScenarioOptions | None,
    sim: SimConfig | None,
    oracle: bool,
    config: ControllerConfig | None,
) -> list[EpisodeTask]:
    """One task per seed with a method still to run (only those methods)."""
    have = {(int(r["seed"]), str(r["method"])) for r in kept}
    tasks = []
    for seed in seeds:
        missing = tuple(m for m in methods if (seed, m) not in have)
        if missing:
            tasks.append(EpisodeTask(seed, scenario, missing, options, sim, oracle, config))
    return tasks


def _write_sorted(
    rows: list[dict[str, Any]], path: Path, order: Callable[[dict[str, Any]], tuple[int, int]]
) -> Path:
    rows.sort(key=order)
    return Path(write_metrics_csv(rows, path))


def _run_episodes(
    runner: EpisodeBackend,
    tasks: list[EpisodeTask],
    csv: Path,
    order: Callable[[dict[str, Any]], tuple[int, int]],
    progress: Progress | None,
    count: tuple[int, int],
    kept: list[dict[str, Any]],
) -> list[dict[str, Any]]:
    """The tasks' rows, as episodes finish; ``csv`` holds ``kept`` and the finished ones.

    ``count`` is ``(done, total)`` episodes before the first task. An interruption
    (Ctrl-C) cancels what has not finished, writes what has to ``csv`` at once,
    and is raised again.
    """
    rows: list[dict[str, Any]] = []
    flushed = time.monotonic()
    done, total = count
    with runner:
        try:
            runner.submit(tasks)
            for result in runner.completed():
                rows.extend(result)
                done += 1
                if progress is not None:
                    progress(done, total)
                if time.monotonic() - flushed >= FLUSH_PERIOD:
                    _write_sorted([*kept, *rows], csv, order)
                    flushed = time.monotonic()
        except BaseException:
            runner.cancel()
            if rows:
                _write_sorted([*kept, *rows], csv, order)  # what finished is kept
            raise
    return rows
