"""Tick timing: QP-P-SDAPF against stock ``mink.solve_ik`` on the same scene, in one run.

Three controllers drive their own copy of TIAGo, kinematically (``q += dq``),
towards goals that alternate between two points above the table, while the same
hand moves back and forth beside and in front of the gripper:

* ``qp_psdapf``: :class:`~qp_psdapf.qp.PsdapfController` (persistent OSQP), the
  whole tick (observation checks, face, prediction, kinematics, distances,
  assembly, solve);
* ``mink_osqp`` and ``mink_daqp``: stock ``mink.solve_ik`` with a position
  ``FrameTask``, a ``PostureTask``, ``ConfigurationLimit``, ``VelocityLimit`` and
  ``CollisionAvoidanceLimit`` between the same robot and human geoms (what a user
  would write today), with OSQP and with DAQP.

They are timed interleaved, tick by tick, in an order drawn afresh each tick (seeded),
so that load and cache traffic affect them alike: each controller runs after each of
the others equally often, and none always runs in the caches one particular other
left. Compare their ratios, not their absolute values.
"""

from __future__ import annotations

import gc
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.names import GRIPPER_SITE, HAND_BODY
from ..human import FaceState
from ..qp import ControllerConfig, Observation, PsdapfController, SolverSettings
from ..qp.limits import human_geoms, robot_collision_geoms
from ..robot import READY_QPOS, TiagoOptions
from ..robot.scenes import load_scene
from ..sim.log import EpisodeLog
from ..sim.methods import Method, MethodOutput, QpMethod
from ..sim.runner import run_episode
from ..sim.scenarios import ScenarioOptions, build_scenario, scenario_model
from .stream import DT, goal_at, hand_path, other_parts, tracked_observation

FloatArray = npt.NDArray[np.float64]

#: The controllers that guard more parts (``scaling``), with the people they see.
_SCALED = {"2_hands": 1, "2_people": 2}
#: The stages of our tick's breakdown (``breakdown_median_us``).
_PARTS = ("human", "kinematics", "distances", "assembly", "solve")


@dataclass(frozen=True)
class BenchResult:
    """Timings of one benchmark run [µs] (medians and 99th percentiles over ticks)."""

    ticks: int
    qp_psdapf_median_us: float
    qp_psdapf_p99_us: float
    mink_osqp_median_us: float
    mink_osqp_p99_us: float
    mink_daqp_median_us: float
    mink_daqp_p99_us: float
    breakdown_median_us: dict[str, float]
    qp_psdapf_daqp_median_us: float
    qp_psdapf_daqp_p99_us: float
    rows_median: float
    elastic_ticks: int
    fallbacks: int
    osqp_refinements: int
    first_tick_us: float = math.nan
    scaling: dict[str, float] | None = None
    realtime_factor: float = math.nan
    realtime_factor_null: float = math.nan
    daqp_exact_answers: int = 0
    kept_active_sets: int = 0

    @property
    def speedup_vs_mink_osqp(self) -> float:
        """``mink_osqp_median_us / qp_psdapf_median_us``."""
        return self.mink_osqp_median_us / self.qp_psdapf_median_us

    @property
    def speedup_vs_mink_daqp(self) -> float:
        """``mink_daqp_median_us / qp_psdapf_median_us``."""
        return self.mink_daqp_median_us / self.qp_psdapf_median_us

    def to_dict(self) -> dict[str, object]:
        """The contract's JSON keys first, then the rest."""
        return {
            "qp_psdapf_median_us": self.qp_psdapf_median_us,
            "qp_psdapf_p99_us": self.qp_psdapf_p99_us,
            "mink_osqp_median_us": self.mink_osqp_median_us,
            "mink_daqp_median_us": self.mink_daqp_median_us,
            "mink_osqp_p99_us": self.mink_osqp_p99_us,
            "mink_daqp_p99_us": self.mink_daqp_p99_us,
            "qp_psdapf_daqp_median_us": self.qp_psdapf_daqp_median_us,
            "qp_psdapf_daqp_p99_us": self.qp_psdapf_daqp_p99_us,
            "speedup_vs_mink_osqp": self.speedup_vs_mink_osqp,
            "speedup_vs_mink_daqp": self.speedup_vs_mink_daqp,
            "first_tick_us": self.first_tick_us,
            "scaling": self.scaling or {},
            "realtime_factor": self.realtime_factor,
            "realtime_factor_null": self.realtime_factor_null,
            "breakdown_median_us": self.breakdown_median_us,
            "separation_rows_median": self.rows_median,
            "elastic_ticks": self.elastic_ticks,
            "fallbacks": self.fallbacks,
            "osqp_refinements": self.osqp_refinements,
            "daqp_exact_answers": self.daqp_exact_answers,
            "kept_active_sets": self.kept_active_sets,
            "ticks": self.ticks,
        }


