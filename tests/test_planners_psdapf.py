"""P-SDAPF (qp_psdapf.planners.Psdapf): the predicted hand, the face's expression, attention."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _planners_helpers import (
    DT,
    GOAL,
    HAND_ON_PATH,
    HAND_RADIUS,
    NORMAL,
    SEPARATION_BOUND,
    START,
    run,
    static_hand,
)
from numpy.testing import assert_allclose

from qp_psdapf.human import FaceState, HandState
from qp_psdapf.planners import Psdapf, PsdapfConfig, Sdapf

SAD = FaceState(t=0.0, e_x=1)


# --- P-SDAPF: prediction -----------------------------------------------------------------


def test_psdapf_avoids_the_predicted_hand_that_sdapf_ignores() -> None:
    # The hand is now well off the path (35 cm > p0) but predicted to move onto it.
    now, predicted = np.array([0.4, 0.35, 0.0]), np.array([0.4, 0.02, 0.0])
    state = HandState(
        t=0.0,
        position=now,
        velocity=np.zeros(3),
        predicted_position=predicted,
        predicted_velocity=(predicted - now) / 0.5,
    )
    sdapf = run(Sdapf(), hand=lambda t: state)
    psdapf = run(Psdapf(), hand=lambda t: state)
    assert sdapf.reached and psdapf.reached
    assert sdapf.min_distance(predicted) < HAND_RADIUS  # straight through
    assert psdapf.min_distance(predicted) > SEPARATION_BOUND
    assert psdapf.min_distance(now) > SEPARATION_BOUND


def test_psdapf_without_prediction_sees_the_same_hand_as_sdapf() -> None:
    hand = static_hand(HAND_ON_PATH)
    a = run(Sdapf(), hand=hand, ticks=200)
    b = run(Psdapf(), hand=hand, face=lambda t: NORMAL, ticks=200)
    for sa, sb in zip(a.steps, b.steps, strict=True):
        assert_allclose(sa.f_rep, sb.f_rep)
        assert_allclose(sa.f_rev, sb.f_rev)


def test_psdapf_literal_substitution_ignores_the_current_hand() -> None:
    now, predicted = np.array([0.4, 0.02, 0.0]), np.array([0.4, 0.6, 0.0])
    state = HandState(
        t=0.0,
        position=now,
        velocity=np.zeros(3),
        predicted_position=predicted,
        predicted_velocity=np.zeros(3),
    )
    planner = Psdapf(PsdapfConfig(use_current_hand=False))
    step = planner.plan(np.array([0.3, 0.0, 0.0]), GOAL, state, NORMAL, dt=DT)
    assert_allclose(step.f_rep, 0.0)  # the prediction is far; the hand now is ignored
    both = Psdapf().plan(np.array([0.3, 0.0, 0.0]), GOAL, state, NORMAL, dt=DT)
    assert np.linalg.norm(both.f_rep) > 0.0


# --- P-SDAPF: expression and attention ---------------------------------------------------


def test_abnormal_face_slows_psdapf_and_step_goes_to_the_floor() -> None:
    cfg = PsdapfConfig()
    normal = run(Psdapf(cfg), face=lambda t: NORMAL, ticks=300)
    sad = run(Psdapf(cfg), face=lambda t: SAD, ticks=300)
    mean_normal = np.mean([s.speed for s in normal.steps])
    mean_sad = np.mean([s.speed for s in sad.steps])
    assert mean_sad < 0.5 * mean_normal
    steps = [s.step_size for s in sad.steps]
    # From step_max, 0.1 m/s of shrink reaches the 0.02 m floor within 0.3 s and stays.
    assert steps[0] < cfg.step_max
    assert all(s == cfg.step_min for s in steps[31:])
    assert min(steps) == cfg.step_min
    assert sad.steps[-1].speed == pytest.approx(cfg.speed_min)


def test_turned_head_slows_and_lost_face_is_cautious() -> None:
    turned = FaceState(t=0.0, attention=1, a_h=math.pi / 4)
    lost = FaceState(t=0.0, valid=False, e_x=1, attention=1, lost_reason="success=0")
    for face in (turned, lost):
        result = run(Psdapf(), face=lambda t, f=face: f, ticks=100)
        assert result.steps[-1].speed == pytest.approx(PsdapfConfig().speed_min)
        assert result.steps[-1].step_size == PsdapfConfig().step_min


def test_speed_and_step_recover_when_the_face_is_normal_again() -> None:
    cfg = PsdapfConfig()
    result = run(Psdapf(cfg), face=lambda t: SAD if t < 1.0 else NORMAL, ticks=300)
    at_1s = result.steps[99]
    assert at_1s.speed == pytest.approx(cfg.speed_min)
    assert at_1s.step_size == cfg.step_min
    late = result.steps[250]  # 1.5 s later: back to nominal
    assert late.speed == pytest.approx(cfg.speed)
    assert late.step_size > 2 * cfg.step_min


def test_sdapf_ignores_the_face() -> None:
    a = run(Sdapf(), face=lambda t: SAD, ticks=100)
    b = run(Sdapf(), face=lambda t: NORMAL, ticks=100)
    assert_allclose(np.array(a.path), np.array(b.path))


def test_reset_restores_nominal_speed_and_maximum_step() -> None:
    planner = Psdapf()
    run(planner, face=lambda t: SAD, ticks=100)
    planner.reset(START)
    step = planner.plan(START, GOAL, None, NORMAL, dt=DT)
    assert step.speed == pytest.approx(PsdapfConfig().speed)
    assert step.step_size == pytest.approx(PsdapfConfig().step_max)
