"""One method through one episode: its log, its ``metrics.csv`` row and the oracle's verdict."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from ..qp import ControllerConfig
from ..safety.oracle import EvasionOracle, OracleVerdict
from ..sim.config import SimConfig
from ..sim.log import EpisodeLog
from ..sim.methods import make_method
from ..sim.runner import EpisodeSpec, run_episode
from .metrics.episode import episode_metrics

__all__ = ["run_and_score"]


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

    Args:
        model: The scene (:func:`~qp_psdapf.sim.scenarios.scenario_model`).
        spec: The episode (:func:`~qp_psdapf.sim.scenarios.build_scenario`).
        method: The method's name (:data:`~qp_psdapf.sim.methods.METHOD_NAMES`).
        sim: Simulation settings (default :class:`SimConfig`).
        oracle: Run the evasion oracle on an episode that went below ``d_min``.
        config: The controller's parameters; its ``separation`` gives ``d_min`` [m].

    Returns:
        ``(log, row, verdict)``; ``verdict`` is ``None`` when the oracle did not run.
    """
    cfg = sim or SimConfig()
    log = run_episode(model, spec, make_method(model, method, cfg.control_dt, config), cfg)
    verdict = None
    if oracle and bool(np.any(log.separation < float(log.meta["d_min"]))):
        verdict = _oracle(model).evaluate(log)
    avoidable: bool | str | None = "unknown" if verdict is None else verdict.avoidable
    return log, episode_metrics(log, avoidable), verdict


_ORACLES: dict[int, EvasionOracle] = {}


def _oracle(model: mujoco.MjModel) -> EvasionOracle:
    """One oracle per model and process (building it solves the safe poses' IK)."""
    key = id(model)
    if key not in _ORACLES:
        _ORACLES[key] = EvasionOracle(model)
    return _ORACLES[key]