class StockMink:
    """Stock mink differential IK with its collision avoidance, as a user would write it.

    The gripper's frame task and a posture task, mink's configuration, velocity and
    collision-avoidance limits (d_min 0.05 m, detection 0.3 m), solved by ``solver``
    (a qpsolvers name) on a configuration of its own.
    """

    def __init__(self, model: object, q0: FloatArray, solver: str) -> None:
        self.configuration = mink.Configuration(model)
        self.configuration.update(q0)
        self.task = mink.FrameTask(GRIPPER_SITE, "site", position_cost=1.0, orientation_cost=0.0)
        self.posture = mink.PostureTask(model, cost=1e-2)
        self.posture.set_target(q0)
        robot = [model.geom(g).name for g in robot_collision_geoms(model)]  # type: ignore[attr-defined]
        human = [model.geom(g).name for g in human_geoms(model)]  # type: ignore[attr-defined]
        velocities = {
            model.joint(j).name: float(model.jnt_user[j, 0])  # type: ignore[attr-defined]
            for j in range(model.njnt)  # type: ignore[attr-defined]
        }
        self.limits = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(model, velocities),
            mink.CollisionAvoidanceLimit(
                model,
                [(robot, human)],
                minimum_distance_from_collisions=0.05,
                collision_detection_distance=0.3,
            ),
        ]
        self.solver = solver
        self._hand_mocap = int(model.body_mocapid[model.body(HAND_BODY).id])  # type: ignore[attr-defined]

    def tick(self, goal: FloatArray, hand: FloatArray) -> None:
        """One tick: the hand [m] into the scene, the gripper to ``goal`` [m], integrated."""
        self.configuration.data.mocap_pos[self._hand_mocap] = hand
        self.configuration.update(self.configuration.q)
        target = mink.SE3.from_rotation_and_translation(mink.SO3.identity(), goal)
        self.task.set_target(target)
        velocity = mink.solve_ik(
            self.configuration, [self.task, self.posture], DT, self.solver, limits=self.limits
        )
        self.configuration.integrate_inplace(velocity, DT)


class _StandStill(Method):
    """A controller that does nothing: what the simulator costs on its own."""

    name = "stand_still"

    def reset(self, q0: FloatArray) -> None:
        """Nothing to forget."""

    def step(self, observation: Observation) -> MethodOutput:
        """Hold the joints where they are."""
        q = np.asarray(observation.q, dtype=float)
        return MethodOutput(q, None, 0.0, 0.0, math.nan, 0.0, False, 0, False, None, 0.0)


def timed_episode(
    model: mujoco.MjModel, method: Method, scenario: str, duration: float
) -> tuple[float, EpisodeLog]:
    """The wall time [s] and the log of a ``duration`` [s] episode of ``scenario`` (seed 0).

    ``method`` first runs a short episode, untimed: the simulator's compiled kernels
    load (or, with no cache yet, compile, some 20 s) at their first use, and that
    would otherwise be timed as the loop's. Build ``method`` before calling: its
    constructor's warm-up is not the loop's either.
    """
    warm_up = build_scenario(scenario, 0, ScenarioOptions(duration=min(duration, 0.3)))
    run_episode(model, warm_up, method)
    spec = build_scenario(scenario, 0, ScenarioOptions(duration=duration))
    start = time.perf_counter()
    log = run_episode(model, spec, method)
    return time.perf_counter() - start, log


def realtime_factors(duration: float = 20.0) -> tuple[float, float]:
    """Simulated over wall time of a ``head_turn`` episode: ``qp_psdapf``, then standing still.

    Each timed as :func:`timed_episode` does.
    """
    model = scenario_model()
    methods = (QpMethod(model, "qp_psdapf"), _StandStill())
    factors = [duration / timed_episode(model, m, "head_turn", duration)[0] for m in methods]
    return factors[0], factors[1]


