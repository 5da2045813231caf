r"""The tick's compiled floor: how much of a controller tick is compiled work.

Issue 10's fallback target: when the formulation puts the 100 µs tick out of reach,
measure its compiled floor and get within 1.5x of it. This script measures that floor
on the benchmark's one-hand stream (``qp_psdapf.benchmark``: the hand beside the
gripper, its elbow, goals alternating every 2 s, a neutral face).

One controller runs the stream in chunks of 250 ticks, alternately (so both see the
same phases of a shared machine):

1. **as it is**: each tick's wall time (the tick, as ``qp-psdapf bench`` times it);
2. **with every compiled call timed**: the package's numba kernels (every module
   attribute of ``qp_psdapf`` that is a numba dispatcher; OSQP's data updates and
   solve are inside one, ``osqp_tick.load_and_solve``, through OSQP's C API, on the
   ticks the kept active set, tried in ``assembly_kernel.fields_and_assembly``, does
   not answer), OSQP's Python bindings' calls when those solve instead, and MuJoCo's
   kinematics and Jacobians when the bindings run them (the assembly's call runs
   them itself, ``qp/mujoco_c.py``). Each kernel call also costs numba's entry into
   compiled code (typing and unboxing the arguments, 0.5–2.5 µs); a tick
   compiled as a whole would not pay it, so it is measured per kernel (a kernel that
   does nothing, called with the same arguments) and taken off.

.. math::

    t_{floor} = \sum_{calls} (t_{call} - t_{entry}), \qquad
    \text{glue} = t_{tick} - t_{floor}

Both are medians over the ticks. The floor counts what the formulation makes the
tick compute (collision pairs, rows, objective, OSQP's factorisation and
iterations); the glue is the Python around it.

Usage::

    python experiments/tick_floor.py --ticks 3000     # about 15 s; writes results/tick_floor.json
"""

from __future__ import annotations

import argparse
import collections
import gc
import json
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

import mink
import mujoco
import numba
import numpy as np
from _common import RESULTS
from numba.core.registry import CPUDispatcher

from qp_psdapf.benchmark import DT, goal_at, hand_path, tracked_observation
from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.human import FaceState
from qp_psdapf.qp import Observation, PsdapfController
from qp_psdapf.robot import READY_QPOS, TiagoOptions
from qp_psdapf.robot.scenes import load_scene

#: MuJoCo's compiled calls in a tick (kinematics, Jacobians, collision).
MUJOCO_CALLS = ("mj_kinematics", "mj_comPos", "mj_jacSite", "mj_jac", "mj_collision")
#: OSQP's calls in a tick through its Python bindings (without its C API).
OSQP_CALLS = ("update_data_vec", "update_data_mat", "solve")


def observations(ticks: int, x0: np.ndarray) -> Iterator[Observation]:
    """The benchmark's one-hand stream (``q`` is filled in by the loop)."""
    hand_at = hand_path(x0)
    previous = hand_at(-DT)
    for k in range(ticks):
        t = k * DT
        hand = hand_at(t)
        velocity = (hand - previous) / DT
        previous = hand
        yield tracked_observation(t, np.zeros(0), goal_at(x0, t), hand, velocity, FaceState(t=t))


class Stream:
    """The stream run in chunks: one episode from READY_QPOS, its state kept between them."""

    def __init__(self, controller: PsdapfController, ticks: int, x0: np.ndarray) -> None:
        self.controller = controller
        self.q = np.array(READY_QPOS)
        controller.reset(self.q)
        self._observations = observations(ticks, x0)

    def run(self, ticks: int, after: Callable[[], None]) -> list[float]:
        """The next ``ticks`` ticks' wall times [µs]; ``after`` after each."""
        times = []
        gc.collect()
        gc.freeze()
        try:
            for _ in range(ticks):
                observation = next(self._observations)
                start = time.perf_counter()
                command = self.controller.step(observation._replace(q=self.q))
                times.append((time.perf_counter() - start) * 1e6)
                self.q = command.q_target
                after()
        finally:
            gc.unfreeze()
        return times


