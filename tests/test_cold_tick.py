"""experiments/cold_tick.py: hot and cold runs of one controller, on a short stream."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from qp_psdapf.benchmark import StockMink
from qp_psdapf.qp import PsdapfController
from qp_psdapf.robot import READY_QPOS, TiagoOptions
from qp_psdapf.robot.scenes import load_scene

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import cold_tick


def test_a_cold_run_times_the_same_ticks_as_a_hot_one():
    model = load_scene("table", TiagoOptions(visual_meshes=False))
    controller = PsdapfController(model)
    stock = StockMink(model, np.array(READY_QPOS), "daqp")
    before = stock.configuration.q.copy()
    hot, q_hot = cold_tick.run(controller, None, cold_tick.WARM_UP + 30)
    cold, q_cold = cold_tick.run(controller, stock, cold_tick.WARM_UP + 30)
    # Stock mink ran between the ticks, in a configuration of its own: the controller's
    # commands are the same, bit for bit.
    assert not np.array_equal(stock.configuration.q, before)
    np.testing.assert_array_equal(q_hot, q_cold)
    for medians in (hot, cold):
        assert set(medians) == set(cold_tick.PARTS)
        assert all(np.isfinite(v) and v >= 0.0 for k, v in medians.items() if k != "command")
        assert medians["total"] >= medians["assembly"] > 0.0
