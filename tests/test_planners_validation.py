"""Task-space planners (qp_psdapf.planners): bad configs and observations, never NaN."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from _planners_helpers import ALL, DT, GOAL, HAND_ON_PATH, NORMAL, START, static_hand
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from qp_psdapf.core.exceptions import ConfigError, ObservationError
from qp_psdapf.human import FaceState, HandState
from qp_psdapf.planners import (
    PlainApfConfig,
    Psdapf,
    PsdapfConfig,
    Sdapf,
    SdapfConfig,
    TaskSpacePlanner,
)

# --- configuration and input validation --------------------------------------------------


@pytest.mark.parametrize(
    ("cls", "changes", "match"),
    [
        (PlainApfConfig, {"speed": 0.0}, "speed"),
        (PlainApfConfig, {"k_rep": -1.0}, "k_rep"),
        (PlainApfConfig, {"p0": math.nan}, "p0"),
        (SdapfConfig, {"p_min": 0.3, "p_max": 0.3}, "p_min < p_max"),
        (SdapfConfig, {"p_d": 0.2}, "p_d"),
        (SdapfConfig, {"p0": 0.5}, "p_d"),
        (SdapfConfig, {"n": 0.0}, "n"),
        (SdapfConfig, {"gamma": -1.0}, "gamma"),
        (SdapfConfig, {"rev_form": "other"}, "rev_form"),
        (SdapfConfig, {"t_m": math.inf}, "t_m"),
        (PsdapfConfig, {"speed_min": 0.3}, "speed_min"),
        (PsdapfConfig, {"step_min": 0.06}, "step_min"),
        (PsdapfConfig, {"step_min": 0.0}, "step_min"),
        (PsdapfConfig, {"v_b": -0.1}, "v_b"),
        (PsdapfConfig, {"p_max": 0.05}, "p_min < p_max"),
    ],
)
def test_bad_config_raises(cls: type, changes: dict[str, object], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        cls(**changes)


def test_configs_are_frozen() -> None:
    cfg = PsdapfConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.speed = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("cls", ALL)
def test_bad_observations_raise(cls: type[TaskSpacePlanner]) -> None:
    planner = cls()
    with pytest.raises(ObservationError):
        planner.plan([math.nan, 0, 0], GOAL, dt=DT)
    with pytest.raises(ObservationError):
        planner.plan(START, [0, 0], dt=DT)
    with pytest.raises(ObservationError):
        planner.plan(START, GOAL, dt=0.0)
    bad_hand = HandState(t=0.0, position=np.array([math.inf, 0, 0]))
    with pytest.raises(ObservationError):
        planner.plan(START, GOAL, bad_hand, dt=DT)


def test_unusable_prediction_falls_back_to_the_measured_hand() -> None:
    state = HandState(
        t=0.0,
        position=np.array(HAND_ON_PATH),
        velocity=np.zeros(3),
        predicted_position=np.array([math.nan, 0, 0]),
        predicted_velocity=np.zeros(3),
    )
    step = Psdapf().plan(np.array([0.3, 0.0, 0.0]), GOAL, state, NORMAL, dt=DT)
    reference = Sdapf().plan(np.array([0.3, 0.0, 0.0]), GOAL, static_hand(HAND_ON_PATH)(0), dt=DT)
    assert_allclose(step.f_rep, reference.f_rep)


# --- never NaN ---------------------------------------------------------------------------

coord = st.floats(-1.0, 1.0, allow_nan=False)
point = st.tuples(coord, coord, coord).map(np.array)
near = st.tuples(*(st.floats(-1e-7, 1e-7, allow_nan=False),) * 3).map(np.array)
velocity = st.tuples(*(st.floats(-3.0, 3.0, allow_nan=False),) * 3).map(np.array)
faces = st.builds(
    FaceState,
    t=st.just(0.0),
    e_x=st.integers(0, 1),
    attention=st.integers(0, 1),
    a_h=st.floats(0.0, math.pi, allow_nan=False),
)


@settings(max_examples=40, deadline=None)
@given(
    st.sampled_from(ALL),
    point,
    point,
    st.one_of(point, near),
    velocity,
    st.one_of(st.none(), point),
    st.one_of(st.none(), velocity),
    st.one_of(st.none(), faces),
    st.booleans(),
    st.booleans(),
)
def test_never_nan(cls, x, goal, hand_offset, v_o, pre_x, pre_v, face, on_goal, literal) -> None:
    if on_goal:
        goal = x.copy()
    config = {Sdapf: SdapfConfig, Psdapf: PsdapfConfig}.get(cls)
    planner = cls(config(rev_form="literal")) if (config and literal) else cls()
    hand = HandState(
        t=0.0,
        position=x + hand_offset,  # includes the hand exactly on, or a micron from, the arm
        velocity=v_o,
        predicted_position=pre_x,
        predicted_velocity=pre_v,
    )
    planner.reset(x)
    for _ in range(5):
        step = planner.plan(x, goal, hand, face, dt=DT)
        values = np.concatenate(
            [
                step.waypoint,
                step.velocity,
                step.f_att,
                step.f_rep,
                step.f_rev,
                [step.speed, step.step_size],
            ]
        )
        assert np.all(np.isfinite(values))
        assert step.speed <= 0.2 + 1e-9
        x = step.waypoint