def run_benchmark(
    ticks: int = 2000,
    progress: Callable[[int], None] | None = None,
    realtime: bool = True,
) -> BenchResult:
    """Time the three controllers, interleaved, for ``ticks`` control ticks each.

    Also, on the same stream: the first tick of a freshly built controller, and the
    tick with a second hand and a second person (``scaling``: those controllers are
    given the one-hand controller's joints each tick, so only the parts differ); and,
    with ``realtime``, how much faster than real time a 20 s ``head_turn`` runs with
    ``qp_psdapf`` and with a controller that does nothing.

    Args:
        ticks: Number of ticks (>= 10).
        progress: Called with the tick index, for a progress bar.
        realtime: Whether to measure the real-time factors (about 4 s).

    Returns:
        Medians and 99th percentiles [µs], and QP-P-SDAPF's tick breakdown.

    Raises:
        ConfigError: ``ticks`` is below 10 (a ValueError).
    """
    if ticks < 10:
        raise ConfigError("run_benchmark needs at least 10 ticks")
    model = load_scene("table", TiagoOptions(visual_meshes=False))
    q0 = np.array(READY_QPOS)
    ours = PsdapfController(model)
    ours.reset(q0)
    ours_daqp = PsdapfController(model, ControllerConfig(solver=SolverSettings(solver="daqp")))
    ours_daqp.reset(q0)
    scaled = {name: PsdapfController(model) for name in _SCALED}
    for controller in scaled.values():
        controller.reset(q0)
    stock = {name: StockMink(model, q0, name) for name in ("osqp", "daqp")}
    data = mink.Configuration(model)
    data.update(q0)
    x0 = data.data.site(GRIPPER_SITE).xpos.copy()
    hand_at = hand_path(x0)
    first_tick = _first_tick_us(model, q0, x0, hand_at)
    loop = _Loop({"ours": ours, "ours_daqp": ours_daqp, **scaled}, stock, q0, hand_at(-DT))
    loop.counts_before = _solver_counts(ours)
    gc.freeze()  # as the simulator's loop: no full collection lands in a tick
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # qpsolvers' dense-to-sparse notices for stock mink
            for k in range(ticks):
                loop.tick(k, x0, hand_at)
                if progress is not None:
                    progress(k)
    finally:
        gc.unfreeze()
    factors = realtime_factors() if realtime else (math.nan, math.nan)
    return _result(ticks, loop, first_tick, factors)


def _first_tick_us(
    model: mujoco.MjModel, q0: FloatArray, x0: FloatArray, hand_at: Callable[[float], FloatArray]
) -> float:
    """The wall time of a freshly built controller's first tick [µs]."""
    first = PsdapfController(model)
    first.reset(q0)
    hand0 = hand_at(0.0)
    start = time.perf_counter()
    first.step(tracked_observation(0.0, q0, goal_at(x0, 0.0), hand0, np.zeros(3), FaceState(t=0.0)))
    return (time.perf_counter() - start) * 1e6


