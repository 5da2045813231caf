"""Comparisons: every method on the same episode, measured alike.

:func:`run_comparison` runs each method on one scenario and seed and writes, into
an output folder (every file written atomically):

* ``metrics.csv``: one row per method, the contract's columns
  (:data:`~qp_psdapf.analysis.metrics_csv.METRICS_COLUMNS`);
* ``logs/<method>.npz``: the episode logs (:class:`~qp_psdapf.sim.log.EpisodeLog`);
* ``figures/``: 3-D trajectories, the paper's panels per method, separation vs time;
* ``videos/<method>.mp4``: with ``video``, each episode as a video
  (:mod:`~qp_psdapf.analysis.video`; needs ``qp-psdapf[video]``);
* ``run.json``: what was run, the perception faults, the oracle's verdicts, and what
  produced it (the package's version and commit, the libraries' versions, the
  controller's configuration: :func:`~qp_psdapf.analysis.records.provenance`);
* ``config.toml``: a copy of the ``--config`` file the run was given, if any.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..qp import ControllerConfig
from ..sim.config import SimConfig
from ..sim.log import EpisodeLog
from ..sim.scenarios import ScenarioOptions, build_scenario, scenario_model
from .methods import DEFAULT_METHODS
from .metrics_csv import write_metrics_csv
from .plots import plot_paper_panels, plot_separation, plot_trajectories_3d
from .records import (
    clear_previous_run,
    copy_config_file,
    provenance,
    verdict_record,
    write_json,
)
from .scoring import run_and_score
from .video import VideoSettings, frame_count, imageio_module, write_videos

__all__ = ["ComparisonResult", "comparison_figures", "run_comparison"]


@dataclass(frozen=True)
class ComparisonResult:
    """What :func:`run_comparison` produced.

    Attributes:
        out: The output folder.
        rows: One metrics row per method (dicts with the contract's columns).
        logs: The episode logs, by method.
        metrics_csv: Path of ``metrics.csv``.
        figures: Paths of the figures written (empty when matplotlib is missing).
        videos: Paths of the videos written (empty unless asked for).
    """

    out: Path
    rows: list[dict[str, Any]]
    logs: dict[str, EpisodeLog]
    metrics_csv: Path
    figures: list[Path]
    videos: list[Path] = field(default_factory=list)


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
    config_file: str | Path | None = None,
    video: bool = False,
    video_progress: Callable[[int, int], None] | None = None,
) -> ComparisonResult:
    """Run every method on one scenario and seed; write metrics, logs and figures.

    Args:
        scenario: ``facial``, ``head_turn``, ``pick_place``, ``replay`` or ``random``.
        out: Output folder (created); an earlier run's metrics, logs, figures and
            ``run.json`` there are removed first.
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
        config_file: The ``--config`` TOML file the run was given: copied into
            ``out`` as ``config.toml``, its path recorded in ``run.json``.
        video: Also write ``videos/<method>.mp4``, after the logs and ``run.json``
            (imageio is checked before the episodes run).
        video_progress: Called with ``(frames drawn, frames in all the videos)`` as
            each video frame is drawn (videos take seconds to minutes).

    Returns:
        The rows, the logs and the paths written.
    """
    out = Path(out)
    if video:
        imageio_module()  # a missing dependency fails now, not after the episodes
    copy_config_file(out, config_file)
    clear_previous_run(
        out, ("metrics.csv", "run.json"), ("logs/*.npz", "figures/*.png", "videos/*.mp4")
    )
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
    metrics_csv = write_metrics_csv(rows, out / "metrics.csv")
    written: list[Path] = []
    if figures:
        written = comparison_figures(list(logs.values()), out / "figures")
    write_json(
        out / "run.json",
        {
            "scenario": scenario,
            "seed": seed,
            "methods": list(methods),
            "options": None if options is None else options.to_dict(),
            "perception": (sim or SimConfig()).faults(),
            "oracle": verdicts,
            **provenance(config, sim, config_file),
        },
    )
    videos: list[Path] = []
    if video:
        jobs = [(log, out / "videos" / f"{name}.mp4") for name, log in logs.items()]
        total = sum(frame_count(log.t, VideoSettings().fps) for log in logs.values())
        drawn = [0]

        def frame_drawn(_index: int) -> None:
            drawn[0] += 1
            if video_progress is not None:
                video_progress(drawn[0], total)

        videos = [result.path for result in write_videos(jobs, progress=frame_drawn)]
    return ComparisonResult(out, rows, logs, Path(metrics_csv), written, videos)


def comparison_figures(logs: list[EpisodeLog], folder: Path) -> list[Path]:
    """The figures of a comparison: 3-D trajectories, separation, each method's panels.

    ``d_min`` comes from each log's ``meta["d_min"]`` (the run's separation).

    Args:
        logs: The episodes, one per method, on one scenario and seed.
        folder: Where the PNG files go (created).

    Returns:
        The paths written; those before the first failure when matplotlib is missing
        (none).
    """
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    try:
        paths.append(plot_trajectories_3d(logs, folder / "trajectories_3d.png"))
        paths.append(plot_separation(logs, folder / "separation.png"))
        for log in logs:
            paths.append(plot_paper_panels(log, folder / f"panels_{log.meta['method']}.png"))
    except ImportError:  # matplotlib is optional (MissingDependencyError)
        return paths
    return [Path(p) for p in paths]
