"""Small builders shared by the QP tests."""

from __future__ import annotations

import warnings

import mink
import mujoco
import numpy as np
import qpsolvers

from qp_psdapf.human import FaceState
from qp_psdapf.human.bodies import HumanBodies
from qp_psdapf.qp import Observation, PsdapfController, TrackedPoint

GOAL = np.array([0.62, -0.15, 0.86])


def observation(
    t: float,
    q: np.ndarray,
    hand: np.ndarray,
    hand_velocity: np.ndarray | None = None,
    goal: np.ndarray = GOAL,
    face: FaceState | None = None,
) -> Observation:
    hand = np.asarray(hand, dtype=float)
    velocity = np.zeros(3) if hand_velocity is None else np.asarray(hand_velocity, dtype=float)
    return Observation(
        t=t,
        q=q,
        goal=goal,
        hand=TrackedPoint(t, hand, velocity),
        elbow=TrackedPoint(t, hand + np.array([0.25, 0.0, 0.0])),
        face=FaceState(t=t) if face is None else face,
    )


def gripper(model: mujoco.MjModel, q: np.ndarray) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    return data.site("gripper").xpos.copy()


def place_hand(configuration: mink.Configuration, hand: np.ndarray, q: np.ndarray) -> None:
    """Put the human hand mocap at ``hand`` in a mink configuration and update kinematics."""
    model = configuration.model
    data = configuration.data
    data.mocap_pos[model.body_mocapid[model.body("human_hand").id]] = hand
    data.mocap_pos[model.body_mocapid[model.body("human_hand_predicted").id]] = [0.0, 0.0, -100.0]
    configuration.update(q)


def run(
    controller: PsdapfController,
    q: np.ndarray,
    hand_at,
    ticks: int,
    goal: np.ndarray = GOAL,
    face_at=None,
):
    """Kinematic closed loop: q += dq each tick; yields (t, q, command)."""
    dt = controller.config.dt
    previous = None
    for k in range(ticks):
        t = k * dt
        hand = np.asarray(hand_at(t), dtype=float)
        velocity = np.zeros(3) if previous is None else (hand - previous) / dt
        previous = hand
        face = None if face_at is None else face_at(t)
        command = controller.step(observation(t, q, hand, velocity, goal, face))
        q = command.q_target
        yield t, q, command


def one_part_pairs(model, data, geoms, start, end, radius, reach=10.0, allowed=True):
    """qp.geometry.pair_distances for one body part against ``geoms``.

    Returns ``(count, distance, robot point, normal)`` of the pairs found.
    """
    from qp_psdapf.qp.geometry import pair_distances
    from qp_psdapf.qp.shapes import RobotShapes

    shapes = RobotShapes.from_model(model, list(geoms))
    r = len(shapes.geoms)
    distance, point, normal = np.zeros(r), np.zeros((r, 3)), np.zeros((r, 3))
    count = pair_distances(
        shapes.geometry, data.geom_xpos, data.geom_xmat,
        np.asarray(start, dtype=float)[None], np.asarray(end, dtype=float)[None],
        np.array([float(radius)]), np.full((r, 1), allowed), np.array([float(reach)]),
        (distance, point, normal, np.zeros(r, np.intp), np.zeros(r, np.intp)),
    )  # fmt: skip
    return count, distance[:count], point[:count], normal[:count]


def sphere_distance(model, data, geoms, q, centre, radius=0.045) -> float:
    """The least surface distance [m] between ``geoms`` at joints ``q`` and a sphere."""
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    _, distance, _, _ = one_part_pairs(model, data, geoms, centre, centre, radius)
    return float(distance.min())


def solve_from_scratch(problem: qpsolvers.Problem, solver: str) -> np.ndarray:
    """The problem solved from scratch by a qpsolvers back end (OSQP: tight tolerances)."""
    options = {"eps_abs": 1e-10, "eps_rel": 1e-10, "polish": True, "max_iter": 200000}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # qpsolvers' dense-to-sparse conversion notice
        solution = qpsolvers.solve_problem(
            problem, solver=solver, **(options if solver == "osqp" else {})
        )
    assert solution.found, solver
    return np.asarray(solution.x)


#: No bound, as the QP's rows write it.
INF = 1e30


def random_qp(rng: np.random.Generator, n: int = 8, m: int = 30):
    """A strictly convex QP whose optimum leaves some rows active (box rows first)."""
    root = rng.normal(size=(n, n))
    P = root @ root.T + 0.1 * np.eye(n)
    q = rng.normal(size=n) * 5.0
    A = np.vstack([np.eye(n), rng.normal(size=(m - n, n))])
    lower = np.concatenate([-np.ones(n), np.full(m - n, -INF)])
    upper = np.concatenate([np.ones(n), rng.uniform(0.0, 1.0, m - n)])
    return P, q, A, lower, upper


def exact_qp(P, q, A, lower, upper):
    """The optimum and its multipliers (OSQP's sign convention), by DAQP."""
    import daqp

    n = P.shape[0]
    bounded = np.ascontiguousarray(A[n:])
    sense = np.zeros(len(upper), dtype=np.intc)
    x, _, flag, info = daqp.solve(P, q, bounded, upper.copy(), lower.copy(), sense)
    assert flag == 1
    x, y = np.asarray(x), np.asarray(info["lam"])  # the box first, as in A
    assert np.abs(P @ x + q + A.T @ y).max() < 1e-9  # OSQP's sign convention
    return x, y


def varied_face(t: float) -> FaceState:
    """A head turn (a prediction), then a lost face, then a neutral one."""
    if 0.5 <= t < 0.8:
        return FaceState(t=t, attention=1, a_h=0.6, turn_direction=np.array([1.0, 0.0]))
    if 1.2 <= t < 1.4:
        return FaceState(t=t, valid=False, e_x=1, attention=1, lost_reason="lost")
    return FaceState(t=t)


def varied_stream(x0: np.ndarray, ticks: int, dt: float):
    """``(t, observation without q)``: the ways a tick may differ from the last one.

    A hand coming at the gripper, slowing, speeding and leaving (the detection
    distance's window); a head turn and a lost face (the predicted hand comes and
    goes); a stretch of missing hand measurements (the track coasts, then is lost);
    one late tick (the reaction time's lateness); others for a few ticks.
    """
    t, previous = 0.0, None
    for k in range(ticks):
        t += 4.0 * dt if k == 90 else dt
        s = min(t, 2.4)
        hand = x0 + np.array([0.45 - 0.35 * s + 0.1 * np.sin(6.0 * s), 0.1 * np.cos(3.0 * s), 0.05])
        velocity = np.zeros(3) if previous is None else (hand - previous) / dt
        previous = hand
        seen = hand if not 1.6 <= t < 1.75 else np.full(3, np.nan)
        others = HumanBodies.hand(x0 + np.array([0.5, 0.3, 0.1])) if 1.9 <= t < 2.0 else None
        yield t, Observation(
            t=t, q=np.zeros(0), goal=x0 + np.array([0.05, -0.1, 0.0]),
            hand=TrackedPoint(t, seen, velocity),
            elbow=TrackedPoint(t, hand + np.array([0.25, 0.0, 0.0])),
            head=TrackedPoint(t, x0 + np.array([0.6, 0.0, 0.4])), face=varied_face(t),
            others=others,
        )  # fmt: skip
