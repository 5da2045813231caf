"""P-SDAPF as a differential-IK quadratic program: tasks, limits, solver, controller."""

from __future__ import annotations

from .config import METHODS, ControllerConfig
from .controller import PsdapfController
from .limits import (
    EndEffectorMotionLimit,
    EnvironmentClearanceLimit,
    HumanSeparationLimit,
    RowBlock,
    ScaledVelocityLimit,
    environment_geoms,
    human_geoms,
    polytope_directions,
    robot_collision_geoms,
)
from .separation import ProtectiveSeparation
from .solver import PsdapfQP, SolveResult, SolverSettings
from .tasks import (
    CartesianForceTask,
    DistanceRepulsionTask,
    GoalAttractionTask,
    SmoothingTask,
    VelocityRepulsionTask,
)
from .values import Command, Observation, TickTiming, TrackedPoint

__all__ = [
    "METHODS",
    "CartesianForceTask",
    "Command",
    "ControllerConfig",
    "DistanceRepulsionTask",
    "EndEffectorMotionLimit",
    "EnvironmentClearanceLimit",
    "GoalAttractionTask",
    "HumanSeparationLimit",
    "Observation",
    "ProtectiveSeparation",
    "PsdapfController",
    "PsdapfQP",
    "RowBlock",
    "ScaledVelocityLimit",
    "SmoothingTask",
    "SolveResult",
    "SolverSettings",
    "TickTiming",
    "TrackedPoint",
    "VelocityRepulsionTask",
    "environment_geoms",
    "human_geoms",
    "polytope_directions",
    "robot_collision_geoms",
]
