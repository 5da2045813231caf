"""The scene the scenarios run in, and the scenery that moves with the episode."""

from __future__ import annotations

import functools
from collections.abc import Callable

import mujoco
import numpy as np
import numpy.typing as npt

from ...robot import TiagoOptions
from ...robot.scenes import load_scene

FloatArray = npt.NDArray[np.float64]


@functools.lru_cache(maxsize=1)
def scenario_model() -> mujoco.MjModel:
    """The table scene the scenarios run in (collision geoms only, cached per process)."""
    return load_scene("table", TiagoOptions(visual_meshes=False))


def follow(
    body: str,
    model: mujoco.MjModel,
    source: Callable[[mujoco.MjData], FloatArray | None],
    offset: FloatArray,
) -> Callable[..., None]:
    """An ``attach`` callback that keeps a mocap body at a point of the physics state.

    Args:
        body: The mocap body moved (a grasped object, say).
        model: The scene.
        source: Where the body goes in a physics state [m], or ``None`` to leave it.
        offset: Added to the source's point [m], shape (3,).

    Returns:
        The callback ``(t, data, goal_index, reached) -> None`` of
        :class:`~qp_psdapf.sim.runner.EpisodeSpec`.
    """
    mocap = int(model.body_mocapid[model.body(body).id])

    def attach(t: float, data: mujoco.MjData, goal_index: int, reached: bool) -> None:
        del t, goal_index, reached
        position = source(data)
        if position is not None:
            data.mocap_pos[mocap] = position + offset

    return attach


__all__ = ["follow", "scenario_model"]
