"""experiments/tick_floor.py: the clock of the compiled calls, on a short run."""

from __future__ import annotations

import sys
from pathlib import Path

import mink
import mujoco
import numpy as np

from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.qp import PsdapfController
from qp_psdapf.qp.limits import fused_rows
from qp_psdapf.robot import READY_QPOS, TiagoOptions
from qp_psdapf.robot.scenes import load_scene

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import tick_floor


def test_the_clock_times_compiled_calls_inside_the_tick_and_puts_them_back():
    model = load_scene("table", TiagoOptions(visual_meshes=False))
    controller = PsdapfController(model)
    configuration = mink.Configuration(model)
    configuration.update(np.array(READY_QPOS))
    x0 = configuration.data.site(GRIPPER_SITE).xpos.copy()
    kinematics, rows = mujoco.mj_kinematics, fused_rows.human_rows

    stream = tick_floor.Stream(controller, 60, x0)
    plain = stream.run(30, lambda: None)
    clock = tick_floor.CompiledClock()
    clock.install()
    try:
        assert mujoco.mj_kinematics is not kinematics and fused_rows.human_rows is not rows
        timed = stream.run(30, clock.end_tick)
    finally:
        clock.uninstall()
    assert mujoco.mj_kinematics is kinematics and fused_rows.human_rows is rows

    assert len(plain) == len(timed) == len(clock.ticks) == 30
    names = {name for tick in clock.ticks for name in tick}
    # (OSQP's load_and_solve runs only on ticks the kept active set does not answer;
    # MuJoCo's kinematics run inside the assembly's call.)
    assert {
        "qp_psdapf.qp.assembly_kernel.fields_and_assembly",
        "qp_psdapf.qp.person_tick.perceive_tick",
    } <= names
    # Every tick's compiled time is part of that tick's wall time.
    for tick, wall in zip(clock.ticks, timed, strict=True):
        assert 0.0 < sum(tick.values()) * 1e6 < wall
    entry = clock.entry_costs(repeats=20)
    assert entry and all(cost > 0.0 for cost in entry.values())
