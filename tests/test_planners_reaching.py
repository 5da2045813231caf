"""Task-space planners (qp_psdapf.planners) reach the goal; SDAPF's step follows Eq. (s)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _planners_helpers import ALL, DT, GOAL, NORMAL, START, run, static_hand
from numpy.testing import assert_allclose

from qp_psdapf.planners import Psdapf, PsdapfConfig, Sdapf, SdapfConfig, TaskSpacePlanner

# --- reaching ----------------------------------------------------------------------------


@pytest.mark.parametrize("cls", ALL)
def test_reaches_goal_without_hand(cls: type[TaskSpacePlanner]) -> None:
    # 0.8 m at 0.2 m/s is 400 ticks; allow the arrival of SDAPF's toGoal step.
    result = run(cls(), ticks=600)
    assert result.reached
    assert np.linalg.norm(result.path[-1] - GOAL) < 0.01
    assert len(result.steps) <= 600
    speeds = np.array([s.speed for s in result.steps])
    assert speeds.max() <= 0.2 + 1e-12  # never above the speed setpoint
    if cls is Psdapf:  # the psychological step bounds the step, even on arrival
        cfg = PsdapfConfig()
        assert all(cfg.step_min <= s.step_size <= cfg.step_max for s in result.steps)


@pytest.mark.parametrize("cls", ALL)
def test_reaches_goal_with_far_hand(cls: type[TaskSpacePlanner]) -> None:
    result = run(cls(), hand=static_hand([0.4, 0.6, 0.0]), ticks=600)
    assert result.reached
    assert np.linalg.norm(result.path[-1] - GOAL) < 0.01


@pytest.mark.parametrize("cls", ALL)
def test_step_is_consistent(cls: type[TaskSpacePlanner]) -> None:
    planner = cls()
    planner.reset(START)
    step = planner.plan(START, GOAL, static_hand([0.4, 0.02, 0.0])(0.0), NORMAL, dt=DT)
    for name in ("waypoint", "velocity", "f_att", "f_rep", "f_rev"):
        assert getattr(step, name).shape == (3,)
    assert_allclose(step.velocity * DT, step.waypoint - START)
    assert step.speed == pytest.approx(float(np.linalg.norm(step.velocity)))
    assert step.hand_distance == pytest.approx(math.hypot(0.4, 0.02))
    assert not step.reached


def test_sdapf_step_follows_eq_s() -> None:
    cfg = SdapfConfig()
    # No hand: toGoal, the step is the distance to the goal.
    free = run(Sdapf(), ticks=50)
    assert free.steps[10].step_size == pytest.approx(float(np.linalg.norm(GOAL - free.path[10])))
    # Hand ahead beyond p_d and the arm closing on it: v_r t_m.
    ahead = run(Sdapf(), hand=static_hand([0.6, 0.3, 0.0]), ticks=50)
    assert ahead.steps[10].hand_distance > cfg.p_d
    assert ahead.steps[10].step_size == pytest.approx(cfg.speed * cfg.t_m)
    # Hand behind beyond p_d, receding: toGoal again.
    behind = run(Sdapf(), hand=static_hand([-0.35, 0.0, 0.0]), ticks=50)
    assert behind.steps[10].hand_distance > cfg.p_d
    assert behind.steps[10].step_size == pytest.approx(
        float(np.linalg.norm(GOAL - behind.path[10]))
    )
    # Within p_d: d0, which caps the speed at d0 / t_m.
    close = run(Sdapf(), hand=static_hand([0.2, 0.1, 0.0]), ticks=50)
    assert close.steps[10].hand_distance <= cfg.p_d
    assert close.steps[10].step_size == cfg.d0
    assert close.steps[10].speed == pytest.approx(cfg.d0 / cfg.t_m)
