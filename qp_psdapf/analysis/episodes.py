"""One Monte Carlo episode: a seed's scene with every asked method through it.

An :class:`EpisodeTask` is what a Monte Carlo run hands a worker (a process of the
pool, a Ray task); :func:`run_episode_task` is what the worker runs. Both are plain,
picklable, module-level values, so that any executor can ship them.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from ..qp import ControllerConfig
from ..sim.config import SimConfig, random_faults
from ..sim.scenarios import ScenarioOptions, build_scenario, random_strike_options, scenario_model
from .scoring import run_and_score

__all__ = ["EpisodeTask", "run_episode_task"]


class EpisodeTask(NamedTuple):
    """One episode of a Monte Carlo run: a seed and the methods to run on it.

    Attributes:
        seed: The episode's seed (the scene, the person, the task, the strike).
        scenario: ``"random"`` or ``"strike"``.
        methods: The methods to run, in order (one ``metrics.csv`` row each).
        options: Scenario options (fixed for every episode).
        sim: Simulation settings (default :class:`SimConfig`).
        oracle: Run the evasion oracle on an episode below ``d_min``.
        config: The controller's parameters (default :class:`ControllerConfig`).
    """

    seed: int
    scenario: str
    methods: tuple[str, ...]
    options: ScenarioOptions | None
    sim: SimConfig | None
    oracle: bool
    config: ControllerConfig | None


def run_episode_task(task: EpisodeTask) -> list[dict[str, Any]]:
    """Run every method of ``task`` on its seed's episode.

    Each method gets the episode built afresh from the seed, so a method's row does
    not depend on which other methods ran (a resumed run may run only some).

    Args:
        task: The episode.

    Returns:
        One metrics row per method, in ``task.methods`` order.
    """
    model = scenario_model()
    base = task.sim or SimConfig()
    options = task.options
    if task.scenario == "strike":
        options = random_strike_options(task.seed, options)
        base = random_faults(task.seed, base)
    rows = []
    for name in task.methods:
        spec = build_scenario(task.scenario, task.seed, options)
        _, row, _ = run_and_score(model, spec, name, base, task.oracle, task.config)
        rows.append(row)
    return rows
