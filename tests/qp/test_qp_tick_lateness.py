"""Late ticks lengthen the reaction time (qp/tick_lateness.py)."""

from __future__ import annotations

import numpy as np
import pytest
from _qp_helpers import gripper, observation

from qp_psdapf.qp import PsdapfController
from qp_psdapf.qp.tick_lateness import MAX_TICK_LATENESS, TickLateness


def test_ticks_on_time_are_not_late_whatever_their_rounding():
    ticks = TickLateness(0.01)
    assert all(ticks.see(k * 0.01) == 0.0 for k in range(1000))
    ticks = TickLateness(0.01)
    assert all(ticks.see(0.1 * k / 10.0 + 1e4) == 0.0 for k in range(1000))


def test_a_late_tick_counts_for_a_window_rounded_up_and_capped():
    ticks = TickLateness(0.01, window=1.0)
    t = 0.0
    ticks.see(t)
    t += 0.0325  # 22.5 ms late
    assert ticks.see(t) == pytest.approx(0.023)
    t += 0.015  # a smaller lateness under a larger one
    assert ticks.see(t) == pytest.approx(0.023)
    for _ in range(95):
        t += 0.01
        assert ticks.see(t) == pytest.approx(0.023)
    for _ in range(4):  # the 22.5 ms tick leaves the window; the 5 ms one is next
        t += 0.01
        ticks.see(t)
    assert ticks.lateness == pytest.approx(0.005)
    for _ in range(100):
        t += 0.01
        ticks.see(t)
    assert ticks.lateness == 0.0
    assert ticks.see(t + 10.0) == MAX_TICK_LATENESS
    ticks.reset()
    assert ticks.see(t + 20.0) == 0.0  # the first tick has no period


def test_a_late_tick_widens_the_rows_of_an_approaching_hand(scene, ready):
    x0 = gripper(scene, ready)
    bounds = {}
    for label, gap in (("on time", 0.0), ("late", 0.08)):
        controller = PsdapfController(scene)
        controller.reset(ready)
        t = 0.0
        for k in range(40):
            t = k * 0.01 + (gap if k == 39 else 0.0)
            hand = x0 + np.array([0.6 - 0.5 * t, 0.0, 0.0])
            controller.step(observation(t, ready, hand, np.array([-0.5, 0.0, 0.0])))
        limit = controller.separation_limit
        assert limit.n_active > 0
        bounds[label] = limit.bound[: limit.n_active].max()
        delay = limit.bodies.extra_delay
        assert delay == pytest.approx(0.0 if gap == 0.0 else gap, abs=1e-3)
    # 80 ms more reaction time at 0.5 m/s and more: at least 4 cm more room.
    assert bounds["late"] >= bounds["on time"] + 0.04
