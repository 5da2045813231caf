"""The scenarios by name."""

from __future__ import annotations

from collections.abc import Callable

from ...core.exceptions import ConfigError
from ..runner import EpisodeSpec
from .adversarial import strike
from .options import ScenarioOptions
from .paper import facial, head_turn, pick_place
from .random_task import random
from .replay import replay

BUILDERS: dict[str, Callable[[int, ScenarioOptions | None], EpisodeSpec]] = {
    "facial": facial,
    "head_turn": head_turn,
    "pick_place": pick_place,
    "replay": replay,
    "random": random,
    "strike": strike,
}
"""Each scenario's builder ``(seed, options) -> EpisodeSpec``."""

SCENARIO_NAMES: tuple[str, ...] = tuple(BUILDERS)
"""The scenarios' names, in the order of the paper, then its variants."""


def build_scenario(name: str, seed: int = 0, options: ScenarioOptions | None = None) -> EpisodeSpec:
    """The episode of scenario ``name`` for ``seed``.

    Args:
        name: One of :data:`SCENARIO_NAMES`.
        seed: The episode's seed (the person, the face and the noise draw from it).
        options: Command-line choices (default ``ScenarioOptions()``).

    Returns:
        The episode.

    Raises:
        ConfigError: Unknown scenario, or a replay without its data.
    """
    if name not in BUILDERS:
        raise ConfigError(f"unknown scenario {name!r}; known: {', '.join(SCENARIO_NAMES)}")
    return BUILDERS[name](seed, options)


__all__ = ["BUILDERS", "SCENARIO_NAMES", "build_scenario"]
