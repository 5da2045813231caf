"""The closed loop shared by the planner tests: a point end effector and its scene."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from qp_psdapf.human import FaceState, HandState
from qp_psdapf.planners import PlainApf, PlannerStep, Psdapf, Sdapf, TaskSpacePlanner

DT = 0.01  # 100 Hz
START = np.array([0.0, 0.0, 0.0])
GOAL = np.array([0.8, 0.0, 0.0])  # across the table
ALL = [PlainApf, Sdapf, Psdapf]
NORMAL = FaceState(t=0.0)


class Run:
    """Result of one closed loop: the path and what the planner reported."""

    def __init__(self) -> None:
        self.path: list[np.ndarray] = []
        self.steps: list[PlannerStep] = []
        self.hands: list[np.ndarray] = []

    @property
    def reached(self) -> bool:
        return bool(self.steps) and self.steps[-1].reached

    def min_distance(self, point: np.ndarray | None = None) -> float:
        if point is not None:
            return min(float(np.linalg.norm(x - point)) for x in self.path)
        return min(
            float(np.linalg.norm(x - h)) for x, h in zip(self.path[1:], self.hands, strict=True)
        )


def run(
    planner: TaskSpacePlanner,
    hand: Callable[[float], HandState | None] = lambda t: None,
    face: Callable[[float], FaceState | None] = lambda t: None,
    ticks: int = 1000,
    start: np.ndarray = START,
    goal: np.ndarray = GOAL,
) -> Run:
    out = Run()
    x = start.copy()
    planner.reset(x)
    out.path.append(x)
    for k in range(ticks):
        t = k * DT
        h = hand(t)
        step = planner.plan(x, goal, h, face(t), dt=DT)
        x = step.waypoint
        out.path.append(x)
        out.steps.append(step)
        out.hands.append(h.position if h is not None else np.full(3, np.inf))
        if step.reached:
            break
    return out


def static_hand(position: list[float]) -> Callable[[float], HandState]:
    state = HandState(t=0.0, position=np.array(position), velocity=np.zeros(3))
    return lambda t: state


# Hand centre 2 cm off the straight line: a 5 cm hand sphere blocks the straight path.
HAND_ON_PATH = [0.4, 0.02, 0.0]
HAND_RADIUS = 0.05
# Stated bound: at least 15 cm between end effector and hand centres, i.e. 10 cm of
# clearance from a 5 cm hand (the defaults keep about 19 cm).
SEPARATION_BOUND = 0.15
