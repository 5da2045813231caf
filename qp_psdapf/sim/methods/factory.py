"""The compared methods by name."""

from __future__ import annotations

import mujoco

from ...core.exceptions import ConfigError
from ...qp import ControllerConfig
from .base import METHOD_NAMES, MINK_METHODS, PLANNER_METHODS, QP_METHODS, Method
from .mink_ca import MinkCaMethod
from .planner import PlannerMethod
from .qp import QpMethod


def make_method(
    model: mujoco.MjModel, name: str, dt: float = 0.01, config: ControllerConfig | None = None
) -> Method:
    """The method called ``name`` (see :data:`METHOD_NAMES`), for ``model``.

    Args:
        model: The scene.
        name: One of :data:`METHOD_NAMES`.
        dt: Control period [s] (of the default configuration).
        config: The controller's configuration: the QP's, the planners' parameters
            and the run's separation (default ``ControllerConfig(dt=dt)``).

    Returns:
        The method, not yet reset.

    Raises:
        ConfigError: Unknown method.
    """
    base = config or ControllerConfig(dt=dt)
    separation = base.separation
    if name in QP_METHODS:
        return QpMethod(model, name, base)
    if name in PLANNER_METHODS:
        return PlannerMethod(model, name, dt, base.psdapf, separation=separation)
    if name in MINK_METHODS:
        minimum = separation.floor if name == "mink_ca_margin" else separation.d_min
        return MinkCaMethod(model, dt, base.psdapf.speed, minimum, name=name, separation=separation)
    raise ConfigError(f"unknown method {name!r}; known: {', '.join(METHOD_NAMES)}")


__all__ = ["make_method"]
