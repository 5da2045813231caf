"""Task-space planners (qp_psdapf.planners) keep away from a static or moving hand."""

from __future__ import annotations

import numpy as np
import pytest
from _planners_helpers import (
    ALL,
    GOAL,
    HAND_ON_PATH,
    HAND_RADIUS,
    SEPARATION_BOUND,
    run,
    static_hand,
)

from qp_psdapf.human import HandState
from qp_psdapf.planners import PlainApf, Psdapf, Sdapf, SdapfConfig, TaskSpacePlanner

# --- avoiding a static hand on the path --------------------------------------------------


@pytest.mark.parametrize("cls", [Sdapf, Psdapf])
def test_static_hand_on_path_is_avoided(cls: type[TaskSpacePlanner]) -> None:
    assert abs(HAND_ON_PATH[1]) < HAND_RADIUS  # the straight line would hit the hand
    result = run(cls(), hand=static_hand(HAND_ON_PATH), ticks=1000)
    assert result.min_distance() > SEPARATION_BOUND
    assert result.reached
    assert np.linalg.norm(result.path[-1] - GOAL) < 0.01
    # It went round on the side away from the hand.
    assert min(x[1] for x in result.path) < -SEPARATION_BOUND


def test_plain_apf_also_goes_round_a_static_hand() -> None:
    result = run(PlainApf(), hand=static_hand(HAND_ON_PATH), ticks=1000)
    assert result.min_distance() > 0.12
    assert result.reached


@pytest.mark.parametrize("cls", ALL)
def test_exactly_collinear_hand_is_a_local_minimum_without_collision(
    cls: type[TaskSpacePlanner],
) -> None:
    # Known limit of every APF (no escape in the paper): attraction and repulsion
    # cancel on the line. The arm stops short of the hand, it does not hit it.
    result = run(cls(), hand=static_hand([0.4, 0.0, 0.0]), ticks=500)
    assert not result.reached
    assert result.min_distance() > SEPARATION_BOUND
    assert np.all(np.isfinite(np.array(result.path)))


def test_safe_velocity_repulsion_never_points_at_the_hand() -> None:
    hand = static_hand(HAND_ON_PATH)
    for form, sign in (("safe", -1.0), ("literal", 1.0)):
        result = run(Sdapf(SdapfConfig(rev_form=form)), hand=hand, ticks=300)
        towards = [
            float(s.f_rev @ (np.array(HAND_ON_PATH) - x))
            for s, x in zip(result.steps, result.path[:-1], strict=True)
        ]
        if form == "safe":
            assert max(towards) <= 0.0
            assert min(towards) < 0.0  # and it did act
        else:
            assert max(towards) * sign > 0.0  # the printed sign pulls towards the hand


def test_moving_hand_crossing_the_path_keeps_separation() -> None:
    def hand(t: float) -> HandState:
        return HandState(
            t=t, position=np.array([0.4, 0.4 - 0.2 * t, 0.0]), velocity=np.array([0, -0.2, 0])
        )

    for cls in (Sdapf, Psdapf):
        result = run(cls(), hand=hand, ticks=1500)
        assert result.reached
        assert result.min_distance() > 0.12
