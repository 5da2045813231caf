"""What the controller reads and answers each tick: observations and commands."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..core.exceptions import DataError, ObservationError
from ..human import FaceState, OpenFaceFrame
from ..human.bodies import HumanBodies

FloatArray = npt.NDArray[np.float64]


class TrackedPoint(NamedTuple):
    """A tracked point of the person.

    Attributes:
        t: Time of the measurement [s] (the controller's clock).
        position: World position [m], shape (3,).
        velocity: World velocity [m/s], shape (3,); ``None``: the controller
            differentiates successive positions. With a tracker (the default) the
            hand's, the head's and the elbow's velocities are their tracks', and this
            is not used.
    """

    t: float
    position: npt.ArrayLike
    velocity: npt.ArrayLike | None = None


class Observation(NamedTuple):
    """What the controller perceives at one tick.

    Attributes:
        t: Current time [s].
        q: Joint positions, ``model.nq`` values [rad, m].
        goal: Gripper goal position [m], shape (3,).
        hand: The tracked hand centre.
        elbow: The tracked elbow (the forearm runs from the hand to it), or ``None``.
        head: The tracked head centre, or ``None``.
        face: A new OpenFace frame, a ready face state, or ``None`` (no new frame
            this tick: the last one holds until it is ``max_face_age`` old).
        others: Further body parts, already tracked (where they are at this tick,
            their velocities and uncertainties): the other hand, a second person.
            Each is guarded like the hand; ``hand``, ``elbow`` and ``head`` are the
            shorthand for the first person's tracked hand. A measured part missing
            from a later tick is taken as lost, not gone: it is kept where it was last
            given, its uncertainty growing at the tracker's ``max_speed``, until it is
            given again or ``controller.others.forget(person)`` says that person left
            (:mod:`~qp_psdapf.qp.remembered_parts`).
        qdot: The joints' measured velocities, ``model.nv`` values [rad/s, m/s], or
            ``None``: the joints' change since the last tick over its period (the arm
            taken to move as commanded at the first tick, after a gap of more than
            :data:`~qp_psdapf.qp.controller.MAX_RATE_GAP`, or when ``nq != nv``).
            With them, a robot point the arm carries towards a person faster than it
            was commanded (the servos' lag, the momentum of an escape) is kept farther
            from them.
    """

    t: float
    q: npt.ArrayLike
    goal: npt.ArrayLike
    hand: TrackedPoint
    elbow: TrackedPoint | None = None
    head: TrackedPoint | None = None
    face: OpenFaceFrame | FaceState | None = None
    others: HumanBodies | None = None
    qdot: npt.ArrayLike | None = None


class TickTiming(NamedTuple):
    """Wall time of the parts of one tick [µs].

    Attributes:
        human_us: Observation checks, face state, the person's tracking, prediction
            and parts.
        kinematics_us: The parts into the separation limit, forward kinematics, the
            inputs of the speed and step rules, the motion bounds and the forces at
            the gripper (and, without the assembly's compiled call, their run).
        assembly_us: QP assembly (tasks, limits), distances included; with the compiled
            call, the rules, bounds and forces too, and the kept active set tried
            (:mod:`~qp_psdapf.qp.kept_set`).
        solve_us: The QP solver (next to nothing when the kept active set answered in
            the assembly's call).
        total_us: The whole tick, from the observation to the command.
        distances_us: Robot–human distances and their gradients (part of assembly); with
            the assembly in one compiled call, that call (the objective, bounds and
            fields too).
    """

    human_us: float
    kinematics_us: float
    assembly_us: float
    solve_us: float
    total_us: float
    distances_us: float = 0.0


class Command(NamedTuple):
    r"""The controller's answer for one tick.

    Attributes:
        t: Time of the observation [s].
        dq: Joint displacement over the tick [rad, m].
        qdot: Joint velocity ``dq / dt`` [rad/s, m/s].
        q_target: Position targets ``q + dq`` [rad, m].
        velocity_scale: :math:`s`, scale of the joint velocity limits [-].
        speed: The P-SDAPF speed :math:`V` [m/s].
        step_size: The P-SDAPF step :math:`S` [m].
        ee_bound: The gripper's speed bound, :math:`\min(V, S/t_m)` [m/s].
        active_constraints: Names of the constraints tight at the solution.
        slack: Largest separation slack used [m] (0 when every bound holds).
        min_separation: Smallest robot–human surface distance among the rows [m]
            (``inf`` when no pair is near).
        predicted_hand: :math:`P_{pre}` [m], or ``None``.
        net_force: The P-SDAPF net force :math:`F_{att} + \lambda F_{rep} + \lambda F_{rev}`
            at the gripper [m/s].
        elastic: Whether this tick solved the elastic problem: the hand came in faster
            than the damper allows, so the psychological limits were lifted and the
            separation rows given slack (see :class:`~qp_psdapf.qp.solver.PsdapfQP`).
        face: The face state used.
        fallback: Why the QP answer was not used (``None`` when it was).
        status: The solver status.
        reached: Whether the gripper is within ``goal_tolerance`` of the goal.
        timing: Wall time of the tick's parts.
        hand_state: The hand tracker's state: ``"tracking"``, ``"lost"`` (the
            reachable set grows) or ``"none"`` (never seen: holding still).
        hand_uncertainty: Radius of the hand's reachable set beyond the usual [m].
    """

    t: float
    dq: FloatArray
    qdot: FloatArray
    q_target: FloatArray
    velocity_scale: float
    speed: float
    step_size: float
    ee_bound: float
    active_constraints: tuple[str, ...]
    slack: float
    min_separation: float
    predicted_hand: FloatArray | None
    net_force: FloatArray
    elastic: bool
    face: FaceState
    fallback: str | None
    status: str
    reached: bool
    timing: TickTiming
    hand_state: str = "tracking"
    hand_uncertainty: float = 0.0


_FLOAT64 = np.dtype(np.float64)  # compared with ==: pybind11 and numba make dtypes of their own


def all_finite(array: FloatArray) -> bool:
    """Whether every entry is finite (a list sum: cheaper than numpy on a few values)."""
    return math.isfinite(sum(array.tolist()))


def checked_vector(name: str, value: npt.ArrayLike, size: int) -> FloatArray:
    """``value`` as ``size`` floats; :class:`~qp_psdapf.core.exceptions.ObservationError` if not."""
    if type(value) is np.ndarray and value.dtype == _FLOAT64 and value.shape == (size,):
        return value
    try:
        array = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as error:
        raise ObservationError(f"{name} must be {size} numbers, got {value!r}") from error
    if array.shape != (size,):
        raise ObservationError(f"{name} must have {size} values, got shape {np.shape(value)}")
    return array


def checked_time(name: str, value: object) -> float:
    """``value`` as a float [s]; :class:`~qp_psdapf.core.exceptions.ObservationError` if no number.

    A number that is not finite is returned as it is: what it means (a measurement
    not believed, say) is for the caller to decide.
    """
    if not isinstance(value, (str, bytes)):
        try:
            return float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            pass
    raise ObservationError(f"{name} must be a number of seconds, got {value!r}")


def checked_observation(
    observation: Observation, previous_t: float | None, nq: int, nv: int | None = None
) -> tuple[float, FloatArray, FloatArray, FloatArray, HumanBodies | None, FloatArray | None]:
    """``(t, q, goal, hand position, others, qdot)`` of a well-formed observation.

    Everything is checked before anything is used, so a refused observation changes
    no state of the controller.

    Args:
        observation: This tick's observation.
        previous_t: The previous tick's time [s] (``None``: the first tick).
        nq: Number of joint positions.
        nv: Number of joint velocities (``None``: ``nq``).

    Raises:
        ObservationError: Not an :class:`Observation`; a time that is no number, not
            finite or not after ``previous_t``; ``q`` or ``goal`` of the wrong size or
            not finite; ``hand`` not a :class:`TrackedPoint` (``elbow``, ``head`` one or
            ``None``), its time (or theirs) no number or its position not 3 numbers;
            ``qdot`` of the wrong size or not finite; ``face`` of
            another type; ``others`` not a valid
            :class:`~qp_psdapf.human.bodies.HumanBodies` (it is returned with the
            arrays' types the compiled rows read).
    """
    if not isinstance(observation, Observation):
        raise ObservationError(f"an observation must be an Observation, got {observation!r}")
    # A time's common case, a float, is taken as it is: every tick's.
    obs_t = observation.t
    if type(obs_t) is not float:
        obs_t = checked_time("observation.t", obs_t)
    if not math.isfinite(obs_t):
        raise ObservationError(f"observation time must be finite, got {observation.t!r}")
    if previous_t is not None and not obs_t > previous_t:
        raise ObservationError(
            f"observation time {obs_t:.6f} s is not after the previous tick's {previous_t:.6f} s"
        )
    q = checked_vector("q", observation.q, nq)
    goal = checked_vector("goal", observation.goal, 3)
    if not (math.isfinite(sum(q.tolist())) and math.isfinite(sum(goal.tolist()))):
        raise ObservationError("q and goal must be finite")
    qdot = observation.qdot
    if qdot is not None:
        qdot = checked_vector("qdot", qdot, nq if nv is None else nv)
        if not math.isfinite(sum(qdot.tolist())):
            raise ObservationError("qdot must be finite (or None: not measured)")
    hand_position = _checked_points(observation)
    face = observation.face
    if face is not None and not isinstance(face, (FaceState, OpenFaceFrame)):
        raise ObservationError(
            f"observation.face must be an OpenFaceFrame, a FaceState or None, got {face!r}"
        )
    others = observation.others
    if others is not None:
        if not isinstance(others, HumanBodies):
            raise ObservationError(f"observation.others must be HumanBodies, got {others!r}")
        try:
            others = others.checked()
        except DataError as error:
            raise ObservationError(f"observation.others: {error}") from None
    return obs_t, q, goal, hand_position, others, qdot


def _checked_points(observation: Observation) -> FloatArray:
    """The hand's position, once the hand, the elbow and the head are checked."""
    hand = observation.hand
    if not isinstance(hand, TrackedPoint):
        raise ObservationError(f"observation.hand must be a TrackedPoint, got {hand!r}")
    if type(hand.t) is not float:
        checked_time("hand.t", hand.t)
    position = checked_vector("hand.position", hand.position, 3)
    elbow, head = observation.elbow, observation.head
    if not (elbow is None or isinstance(elbow, TrackedPoint)) or not (
        head is None or isinstance(head, TrackedPoint)
    ):
        raise ObservationError(
            f"observation.elbow and .head must be TrackedPoints or None, got {elbow!r}, {head!r}"
        )
    for name, point in (("elbow", elbow), ("head", head)):
        if point is not None and type(point.t) is not float:
            checked_time(f"{name}.t", point.t)
    return position


__all__ = [
    "Command",
    "Observation",
    "TickTiming",
    "TrackedPoint",
    "all_finite",
    "checked_observation",
    "checked_time",
    "checked_vector",
]
