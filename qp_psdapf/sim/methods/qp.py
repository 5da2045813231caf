"""The QP controller (or one of its ablations) as a compared method."""

from __future__ import annotations

import dataclasses
import time

import mujoco

from ...core.exceptions import ConfigError
from ...qp import ControllerConfig, Observation, PsdapfController
from .base import QP_METHODS, FloatArray, Method, MethodOutput


class QpMethod(Method):
    """The QP controller (or one of its ablations).

    Args:
        model: The scene.
        name: One of :data:`~qp_psdapf.qp.METHODS`.
        config: The controller's configuration (its ``method`` set to ``name``).
    """

    def __init__(
        self, model: mujoco.MjModel, name: str = "qp_psdapf", config: ControllerConfig | None = None
    ) -> None:
        if name not in QP_METHODS:
            raise ConfigError(f"unknown QP method {name!r}; known: {', '.join(QP_METHODS)}")
        base = config or ControllerConfig()
        self.name = name
        self.separation = base.separation
        self.controller = PsdapfController(model, dataclasses.replace(base, method=name))  # type: ignore[arg-type]

    def reset(self, q0: FloatArray) -> None:
        """Reset the controller at ``q0`` [m, rad]."""
        self.controller.reset(q0)

    def step(self, observation: Observation) -> MethodOutput:
        """One tick of the controller."""
        start = time.perf_counter()
        command = self.controller.step(observation)
        elapsed = (time.perf_counter() - start) * 1e6
        return MethodOutput(
            q_target=command.q_target,
            predicted_hand=command.predicted_hand,
            speed=command.ee_bound,  # the bound the gripper keeps (V, S and the person)
            velocity_scale=command.velocity_scale,
            step_size=command.step_size,
            slack=command.slack,
            elastic=command.elastic,
            active=len(command.active_constraints),
            fallback=command.fallback is not None,
            face=command.face,
            tick_us=elapsed,
        )


__all__ = ["QpMethod"]
