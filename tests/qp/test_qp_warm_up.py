"""The warm-up at construction: no kernel is typed or loaded in the controller's loop."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

#: Run in a fresh process: in the test session's own, earlier tests load kernels too.
_CHILD = """
import json, pkgutil, sys
from importlib import import_module
sys.path.insert(0, {here!r})
import numba
import qp_psdapf
from _qp_helpers import gripper, varied_stream
from qp_psdapf.qp import ControllerConfig, PsdapfController, SolverSettings
from qp_psdapf.robot import READY_QPOS, TiagoOptions
from qp_psdapf.robot.scenes import load_scene
import numpy as np

kernels = {{}}
for info in pkgutil.walk_packages(qp_psdapf.__path__, "qp_psdapf."):
    if info.name.startswith(("qp_psdapf.cli", "qp_psdapf.__main__")):
        continue
    for name, value in vars(import_module(info.name)).items():
        if isinstance(value, numba.core.registry.CPUDispatcher):
            kernels[info.name + "." + name] = value
scene = load_scene("table", TiagoOptions(visual_meshes=False))
settings = SolverSettings(solver={solver!r})
controller = PsdapfController(scene, ControllerConfig(solver=settings))
before = {{name: len(k.signatures) for name, k in kernels.items()}}
ready = np.array(READY_QPOS)
controller.reset(ready)
q = ready.copy()
for _, observation in varied_stream(gripper(scene, ready), 220, controller.config.dt):
    q = controller.step(observation._replace(q=q)).q_target
after = {{name: len(k.signatures) for name, k in kernels.items()}}
print(json.dumps({{n: [before[n], after[n]] for n in kernels if after[n] != before[n]}}))
"""


@pytest.mark.parametrize("solver", ["osqp", "daqp"])
def test_the_first_ticks_load_no_kernel(solver):
    """The first ticks of every kind type and load no kernel: the warm-up did.

    A kernel first called in the loop is typed, or loaded from numba's cache, there:
    tens of milliseconds in one tick. The stream has a hand coming, a prediction, a
    lost face, a lost track, a late tick and others.
    """
    here = str(Path(__file__).parent)
    code = _CHILD.format(here=here, solver=solver)
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=600, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    loaded = json.loads(done.stdout.strip().splitlines()[-1])
    assert loaded == {}, f"kernels first typed or loaded in the loop: {loaded}"