class _Loop:
    """The interleaved timing loop: every controller once a tick, in a random order.

    A rotating order (controller ``k % n`` first) keeps each controller's predecessor
    fixed: one controller would always run in the caches stock mink left, and the one
    after it in the caches of its twin. A fresh permutation each tick (seed 0) gives
    every controller every predecessor alike.
    """

    def __init__(
        self,
        ours: dict[str, PsdapfController],
        stock: dict[str, StockMink],
        q0: FloatArray,
        previous: FloatArray,
    ) -> None:
        self.ours = ours
        self.stock = stock
        self.times: dict[str, list[float]] = {k: [] for k in (*ours, *stock)}
        self.parts: dict[str, list[float]] = {k: [] for k in _PARTS}
        self.rows: list[int] = []
        self.elastic = 0
        self.q = {name: q0.copy() for name in ours}
        # The joints follow each command exactly: their measured velocity is the last
        # command's (given, as a robot's driver or the simulator gives it).
        self.qdot: dict[str, FloatArray | None] = dict.fromkeys(ours)
        self.previous = previous  # the hand one tick earlier [m]
        self._order = np.random.default_rng(0)
        #: The solver's counts before the first tick (its warm-up solved some already).
        self.counts_before: dict[str, int] = {}

    def tick(self, k: int, x0: FloatArray, hand_at: Callable[[float], FloatArray]) -> None:
        """Tick ``k``: the hand and goal at ``t = k * DT``, then each controller, timed [µs]."""
        t = k * DT
        hand = hand_at(t)
        velocity = (hand - self.previous) / DT
        self.previous = hand
        goal = goal_at(x0, t)
        face = FaceState(t=t)
        # The scaling runs follow the one-hand run's joints: only the parts they guard differ.
        for name in _SCALED:
            self.q[name], self.qdot[name] = self.q["ours"], self.qdot["ours"]
        for name in self.order():
            if name in self.stock:
                start = time.perf_counter()
                self.stock[name].tick(goal, hand)
                self.times[name].append((time.perf_counter() - start) * 1e6)
                continue
            others = other_parts(hand, velocity, _SCALED[name]) if name in _SCALED else None
            observation = tracked_observation(
                t, self.q[name], goal, hand, velocity, face, others, self.qdot[name]
            )
            self._step(name, observation)

    def order(self) -> list[str]:
        """The controllers' names in this tick's order (a fresh permutation)."""
        names = [*self.ours, *self.stock]
        return [names[i] for i in self._order.permutation(len(names))]

    def _step(self, name: str, observation: Observation) -> None:
        """One tick of one of our controllers, timed; the one-hand run's breakdown too."""
        controller = self.ours[name]
        start = time.perf_counter()
        command = controller.step(observation)
        self.times[name].append((time.perf_counter() - start) * 1e6)
        self.q[name], self.qdot[name] = command.q_target, command.qdot
        if name == "ours":
            timing = command.timing
            self.parts["human"].append(timing.human_us)
            self.parts["kinematics"].append(timing.kinematics_us)
            self.parts["distances"].append(timing.distances_us)
            self.parts["assembly"].append(timing.assembly_us - timing.distances_us)
            self.parts["solve"].append(timing.solve_us)
            self.rows.append(controller.separation_limit.n_active)
            self.elastic += command.elastic


def _solver_counts(controller: PsdapfController) -> dict[str, int]:
    """The solver's counts the result reports, by the result's names."""
    qp = controller.qp
    return {
        "osqp_refinements": qp.refinements,
        "daqp_exact_answers": qp.exact_answers,
        "kept_active_sets": qp.kept_active_sets,
    }


def _result(
    ticks: int, loop: _Loop, first_tick: float, factors: tuple[float, float]
) -> BenchResult:
    """The medians and percentiles of what the loop measured [µs]."""
    ours = loop.ours["ours"]
    before = loop.counts_before
    counts = {name: count - before[name] for name, count in _solver_counts(ours).items()}
    median = {name: float(np.median(values)) for name, values in loop.times.items()}
    p99 = {name: float(np.percentile(values, 99)) for name, values in loop.times.items()}
    return BenchResult(
        ticks=ticks,
        qp_psdapf_median_us=median["ours"],
        qp_psdapf_p99_us=p99["ours"],
        mink_osqp_median_us=median["osqp"],
        mink_osqp_p99_us=p99["osqp"],
        mink_daqp_median_us=median["daqp"],
        mink_daqp_p99_us=p99["daqp"],
        breakdown_median_us={name: float(np.median(v)) for name, v in loop.parts.items()},
        qp_psdapf_daqp_median_us=median["ours_daqp"],
        qp_psdapf_daqp_p99_us=p99["ours_daqp"],
        rows_median=float(np.median(loop.rows)),
        elastic_ticks=int(loop.elastic),
        fallbacks=int(ours.fallbacks),
        osqp_refinements=counts["osqp_refinements"],
        daqp_exact_answers=counts["daqp_exact_answers"],
        kept_active_sets=counts["kept_active_sets"],
        first_tick_us=first_tick,
        scaling={
            "1_hand": median["ours"],
            "2_hands": median["2_hands"],
            "2_people": median["2_people"],
        },
        realtime_factor=factors[0],
        realtime_factor_null=factors[1],
    )
