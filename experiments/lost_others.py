r"""A second hand its caller stops giving, from every direction at every speed.

The controller tracks the first hand itself; a second one reaches it already tracked,
through ``Observation.others``. Here the caller loses that hand at ``--lost-at`` [s]
while it comes on at the gripper: it starts 0.45 m from where the gripper started,
along each of the cube's face, edge and corner directions that do not go through the
robot (``x >= 0``: 17), moves straight at it at the given speed and stops 5 cm short
of it. The first hand stays 1 m away. For each case the true hand's least surface
distance to the arm is measured over 1.5 s, twice:

* **remembered**: the controller as it is (:mod:`qp_psdapf.qp.remembered_parts`: the
  missing hand kept where it was last given, its reachable set growing at 2 m/s);
* **taken as gone**: the caller's ``controller.others.forget()`` before every tick,
  which tells the controller nobody is left to guard.

Usage::

    python experiments/lost_others.py --jobs 2 --out results/lost_others     # ~10 s

Writes ``summary.json`` (one row per case) and prints the worst case per speed.
"""

from __future__ import annotations

import argparse
import itertools
import json
import multiprocessing
import warnings
from functools import cache
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from _common import RESULTS, print_rows

from qp_psdapf.cli import progress_bar
from qp_psdapf.core.names import GRIPPER_SITE
from qp_psdapf.human import FaceState
from qp_psdapf.human.bodies import HAND_RADIUS, BodyPart, HumanBodies
from qp_psdapf.qp import ControllerConfig, Observation, PsdapfController, TrackedPoint
from qp_psdapf.qp.geometry import pair_distances
from qp_psdapf.qp.limits import robot_collision_geoms
from qp_psdapf.qp.shapes import RobotShapes
from qp_psdapf.robot import READY_QPOS, TiagoOptions
from qp_psdapf.robot.scenes import load_scene

#: The hand's start [m] and where it stops [m], from where the gripper started.
START, STOP = 0.45, 0.05
TICKS = 150


def directions() -> list[tuple[int, int, int]]:
    """The cube's 26 directions less those through the robot (``x < 0``)."""
    cube = itertools.product((-1, 0, 1), repeat=3)
    return [d for d in cube if any(d) and d[0] >= 0]


@cache
def _scene() -> tuple[mujoco.MjModel, RobotShapes]:
    model = load_scene("table", TiagoOptions(visual_meshes=False))
    return model, RobotShapes.from_model(model, list(robot_collision_geoms(model)))


def hand_distance(model: mujoco.MjModel, shapes: RobotShapes, data: mujoco.MjData, hand) -> float:
    """The least surface distance [m] between the arm and a hand at ``hand``."""
    r = len(shapes.geoms)
    distance = np.zeros(r)
    count = pair_distances(
        shapes.geometry, data.geom_xpos, data.geom_xmat,
        hand[None], hand[None], np.array([HAND_RADIUS]), np.ones((r, 1), bool),
        np.array([10.0]), (distance, np.zeros((r, 3)), np.zeros((r, 3)),
                           np.zeros(r, np.intp), np.zeros(r, np.intp)),
    )  # fmt: skip
    return float(distance[:count].min())


def run_case(case: tuple[tuple[int, int, int], float, float, bool]) -> dict[str, Any]:
    """One case: ``(direction, speed [m/s], lost at [s], remembered)``."""
    direction, speed, lost_at, remembered = case
    warnings.simplefilter("ignore")
    model, shapes = _scene()
    controller = PsdapfController(model, ControllerConfig())
    q = np.array(READY_QPOS)
    controller.reset(q)
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    x0 = data.site(GRIPPER_SITE).xpos.copy()
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    far, stop_t = x0 + np.array([1.0, 0.0, 0.3]), (START - STOP) / speed
    closest, fallbacks = np.inf, 0
    for k in range(TICKS):
        t = k * 0.01
        hand = x0 + d * (START - speed * min(t, stop_t))
        velocity = -d * speed if t < stop_t else np.zeros(3)
        given = HumanBodies.of([BodyPart.sphere(hand, HAND_RADIUS, velocity, name="left_hand")])
        if not remembered:
            controller.others.forget()
        observation = Observation(
            t=t, q=q, goal=x0, hand=TrackedPoint(t, far), face=FaceState(t=t),
            others=given if t < lost_at else None,
        )  # fmt: skip
        command = controller.step(observation)
        fallbacks += command.fallback is not None
        q = command.q_target
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        closest = min(closest, hand_distance(model, shapes, data, hand))
    return {
        "direction": list(direction),
        "speed": speed,
        "lost_at": lost_at,
        "remembered": remembered,
        "min_distance_m": closest,
        "fallbacks": fallbacks,
    }


def summary_rows(rows: list[dict[str, Any]], d_min: float) -> list[dict[str, Any]]:
    """Per speed and memory: cases, cases below ``d_min``, the least distance."""
    out = []
    for (speed, remembered), grouped in itertools.groupby(
        sorted(rows, key=lambda r: (r["speed"], not r["remembered"])),
        key=lambda r: (r["speed"], r["remembered"]),
    ):
        group = list(grouped)
        out.append(
            {
                "speed": speed,
                "hand": "remembered" if remembered else "taken as gone",
                "cases": len(group),
                "below_dmin": sum(r["min_distance_m"] < d_min for r in group),
                "min_distance_m": round(min(r["min_distance_m"] for r in group), 4),
                "fallbacks": sum(r["fallbacks"] for r in group),
            }
        )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--speeds", default="0.5,1.0,1.5,2.0", help="hand speeds [m/s]")
    parser.add_argument("--lost-at", type=float, default=0.1, help="when the caller loses it [s]")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    parser.add_argument("--out", type=Path, default=RESULTS / "lost_others")
    args = parser.parse_args(argv)
    speeds = [float(s) for s in args.speeds.split(",")]
    if not speeds or min(speeds) <= 0.0 or args.jobs < 1:
        parser.error("--speeds must be positive and --jobs at least 1")
    cases = [
        (d, s, args.lost_at, remembered)
        for d in directions()
        for s in speeds
        for remembered in (True, False)
    ]
    rows: list[dict[str, Any]] = []
    with progress_bar(len(cases), "lost others") as bar:
        if args.jobs == 1:
            for case in cases:
                rows.append(run_case(case))
                bar.update(1)
        else:
            with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
                for row in pool.imap_unordered(run_case, cases):
                    rows.append(row)
                    bar.update(1)
    d_min = ControllerConfig().separation.d_min
    table = summary_rows(rows, d_min)
    print_rows(table, list(table[0]))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "summary.json").write_text(json.dumps({"summary": table, "cases": rows}, indent=1))
    print(f"written {args.out / 'summary.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
