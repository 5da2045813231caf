"""The person's rows' constants: recomputed on change only, the detection distance's window."""

from __future__ import annotations

import itertools
import math

import pytest

from qp_psdapf.qp.limits.row_constants import (
    DETECTION_MARGIN,
    WINDOW_ABOVE,
    WINDOW_BELOW,
    RowConstants,
)
from qp_psdapf.qp.separation import ProtectiveSeparation

DT = 0.01


@pytest.fixture
def constants() -> RowConstants:
    return RowConstants(ProtectiveSeparation(), 0.4, 1.0, 0.5, 10.0)


def test_the_parameters_are_made_again_only_for_another_delay_or_period(constants):
    params, _ = constants.at(0.3, DT, 0.0)
    assert constants.at(0.35, DT, 0.0)[0] is params  # the same delay and period: kept
    delayed, _ = constants.at(0.3, DT, 0.02)
    assert delayed is not params
    sep = constants.separation
    assert delayed[0] == pytest.approx(sep.reaction_time + 0.02 + sep.stopping_time)
    assert params[0] == pytest.approx(sep.reaction_time + sep.stopping_time)
    assert delayed[4] == pytest.approx(10.0 * 0.02)  # the speed gained unseen, a_h * delay
    assert constants.at(0.3, 2 * DT, 0.02)[0] is not delayed
    assert constants.key == (0.02, 2 * DT)  # what the parameters were made for


@pytest.mark.parametrize("step", [-WINDOW_BELOW, -0.05, 0.0, WINDOW_ABOVE])
def test_the_detection_distance_holds_within_its_window(constants, step):
    _, detection = constants.at(0.5, DT, 0.0)
    assert constants.at(0.5 + step, DT, 0.0)[1] == detection
    assert constants.detection_speed == 0.5


@pytest.mark.parametrize("step", [-WINDOW_BELOW - 0.01, WINDOW_ABOVE + 0.005, 1.0])
def test_the_detection_distance_is_made_again_outside_its_window(constants, step):
    constants.at(0.5, DT, 0.0)
    speed = 0.5 + step
    _, detection = constants.at(speed, DT, 0.0)
    assert constants.detection_speed == speed
    assert detection == constants.detection_distance(speed + DETECTION_MARGIN, DT, 0.0)


def test_a_faster_part_or_a_longer_delay_never_shrinks_the_detection_distance(constants):
    speeds = [0.0, 0.5, 1.0, 2.0, 3.0]
    distances = [constants.detection_distance(v, DT, 0.0) for v in speeds]
    assert all(b >= a for a, b in itertools.pairwise(distances))
    assert constants.detection_distance(1.0, DT, 0.1) > constants.detection_distance(1.0, DT, 0.0)
    assert math.isnan(RowConstants(ProtectiveSeparation(), 0.4, 1.0, 0.5, 10.0).detection_speed)


def test_the_limits_parameters_are_its_row_constants(scene):
    """One home: the limit reads its parameters from the constants its rows use."""
    from qp_psdapf.qp.limits import HumanSeparationLimit

    separation = ProtectiveSeparation(reaction_time=0.2)
    limit = HumanSeparationLimit(
        scene, separation=separation, gain=0.3, max_robot_speed=1.5, speed_margin=0.2,
        human_acceleration=8.0,
    )  # fmt: skip
    constants = limit.constants
    assert limit.separation is constants.separation is separation
    read = (limit.gain, limit.max_robot_speed, limit.speed_margin, limit.human_acceleration)
    assert read == (0.3, 1.5, 0.2, 8.0)
    assert (constants.gain, constants.max_robot_speed) == (0.3, 1.5)
    assert limit.detection_distance(1.0, DT) == constants.detection_distance(1.0, DT, 0.0)
