"""No compiled kernel is first compiled or loaded inside the loop, emergencies included.

Run in a fresh interpreter: in this one, earlier tests have compiled kernels already.
The first elastic tick (a hand inside its bound, a lost track) is the worst moment
for a kernel to compile (about a second on a fresh install) or load from numba's
cache (milliseconds).
"""

from __future__ import annotations

import json
import subprocess
import sys

_SCRIPT = r"""
import json, sys
from numba.core.registry import CPUDispatcher
from qp_psdapf.robot.servo import ServoReference
from qp_psdapf.safety.meter import SeparationMeter
from qp_psdapf.qp import ControllerConfig, SolverSettings
from qp_psdapf.sim.methods import QpMethod
from qp_psdapf.sim.runner import SimConfig, run_episode
from qp_psdapf.sim.scenarios import ScenarioOptions, build_scenario, scenario_model

def signatures():
    found = {}
    for module in list(sys.modules.values()):
        if getattr(module, "__name__", "").startswith("qp_psdapf"):
            for value in vars(module).values():
                if isinstance(value, CPUDispatcher):
                    found[value.py_func.__module__ + "." + value.__name__] = len(value.signatures)
    return found

model = scenario_model()
method = QpMethod(model, "qp_psdapf")
believing = QpMethod(model, "qp_psdapf", ControllerConfig(tracker=None))  # no tracker
daqp = QpMethod(model, "qp_psdapf", ControllerConfig(solver=SolverSettings(solver="daqp")))
SeparationMeter(model)
ServoReference(model)
built = signatures()
faults = SimConfig(dropout=0.3, outlier_rate=0.2)
elastic = 0
two_hands = ScenarioOptions(second_hand="right")
for name, config, options, runner in (
    ("strike", None, ScenarioOptions(), method),
    ("strike", faults, ScenarioOptions(), method),
    ("head_turn", None, ScenarioOptions(), method),
    ("strike", None, two_hands, method),
    ("strike", None, ScenarioOptions(), believing),
    ("strike", None, ScenarioOptions(), daqp),  # the active set kept under DAQP
):
    log = run_episode(model, build_scenario(name, 1, options), runner, config)
    elastic += int(log.elastic.sum())
grew = {k: [built.get(k, 0), n] for k, n in signatures().items() if n > built.get(k, 0)}
print(json.dumps({"elastic": elastic, "grew": grew}))
"""


def test_construction_loads_every_kernel_the_loop_uses():
    done = subprocess.run(
        [sys.executable, "-c", _SCRIPT], capture_output=True, text=True, timeout=600, check=True
    )
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["elastic"] > 0  # the emergency path ran
    assert result["grew"] == {}