class CompiledClock:
    """Times every compiled call the package makes, per tick.

    :meth:`install` replaces the package's numba dispatchers (module attributes, where
    the Python code finds them), MuJoCo's and OSQP's calls by timing wrappers.
    """

    def __init__(self) -> None:
        self.tick: collections.Counter[str] = collections.Counter()
        self.calls: collections.Counter[str] = collections.Counter()
        self.ticks: list[dict[str, float]] = []
        self.arguments: dict[str, tuple[Any, ...]] = {}
        self.kernels: dict[str, CPUDispatcher] = {}
        self._originals: list[tuple[Any, str, Any]] = []

    def _timed(self, name: str, function: Callable[..., Any], keep: bool) -> Callable[..., Any]:
        tick, calls, arguments = self.tick, self.calls, self.arguments
        clock = time.perf_counter

        def timed(*args: Any) -> Any:
            start = clock()
            out = function(*args)
            tick[name] += clock() - start
            calls[name] += 1
            if keep:
                arguments[name] = args
            return out

        return timed

    def install(self) -> None:
        wrapped: dict[int, Callable[..., Any]] = {}
        for module_name, module in list(sys.modules.items()):
            if not module_name.startswith("qp_psdapf") or module is None:
                continue
            for attribute, value in list(vars(module).items()):
                if isinstance(value, CPUDispatcher):
                    name = f"{value.py_func.__module__}.{value.py_func.__qualname__}"
                    self.kernels[name] = value
                    if id(value) not in wrapped:
                        wrapped[id(value)] = self._timed(name, value, keep=True)
                    self._replace(module, attribute, wrapped[id(value)])
        for name in MUJOCO_CALLS:
            timed = self._timed(f"mujoco.{name}", getattr(mujoco, name), keep=False)
            self._replace(mujoco, name, timed)
        import osqp.ext_builtin as osqp_ext

        solver = osqp_ext.OSQPSolver
        for name in OSQP_CALLS:
            self._replace(solver, name, self._timed(f"osqp.{name}", getattr(solver, name), False))

    def _replace(self, owner: Any, name: str, value: Any) -> None:
        self._originals.append((owner, name, getattr(owner, name)))
        setattr(owner, name, value)

    def uninstall(self) -> None:
        """Put the original calls back."""
        for owner, name, value in reversed(self._originals):
            setattr(owner, name, value)
        self._originals.clear()

    def end_tick(self) -> None:
        self.ticks.append(dict(self.tick))
        self.tick.clear()

    def entry_costs(self, repeats: int = 2000) -> dict[str, float]:
        """Numba's cost of entering each kernel with its last arguments [µs a call]."""
        costs = {}
        for name in self.kernels:
            args = self.arguments.get(name)
            if args is None:
                continue
            names = ", ".join(f"a{i}" for i in range(len(args)))
            source: dict[str, Any] = {}
            exec(f"def nothing({names}):\n    return 0\n", source)
            nothing = numba.njit(source["nothing"])
            nothing(*args)
            start = time.perf_counter()
            for _ in range(repeats):
                nothing(*args)
            costs[name] = (time.perf_counter() - start) / repeats * 1e6
        return costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2000)
    args = parser.parse_args()
    model = load_scene("table", TiagoOptions(visual_meshes=False))
    controller = PsdapfController(model)
    configuration = mink.Configuration(model)
    configuration.update(np.array(READY_QPOS))
    x0 = configuration.data.site(GRIPPER_SITE).xpos.copy()

    # Plain and clocked chunks alternate, so that both see the same phases of a
    # shared machine.
    stream = Stream(controller, 2 * args.ticks, x0)
    clock = CompiledClock()
    tick_us: list[float] = []
    chunk = 250
    for first in range(0, args.ticks, chunk):
        size = min(chunk, args.ticks - first)
        tick_us += stream.run(size, lambda: None)
        clock.install()
        stream.run(size, clock.end_tick)
        clock.uninstall()
    entry = clock.entry_costs()

    names = sorted({name for tick in clock.ticks for name in tick})
    per_tick = {
        name: np.array([tick.get(name, 0.0) * 1e6 for tick in clock.ticks]) for name in names
    }
    calls = {name: clock.calls[name] / args.ticks for name in names}
    net = sum(
        per_tick[name] - entry.get(name, 0.0) * clock.calls[name] / args.ticks for name in names
    )
    floor = float(np.median(net))
    tick = float(np.median(tick_us))
    by_call = {
        name: {
            "median_us": float(np.median(per_tick[name])),
            "calls_per_tick": calls[name],
            "entry_us": entry.get(name, 0.0),
        }
        for name in names
    }
    entered = sum(entry.get(name, 0.0) * calls[name] for name in names)
    result = {
        "ticks": args.ticks,
        "tick_median_us": tick,
        "compiled_floor_us": floor,
        "tick_over_floor": tick / floor,
        "kernel_entry_us_per_tick": entered,
        "compiled_calls_per_tick": sum(calls.values()),
        "calls": by_call,
    }
    print(f"tick median {tick:.1f} µs; compiled floor {floor:.1f} µs ({tick / floor:.2f}x)")
    print(
        f"{sum(calls.values()):.1f} compiled calls a tick, {entered:.1f} µs of them entering numba"
    )
    for name, row in sorted(by_call.items(), key=lambda item: -item[1]["median_us"]):
        print(
            f"  {row['median_us']:7.2f} µs  {row['calls_per_tick']:4.1f} calls"
            f"  (entry {row['entry_us']:.2f} µs)  {name}"
        )
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "tick_floor.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
