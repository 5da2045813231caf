r"""Hot and cold ticks: what a cache another controller emptied costs each part of a tick.

``qp-psdapf bench`` runs our controllers and stock mink interleaved, one tick each in a
fresh order, so our tick usually starts in the caches stock mink's millisecond of Python
left. This script measures one controller on the benchmark's stream (the hand beside the
gripper, its elbow, goals every 2 s, a neutral face) in two ways, alternately, over
``--repeats`` rounds:

* **hot**: the controller's ticks back to back;
* **cold**: before each tick, one tick of stock ``mink.solve_ik`` with DAQP
  (:class:`qp_psdapf.benchmark.StockMink`), as in the benchmark.

For each, the median of the tick's wall time and of its parts (``Command.timing``:
the person, the fields' inputs, the assembly's call, the solve; the rest is the
command). The penalty of a cold tick is the difference; the same code runs in both.

Usage::

    python experiments/cold_tick.py --solver daqp --ticks 1500     # about 40 s
"""

from __future__ import annotations

import argparse
import gc
import time
import warnings

import mink
import numpy as np
from _common import print_rows

from qp_psdapf.benchmark import DT, StockMink, goal_at, hand_path, tracked_observation
from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.human import FaceState
from qp_psdapf.qp import ControllerConfig, PsdapfController, SolverSettings
from qp_psdapf.robot import READY_QPOS, TiagoOptions
from qp_psdapf.robot.scenes import load_scene

#: Ticks left out at the start of each run (the hand's and the rules' transients).
WARM_UP = 200
PARTS = ("total", "person", "inputs", "assembly", "solve", "command")


def run(
    controller: PsdapfController, stock: StockMink | None, ticks: int
) -> tuple[dict[str, float], np.ndarray]:
    """The medians [µs] of one run of ``ticks`` ticks (cold when ``stock`` is given).

    Also the joints the last command sent: the same hot and cold (stock mink has a
    configuration of its own).
    """
    q0 = np.array(READY_QPOS)
    configuration = mink.Configuration(controller.model)
    configuration.update(q0)
    x0 = configuration.data.site(GRIPPER_SITE).xpos.copy()
    hand_at = hand_path(x0)
    controller.reset(q0)
    q, previous = q0.copy(), hand_at(-DT)
    parts: dict[str, list[float]] = {name: [] for name in PARTS}
    gc.freeze()
    try:
        for k in range(ticks):
            t = k * DT
            hand = hand_at(t)
            velocity, previous = (hand - previous) / DT, hand
            goal = goal_at(x0, t)
            observation = tracked_observation(t, q, goal, hand, velocity, FaceState(t=t))
            if stock is not None:
                stock.tick(goal, hand)
            start = time.perf_counter()
            command = controller.step(observation)
            total = (time.perf_counter() - start) * 1e6
            q = command.q_target
            if k < WARM_UP:
                continue
            timing = command.timing
            known = timing.human_us + timing.kinematics_us + timing.assembly_us + timing.solve_us
            for name, value in zip(
                PARTS,
                (total, timing.human_us, timing.kinematics_us, timing.assembly_us,
                 timing.solve_us, total - known),
                strict=True,
            ):  # fmt: skip
                parts[name].append(value)
    finally:
        gc.unfreeze()
    return {name: float(np.median(values)) for name, values in parts.items()}, q


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--solver", default="daqp", help="the controller's solver (osqp, daqp)")
    parser.add_argument("--ticks", type=int, default=1500, help="ticks a run (> 200)")
    parser.add_argument("--repeats", type=int, default=2, help="rounds of a hot and a cold run")
    args = parser.parse_args(argv)
    if args.ticks <= WARM_UP or args.repeats < 1:
        parser.error(f"--ticks must exceed {WARM_UP} and --repeats be at least 1")
    warnings.simplefilter("ignore")  # qpsolvers' dense-to-sparse notices for stock mink
    model = load_scene("table", TiagoOptions(visual_meshes=False))
    controller = PsdapfController(
        model, ControllerConfig(solver=SolverSettings(solver=args.solver))
    )
    stock = StockMink(model, np.array(READY_QPOS), "daqp")
    rows = []
    for round_ in range(args.repeats):
        for mode, polluter in (("hot", None), ("cold", stock)):
            medians, _ = run(controller, polluter, args.ticks)
            rows.append(
                {"run": f"{mode} {round_ + 1}"} | {k: round(v, 1) for k, v in medians.items()}
            )
    print_rows(rows, ["run", *PARTS])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
