"""The qp_psdapf.planners package: its public names and the planner base class."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _planners_helpers import ALL, DT, GOAL, START
from numpy.testing import assert_allclose

from qp_psdapf import planners
from qp_psdapf.core.exceptions import ObservationError
from qp_psdapf.planners import (
    PlainApfConfig,
    Psdapf,
    PsdapfConfig,
    Sdapf,
    SdapfConfig,
    TaskSpacePlanner,
)
from qp_psdapf.planners.base import Move, Tick

# --- the package -------------------------------------------------------------------------


def test_planners_keeps_its_public_names() -> None:
    assert set(planners.__all__) == {
        "PlainApf",
        "PlainApfConfig",
        "PlannerStep",
        "Psdapf",
        "PsdapfConfig",
        "Sdapf",
        "SdapfConfig",
        "TaskSpacePlanner",
    }
    assert all(hasattr(planners, name) for name in [*planners.__all__, "FloatArray"])
    assert issubclass(Psdapf, Sdapf) and issubclass(PsdapfConfig, SdapfConfig)
    assert {cls.name for cls in ALL} == {"apf", "sdapf", "psdapf"}


def test_a_planner_only_decides_the_move() -> None:
    """The base class checks, measures and advances; a subclass gives the Move alone."""

    class Straight(TaskSpacePlanner):
        name = "straight"

        def __init__(self) -> None:
            super().__init__()
            self.config = PlainApfConfig()
            self.ticks: list[Tick] = []

        def _move(self, tick: Tick) -> Move:
            self.ticks.append(tick)
            zero = np.zeros(3)
            heading = (tick.goal - tick.x) / np.linalg.norm(tick.goal - tick.x)
            return Move(heading, 0.1, 1.0, (zero, zero, zero), math.inf)

    planner = Straight()
    planner.reset(START)
    first = planner.plan(START, GOAL, dt=DT)
    second = planner.plan(first.waypoint, GOAL, dt=DT)
    assert_allclose(first.waypoint, [0.001, 0.0, 0.0])  # min(0.1, 1.0 / 0.2) * dt along +x
    assert_allclose(planner.ticks[1].v_r, [0.1, 0.0, 0.0])  # measured from the last tick
    assert second.step_size == 1.0 and not second.reached
    with pytest.raises(ObservationError):
        planner.plan(START, GOAL, dt=0.0)
