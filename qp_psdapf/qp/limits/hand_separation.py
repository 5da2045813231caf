r"""The separation limit of the first controller: the person through mocap bodies.

:class:`HandSeparationLimit` reads the person from the model's mocap bodies and geom
sizes, and finds the pairs with MuJoCo's collision pipeline on a private model.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ...arm_limits import ArmLimits
from ...exceptions import ConfigError
from ..separation import ProtectiveSeparation
from .base import NO_BOUND
from .geoms import PREDICTED_HAND_GEOM, arm_geoms, geom_ids, human_geoms, robot_collision_geoms

FloatArray = npt.NDArray[np.float64]

_INF = NO_BOUND
#: Contact bit of the arm's geoms in the private collision model (the path's only partner).
_ARM_BIT = 8
#: Largest uncertainty radius a body's rows take [m]: beyond it every pair is in
#: reach anyway, and the detection distance stays finite.
_MAX_UNCERTAINTY = 1.5
_EMPTY = np.zeros(0)
_EMPTY3 = np.zeros((0, 3))
_EMPTY_INT = np.zeros(0, dtype=np.intp)
_EMPTY_BOOL = np.zeros(0, dtype=bool)

_Vec3 = tuple[float, float, float]
#: Rows of one kind: distances, robot geoms, other geoms, unit normals robot -> other,
#: robot witness points.
_Rows = tuple[list[float], list[int], list[int], list[_Vec3], list[_Vec3]]
#: Human rows, environment rows, and their distance gradients d(distance)/dq stacked
#: in that order, shape (rows, nv).
_NearPairs = tuple[_Rows, _Rows, FloatArray]


def _other(pair: Sequence[int], is_robot: Sequence[bool]) -> int:
    """The non-robot geom of a contact pair."""
    return int(pair[1]) if is_robot[pair[0]] else int(pair[0])


def _distance3(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    ax, ay, az = (float(v) for v in np.asarray(a).tolist())
    bx, by, bz = (float(v) for v in np.asarray(b).tolist())
    return math.sqrt((ax - bx) ** 2 + (ay - by) ** 2 + (az - bz) ** 2)


class SeparationRow(NamedTuple):
    """One active row of :class:`HandSeparationLimit`, for reporting and tests.

    Attributes:
        robot_geom: Robot geom id.
        human_geom: Human geom id.
        predicted: Whether the human geom is the predicted hand.
        distance: Surface distance [m] (negative: penetration).
        bound: The protective distance the row keeps, without the robot-speed share [m].
        robot_point: Witness point on the robot [m].
        human_point: Witness point on the human [m].
        normal: Unit vector from the robot point to the human point.
    """

    robot_geom: int
    human_geom: int
    predicted: bool
    distance: float
    bound: float
    robot_point: FloatArray
    human_point: FloatArray
    normal: FloatArray


class HandSeparationLimit(mink.Limit):
    r"""Velocity damper keeping every robot geom away from every human geom.

    For a pair at distance :math:`d` with unit normal :math:`n` from the robot
    witness point :math:`p_r` to the human witness point, the distance after the
    tick, linearised, is

    .. math::

        d^+ \approx d - n^\top J_{p_r}(q)\,\Delta q + n^\top v_h \Delta t

    with :math:`J_{p_r}` the translational Jacobian of the robot point and
    :math:`v_h` the human's velocity (the human's own motion fed forward). The row
    lets the gap to the bound :math:`S_p` close by at most a fraction :math:`\xi`
    per tick, :math:`d^+ - S_p \ge (1 - \xi)(d - S_p)`, with the ISO/TS 15066
    bound :math:`S_p = S_{static} + c_r\, n^\top J_{p_r} \Delta q / \Delta t`
    (:class:`~qp_psdapf.qp.separation.ProtectiveSeparation`; the robot's share grows
    with its approach speed). Rearranged:

    .. math::

        \left(1 + \frac{\xi c_r}{\Delta t}\right) n^\top J_{p_r} \Delta q
            \le \xi\,(d - S_{static}) + n^\top v_h \Delta t

    Only the robot's *closing* speed enters the ISO/TS 15066 robot term
    (:math:`S_r + S_s` grows with :math:`\max(n^\top J \Delta q, 0)`): a robot
    backing away must not shrink its own bound. The row is convex in
    :math:`\Delta q` and, since it binds on the closing side only when
    :math:`h \ge 0` and on the retreating side only when :math:`h < 0`, it is one
    linear row with coefficient :math:`1 + \xi c_r/\Delta t` when :math:`h \ge 0`
    and 1 otherwise.

    The static part of the bound also holds the room the arm needs to *evade*: to
    give way to a body approaching at :math:`v` the witness point must reach
    :math:`v` along :math:`n`, which at the acceleration :math:`a_n` it can reach
    along the normal takes :math:`v^2 / (2 a_n)` more room
    (:meth:`~qp_psdapf.qp.separation.ProtectiveSeparation.evasion_term`), with
    :math:`a_n = \sum_j |\partial d/\partial q_j|\, \ddot q_{max,j}` from the
    joints' acceleration limits (:class:`~qp_psdapf.arm_limits.ArmLimits`). And a
    body whose position is uncertain by :math:`r` (a lost track:
    :meth:`set_body_uncertainty`) has :math:`r` added to its bound.

    Rows for the predicted hand (the paper's :math:`P_{pre}`) treat it as still
    (:math:`v_h = 0`): it is where the hand is expected to be. The hand's *path*
    (a capsule from the hand to where it will be ``horizon`` seconds on at its
    tracked velocity, :meth:`set_hand_path`) is kept away from like a body: from
    inside it, the distance gradient points out of the path, sideways, so the arm
    clears the hand's way instead of backing along it.

    **Detection distance.** A row can only bind when the robot may close its gap by
    more than the row allows, i.e. when

    .. math::

        d < S_{static}(v) + \frac{(1 + \xi c_r/\Delta t)\, v_r \Delta t + v \Delta t}{\xi}

    for the largest human speed :math:`v` (the fastest tracked human body plus a
    margin for acceleration, never less than a hand at full speed
    :attr:`~ProtectiveSeparation.max_human_speed` needs to reach the bound in one
    tick) and the largest robot point speed :math:`v_r`. Pairs farther apart are
    skipped; of the rest, the ``max_rows`` closest make rows.

    **Narrow phase.** By default one ``mj_collision`` on a private copy of the model,
    in which only robot–human pairs collide and the human geoms carry the detection
    distance as contact margin: MuJoCo's own broadphase and distance functions (the
    ones ``mj_geomDistance`` calls) then find every pair within reach, in C, with
    the same distances and witness points. ``narrowphase="geom_distance"`` calls
    ``mj_geomDistance`` once per candidate pair instead (the reference, tested equal).

    Attributes:
        model: The MuJoCo model.
        separation: ISO/TS 15066 parameters.
        gain: :math:`\xi \in (0, 1]`, fraction of the excess distance that may be
            closed per tick [-].
        max_rows: Number of rows (fixed, for the persistent solver).
        max_robot_speed: :math:`v_r` [m/s].
        speed_margin: Added to the fastest measured human speed [m/s].
        detection_distance: The detection distance used at the last computation [m].
        G: Row coefficients, shape ``(max_rows, nv)``; rows past :attr:`n_active` are 0.
        h: Row bounds, shape ``(max_rows,)``; rows past :attr:`n_active` are ``1e30``.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        robot_geoms: Sequence[int | str] | None = None,
        human: Sequence[int | str] | None = None,
        predicted_hand: int | str | None = PREDICTED_HAND_GEOM,
        separation: ProtectiveSeparation | None = None,
        hand_path: int | str | None = None,
        acceleration: npt.ArrayLike | None = None,
        gain: float = 0.1,
        max_rows: int = 8,
        max_robot_speed: float = 1.0,
        speed_margin: float = 0.5,
        narrowphase: str = "collision",
        environment: Sequence[int | str] = (),
        environment_clearance: float = 0.02,
        environment_rows: int = 4,
        environment_gain: float = 0.2,
    ) -> None:
        r"""Build the limit.

        Args:
            model: MuJoCo model with the robot and the person.
            robot_geoms: Robot geoms (default :func:`robot_collision_geoms`).
            human: Human geoms (default :func:`human_geoms`).
            predicted_hand: Geom standing for the predicted hand, or ``None``.
            separation: ISO/TS 15066 parameters (defaults documented there).
            hand_path: Capsule geom standing for the hand's path (:meth:`set_hand_path`),
                or ``None``.
            acceleration: Acceleration limit per degree of freedom, for the evasion
                term [rad/s², m/s²] (default: :class:`~qp_psdapf.arm_limits.ArmLimits`
                of the controlled joints, none for the others).
            gain: Damper gain :math:`\xi` in (0, 1].
            max_rows: Rows kept each tick (the closest pairs).
            max_robot_speed: Largest robot point speed [m/s], for the detection distance.
            speed_margin: Speed added to the fastest measured human body [m/s]; 0.5 m/s
                covers a hand accelerating at 20 m/s² for 25 ms.
            narrowphase: ``"collision"`` (default) or ``"geom_distance"`` (see above).
            environment: Static obstacle geoms (the table, the floor) kept
                ``environment_clearance`` away, found by the same narrow phase call.
                Their rows are :math:`-\nabla d^\top \Delta q \le \max(\xi_e (d -
                c), 0)`: no ISO/TS 15066 terms (the table does not move) and never
                infeasible at :math:`\Delta q = 0`.
            environment_clearance: Distance kept from the environment [m].
            environment_rows: Rows for environment pairs (after the human rows).
            environment_gain: Damper gain for the environment rows [-].
        """
        if not (0.0 < gain <= 1.0 and 0.0 < environment_gain <= 1.0):
            raise ConfigError(f"HandSeparationLimit gains must be in (0, 1], got {gain!r}")
        if environment_rows < 0 or not environment_clearance > 0.0:
            raise ConfigError("environment_rows must be >= 0 and environment_clearance > 0")
        if max_rows < 1:
            raise ConfigError("HandSeparationLimit max_rows must be >= 1")
        if not (max_robot_speed > 0.0 and speed_margin >= 0.0):
            raise ConfigError("HandSeparationLimit needs max_robot_speed > 0 and speed_margin >= 0")
        if narrowphase not in ("collision", "geom_distance"):
            raise ConfigError(
                f"narrowphase must be 'collision' or 'geom_distance', got {narrowphase!r}"
            )
        self.model = model
        self.separation = separation or ProtectiveSeparation()
        self._base_separation = self.separation
        self.extra_delay = 0.0
        self._unseen_speed = 0.0
        self.gain = float(gain)
        self.max_rows = int(max_rows)
        self.max_robot_speed = float(max_robot_speed)
        self.speed_margin = float(speed_margin)
        self.narrowphase = narrowphase

        robot = (
            geom_ids(model, robot_geoms)
            if robot_geoms is not None
            else robot_collision_geoms(model)
        )
        people = geom_ids(model, human) if human is not None else human_geoms(model)
        if not robot or not people:
            raise ConfigError("HandSeparationLimit needs robot and human geoms")
        if set(robot) & set(people):
            raise ConfigError("a geom cannot be both a robot and a human geom")
        self._predicted_geom = (
            -1 if predicted_hand is None else geom_ids(model, [predicted_hand])[0]
        )
        self._path_geom = -1 if hand_path is None else geom_ids(model, [hand_path])[0]
        ghosts = [g for g in (self._predicted_geom, self._path_geom) if g >= 0]
        humans = people + ghosts
        scenery = geom_ids(model, environment) if environment_rows else []
        if set(scenery) & (set(robot) | set(humans)):
            raise ConfigError("environment geoms must be neither robot nor human geoms")
        self.robot_geoms = robot
        self.human_geoms = humans
        self.environment_geoms = scenery
        self.environment_clearance = float(environment_clearance)
        self.environment_rows = int(environment_rows) if scenery else 0
        self.environment_gain = float(environment_gain)
        self._is_environment = [False] * model.ngeom
        for g in scenery:
            self._is_environment[g] = True
        self._is_robot = np.zeros(model.ngeom, dtype=bool)
        self._is_robot[robot] = True
        self._human_bodies = sorted({int(model.geom_bodyid[g]) for g in humans})
        self._body_velocity = np.zeros((model.nbody, 3))
        self._body_speed = dict.fromkeys(self._human_bodies, 0.0)
        self._body_uncertainty = [0.0] * model.nbody
        self._widest_uncertainty = 0.0
        if acceleration is None:
            accel = np.zeros(model.nv)
            try:
                limits = ArmLimits.from_model(model)
                accel[limits.dofs] = limits.acceleration
            except ConfigError:
                pass
        else:
            accel = np.asarray(acceleration, dtype=float)
            if accel.shape != (model.nv,) or not np.all(accel >= 0.0):
                raise ConfigError(f"acceleration limits must be {model.nv} numbers >= 0")
        self.acceleration = accel

        # Reference narrow phase: every robot-human and robot-environment pair (the
        # hand's path with the arm proper only, as in the fast narrow phase).
        arm = set(arm_geoms(model, robot)) if self._path_geom >= 0 else set()
        pairs = [
            (r, h) for r in robot for h in (*humans, *scenery) if h != self._path_geom or r in arm
        ]
        self._g1 = np.array([p[0] for p in pairs], dtype=np.intp)
        self._g2 = np.array([p[1] for p in pairs], dtype=np.intp)
        self._ft_buffer = np.zeros((len(pairs), 6))

        # Fast narrow phase: a private model where only robot-human pairs collide.
        self._collision_model = copy.copy(model)
        cm = self._collision_model
        cm.geom_contype[:] = 0
        cm.geom_conaffinity[:] = 0
        cm.geom_margin[:] = 0.0
        cm.geom_gap[:] = 0.0
        cm.geom_contype[robot] = 1
        cm.geom_conaffinity[humans] = 1
        if self._path_geom >= 0:
            # The hand's path is kept from the arm proper only: the torso and the head
            # cannot get out of a hand's way, and a path that runs on into them would
            # only spend rows and slack on what no motion changes.
            cm.geom_contype[arm_geoms(model, robot)] |= _ARM_BIT
            cm.geom_conaffinity[self._path_geom] = _ARM_BIT
        if scenery:
            # A pair can bind once the robot may close its gap to the clearance within
            # a tick: v_r dt > gain (d - clearance), with dt up to 20 ms.
            reach = self.environment_clearance + self.max_robot_speed * 0.02 / self.environment_gain
            cm.geom_conaffinity[scenery] = 1
            cm.geom_margin[scenery] = reach
            for g in scenery:
                body = model.geom_bodyid[g]
                cm.body_margin[body] = max(cm.body_margin[body], reach)
        cm.geom_condim[:] = 1  # frictionless: one constraint row (the normal) per contact
        cm.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
        cm.opt.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
        disable = mujoco.mjtDisableBit
        cm.opt.disableflags &= ~int(disable.mjDSBL_CONTACT)
        cm.opt.disableflags |= int(disable.mjDSBL_LIMIT) | int(disable.mjDSBL_EQUALITY)
        cm.opt.disableflags |= int(disable.mjDSBL_FRICTIONLOSS)
        # The broadphase filters bodies by the union of their geoms' bits, computed
        # at compile time: recompute it for the new settings.
        cm.body_contype[:] = 0
        cm.body_conaffinity[:] = 0
        for g in range(model.ngeom):
            cm.body_contype[model.geom_bodyid[g]] |= cm.geom_contype[g]
            cm.body_conaffinity[model.geom_bodyid[g]] |= cm.geom_conaffinity[g]
        self._human_geom_ids = np.array(humans, dtype=np.intp)
        self._human_body_ids = np.array(self._human_bodies, dtype=np.intp)
        self.detection_distance = -1.0
        self._fastest_seen = 0.0
        self._base_detection = self.required_detection_distance(0.05, 0.01)
        self._set_detection_distance(self._base_detection)

        nv = model.nv
        self.n_rows = self.max_rows + self.environment_rows
        self.G = np.zeros((self.n_rows, nv))
        self.h = np.full(self.n_rows, _INF)
        self.n_active = 0
        self.n_environment = 0
        self._rows: tuple = ()
        self._env_rows: tuple = ()
        self._geom_body = model.geom_bodyid.tolist()
        self._is_robot_list = self._is_robot.tolist()
        self._body_velocity_list = [(0.0, 0.0, 0.0)] * model.nbody

    # -- settings --------------------------------------------------------------------

    def required_detection_distance(self, human_speed: float, dt: float) -> float:
        """The detection distance for a fastest human body at ``human_speed`` [m]."""
        sep = self.separation
        v = human_speed + self.speed_margin
        robot_step = (
            (1.0 + self.gain * sep.robot_speed_coefficient / dt) * self.max_robot_speed * dt
        )
        binding = sep.static_part(v) + sep.evasion_cap + (robot_step + v * dt) / self.gain
        v_max = sep.max_human_speed
        literal = sep.static_part(v_max) + sep.evasion_cap + (v_max + self.max_robot_speed) * dt
        return max(binding, literal if human_speed >= v_max else 0.0, sep.floor)

    def _set_detection_distance(self, distance: float, force: bool = False) -> None:
        close = abs(distance - self.detection_distance) < 0.01
        if not force and close and distance <= self.detection_distance:
            return  # within a centimetre below: keep the (larger) margin, skip the writes
        cm = self._collision_model
        cm.geom_margin[self._human_geom_ids] = distance
        cm.body_margin[self._human_body_ids] = distance
        self.detection_distance = float(distance)

    def set_predicted_radius(self, radius: float) -> None:
        """Set the radius of the predicted-hand sphere [m] (widened when the face is lost)."""
        g = self._predicted_geom
        if g < 0:
            return
        if not radius > 0.0:
            raise ConfigError(f"predicted hand radius must be > 0, got {radius!r}")
        for model in (self.model, self._collision_model):
            model.geom_size[g, 0] = radius
            model.geom_rbound[g] = radius

    def set_extra_delay(self, delay: float, human_acceleration: float = 10.0) -> None:
        """Lengthen the reaction time :math:`T_r` by ``delay`` [s] (a slower perception).

        The bound's human and robot terms and the detection distance grow with it, and
        a body may be that much faster than seen: its approach speed in :math:`S_h`
        gains ``human_acceleration`` [m/s²] times ``delay``, whether it was seen moving
        or not (unknown means dangerous). Changes under 5 ms are ignored.
        """
        delay = max(float(delay), 0.0)
        if not math.isfinite(delay) or abs(delay - self.extra_delay) < 0.005:
            return
        self.extra_delay = delay
        self._unseen_speed = max(float(human_acceleration), 0.0) * delay
        base = self._base_separation
        self.separation = dataclasses.replace(base, reaction_time=base.reaction_time + delay)
        self._fastest_seen = -1.0  # recompute the detection distance at the next rows

    def set_body_uncertainty(self, body: int, radius: float) -> None:
        """Add ``radius`` [m] to the bound of every row of a human body (0: none).

        The reachable set of a hand the tracker lost: the bound grows with it, and
        so does the detection distance.
        """
        radius = float(radius)
        if not (radius >= 0.0):
            raise ConfigError(f"uncertainty radius must be >= 0, got {radius!r}")
        radius = min(radius, _MAX_UNCERTAINTY)
        if radius == self._body_uncertainty[body]:
            return
        self._body_uncertainty[body] = radius
        widest = max(self._body_uncertainty[b] for b in self._human_bodies)
        self._widest_uncertainty = widest
        self._set_detection_distance(self._base_detection + widest, force=True)

    def set_hand_path(self, start: FloatArray, end: FloatArray, radius: float) -> bool:
        """Shape the hand-path capsule from ``start`` to ``end`` with ``radius`` [m].

        Writes the capsule's size (and bounding volumes) into the model and the
        private collision model; the caller moves its mocap body to
        :func:`capsule_pose`. Returns ``False`` (and does nothing) without a path geom.
        """
        g = self._path_geom
        if g < 0:
            return False
        half = 0.5 * _distance3(start, end)
        size = self._collision_model.geom_size[g]
        if abs(size[1] - half) < 1e-3 and size[0] == radius:
            return True  # within a millimetre: keep the writes for a real change
        for model in (self.model, self._collision_model):
            model.geom_size[g, 0] = radius
            model.geom_size[g, 1] = max(half, 1e-4)
            model.geom_rbound[g] = radius + half
            model.geom_aabb[g, 3:] = (radius, radius, radius + half)
        return True

    @property
    def collision_model(self) -> mujoco.MjModel:
        """The private model in which only robot–human and robot–environment pairs collide."""
        return self._collision_model

    @property
    def path_body(self) -> int:
        """Body of the hand-path capsule (-1 without one)."""
        return int(self.model.geom_bodyid[self._path_geom]) if self._path_geom >= 0 else -1

    def set_body_velocity(self, velocities: Mapping[str, npt.ArrayLike]) -> None:
        """Set the world velocity of human bodies (others stay still) [m/s]."""
        for name, velocity in velocities.items():
            body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
            if body < 0:
                raise ConfigError(f"model has no body {name!r}")
            self.set_body_velocity_by_id(body, np.asarray(velocity, dtype=float))

    def set_body_velocity_by_id(self, body: int, velocity: FloatArray) -> None:
        """Fast path of :meth:`set_body_velocity` for the control tick."""
        self._body_velocity[body] = velocity
        vx, vy, vz = velocity.tolist()
        self._body_velocity_list[body] = (vx, vy, vz)
        self._body_speed[body] = math.sqrt(vx * vx + vy * vy + vz * vz)

    # -- rows ------------------------------------------------------------------------

    def compute_rows(self, configuration: mink.Configuration, dt: float) -> int:
        """Fill :attr:`G`, :attr:`h` and the row records.

        Rows ``[0, n_active)`` are the closest robot–human pairs, rows
        ``[max_rows, max_rows + n_environment)`` the closest robot–environment
        pairs; every other row is relaxed (``G = 0``, ``h = 1e30``).

        Returns:
            The number of active human rows.
        """
        data = configuration.data
        fastest = max(self._body_speed.values(), default=0.0)
        if fastest > self._fastest_seen or fastest < self._fastest_seen - 0.1:
            self._fastest_seen = max(fastest, 0.0)
            self._base_detection = self.required_detection_distance(fastest + 0.05, dt)
            self._set_detection_distance(self._base_detection + self._widest_uncertainty)
        near = (
            self._near_pairs_collision(data)
            if self.narrowphase == "collision"
            else self._near_pairs_distance(data)
        )
        G, h = self.G, self.h
        if near is None:
            self.n_active = self.n_environment = 0
            G[:] = 0.0
            h[:] = _INF
            self._rows = self._env_rows = ()
            return 0
        human, scenery, gradient = near
        count, n_env = len(human[0]), len(scenery[0])
        # Per-row scalars in plain floats: cheaper than numpy for a few rows.
        sep = self.separation
        k_human = sep.reaction_time + sep.stopping_time
        constant = sep.intrusion + sep.human_uncertainty + sep.robot_uncertainty
        speed_floor, bound_floor = max(sep.min_human_speed, 0.0), sep.floor
        gain = self.gain
        geom_body = self._geom_body
        speed = self._body_velocity_list
        predicted_geom = self._predicted_geom
        dist, _g_robot, g_human, normal, _point = human
        uncertainty = self._body_uncertainty
        unseen_speed = self._unseen_speed
        robot_coefficient = gain * sep.robot_speed_coefficient / dt
        # The acceleration each row's witness point can reach along its normal.
        reach = (np.abs(gradient[:count]) @ self.acceleration).tolist()
        bounds = []
        coefficients: list[float] = []
        for row in range(count):
            other = g_human[row]
            n = normal[row]
            body = geom_body[other]
            if other == predicted_geom:
                closing = 0.0  # the predicted hand is where the hand will be: still
            else:
                v = speed[body]
                closing = n[0] * v[0] + n[1] * v[1] + n[2] * v[2]  # > 0: moving away
            approach = -closing if -closing > speed_floor else speed_floor
            # What a late perception may not have seen yet: any body, moving or not, may
            # have sped up towards the robot since its last measurement.
            approach += unseen_speed
            bound = k_human * approach + constant + sep.evasion_term(approach, reach[row])
            bound = max(bound, bound_floor) + uncertainty[body]
            bounds.append(bound)
            h_row = gain * (dist[row] - bound) + closing * dt
            h[row] = h_row
            # Only the robot's closing speed enlarges the bound (see the class docstring).
            coefficients.append(-1.0 - robot_coefficient if h_row >= 0.0 else -1.0)
        np.multiply(gradient[:count], np.array(coefficients)[:, None], out=G[:count])
        G[count : self.max_rows] = 0.0
        h[count : self.max_rows] = _INF
        start = self.max_rows
        if n_env:
            clearance, env_gain = self.environment_clearance, self.environment_gain
            np.negative(gradient[count:], out=G[start : start + n_env])
            # Inside the clearance (the servo lagged, or the scene started there) a row
            # forbids further approach but asks for no recovery, so standing still stays
            # feasible: the table must never force the elastic problem.
            h[start : start + n_env] = [max(env_gain * (d - clearance), 0.0) for d in scenery[0]]
        G[start + n_env :] = 0.0
        h[start + n_env :] = _INF
        self.n_active = count
        self.n_environment = n_env
        self._rows = (*human, bounds) if count else ()
        self._env_rows = scenery if n_env else ()
        return count

    @property
    def row_predicted(self) -> npt.NDArray[np.bool_]:
        """Whether each active human row is a predicted-hand row."""
        if not self.n_active:
            return _EMPTY_BOOL
        return np.array([g == self._predicted_geom for g in self._rows[2]], dtype=bool)

    def predicted_rows(self) -> list[int]:
        """Indices of the active rows that belong to the predicted hand."""
        if not self.n_active:
            return []
        pg = self._predicted_geom
        return [i for i, g in enumerate(self._rows[2]) if g == pg]

    def path_rows(self) -> list[int]:
        """Indices of the active rows that belong to the hand's path capsule."""
        if not self.n_active or self._path_geom < 0:
            return []
        pg = self._path_geom
        return [i for i, g in enumerate(self._rows[2]) if g == pg]

    def min_measured_distance(self) -> float:
        """Smallest distance among the active rows of measured human geoms [m] (``inf``: none)."""
        if not self.n_active:
            return math.inf
        pg = self._predicted_geom
        pairs = zip(self._rows[0], self._rows[2], strict=True)
        return min((d for d, g in pairs if g != pg), default=math.inf)

    @property
    def row_distance(self) -> FloatArray:
        """Surface distance of each active human row [m]."""
        return np.array(self._rows[0], dtype=float) if self.n_active else _EMPTY

    @property
    def row_robot_geom(self) -> list[int]:
        """Robot geom of each active human row."""
        return list(self._rows[1]) if self.n_active else []

    @property
    def row_human_geom(self) -> list[int]:
        """Human geom of each active human row."""
        return list(self._rows[2]) if self.n_active else []

    def row_geoms(self, row: int) -> tuple[int, int] | None:
        """``(robot geom, other geom)`` of row ``row`` of :attr:`G`, or ``None`` if inactive."""
        if row < self.max_rows:
            return (self._rows[1][row], self._rows[2][row]) if row < self.n_active else None
        row -= self.max_rows
        if row < self.n_environment:
            return self._env_rows[1][row], self._env_rows[2][row]
        return None

    def _near_pairs_collision(self, data: mujoco.MjData) -> _NearPairs | None:
        r"""The closest pairs within reach, from MuJoCo's collision and constraint code.

        ``mj_collision`` finds the pairs (frictionless contacts, ``condim = 1``) and
        ``mj_makeConstraint`` the gradients of their distances :math:`\partial d /
        \partial q` (``efc_J``), both in C. Returns ``None`` when no pair is within
        reach.
        """
        cm = self._collision_model
        mujoco.mj_collision(cm, data)
        if data.ncon == 0:
            return None
        mujoco.mj_makeConstraint(cm, data)
        nefc = data.nefc
        efc_dist = data.efc_pos.tolist()
        contact_of_row = data.efc_id.tolist()
        contact = data.contact
        geoms = contact.geom.tolist()
        frames = contact.frame.tolist()
        positions = contact.pos.tolist()
        is_robot, is_environment = self._is_robot_list, self._is_environment
        human: _Rows = ([], [], [], [], [])
        scenery: _Rows = ([], [], [], [], [])
        room_h, room_e = self.max_rows, self.environment_rows
        chosen_h: list[int] = []
        chosen_e: list[int] = []
        # The most binding pairs first: a body whose position is uncertain (a lost
        # track) binds at its distance less its uncertainty.
        if self._widest_uncertainty > 0.0:
            uncertainty, body_of = self._body_uncertainty, self._geom_body
            key = [
                efc_dist[r] - uncertainty[body_of[_other(geoms[contact_of_row[r]], is_robot)]]
                for r in range(nefc)
            ]
            order = sorted(range(nefc), key=key.__getitem__)
        else:
            order = sorted(range(nefc), key=efc_dist.__getitem__)
        for row in order:
            c = contact_of_row[row]
            g1, g2 = geoms[c]
            robot_first = is_robot[g1]
            other = g2 if robot_first else g1
            if is_environment[other]:
                if len(chosen_e) == room_e:
                    continue
                target, chosen = scenery, chosen_e
            else:
                if len(chosen_h) == room_h:
                    if len(chosen_e) == room_e:
                        break
                    continue
                target, chosen = human, chosen_h
            f = frames[c]
            p = positions[c]
            d = efc_dist[row]
            half = 0.5 * d
            # MuJoCo's normal points from geom1 to geom2; the contact point is mid-way.
            n = (f[0], f[1], f[2]) if robot_first else (-f[0], -f[1], -f[2])
            target[0].append(d)
            target[1].append(g1 if robot_first else g2)
            target[2].append(other)
            target[3].append(n)
            target[4].append((p[0] - n[0] * half, p[1] - n[1] * half, p[2] - n[2] * half))
            chosen.append(row)
        if not chosen_h and not chosen_e:
            return None
        gradient = data.efc_J.reshape(nefc, self.model.nv)[chosen_h + chosen_e]
        return human, scenery, gradient

    def _near_pairs_distance(self, data: mujoco.MjData) -> _NearPairs | None:
        """Same as :meth:`_near_pairs_collision`, one ``mj_geomDistance`` per pair (reference)."""
        model = self.model
        cm = self._collision_model
        xpos = data.geom_xpos
        diff = xpos[self._g1] - xpos[self._g2]
        rbound = model.geom_rbound
        gap = np.sqrt(np.einsum("ij,ij->i", diff, diff)) - (rbound[self._g1] + rbound[self._g2])
        reach = cm.geom_margin[self._g2]  # the detection distance of each pair's other geom
        found = []
        for idx in np.flatnonzero(gap <= reach).tolist():
            ft = self._ft_buffer[idx]
            distmax = float(reach[idx])
            d = mujoco.mj_geomDistance(
                model, data, int(self._g1[idx]), int(self._g2[idx]), distmax, ft
            )
            if d < distmax:
                found.append((float(d), idx))
        # The most binding first, as in the fast narrow phase.
        uncertainty, body_of = self._body_uncertainty, self._geom_body
        found.sort(key=lambda f: f[0] - uncertainty[body_of[int(self._g2[f[1]])]])
        human: _Rows = ([], [], [], [], [])
        scenery: _Rows = ([], [], [], [], [])
        jac = np.zeros((3, model.nv))
        gradients: tuple[list, list] = ([], [])
        for d, idx in found:
            other = int(self._g2[idx])
            env = self._is_environment[other]
            target = scenery if env else human
            if len(target[0]) == (self.environment_rows if env else self.max_rows):
                continue
            ft = self._ft_buffer[idx]
            n = ft[3:] - ft[:3]
            norm = float(np.linalg.norm(n))
            if norm < 1e-12:  # touching: no direction from the witness points, use the centres
                n = xpos[other] - xpos[self._g1[idx]]
                norm = max(float(np.linalg.norm(n)), 1e-12)
            if d < 0.0:  # penetrating: mj_geomDistance's witness points swap sides
                norm = -norm
            n = n / norm
            robot = int(self._g1[idx])
            point = ft[:3].copy()
            mujoco.mj_jac(model, data, jac, None, point, int(model.geom_bodyid[robot]))
            # d(distance)/dq: the robot point moving along -n closes the gap.
            gradients[1 if env else 0].append(-(n @ jac))
            target[0].append(d)
            target[1].append(robot)
            target[2].append(other)
            target[3].append(tuple(n.tolist()))
            target[4].append(tuple(point.tolist()))
        rows = gradients[0] + gradients[1]
        if not rows:
            return None
        return human, scenery, np.array(rows)

    @property
    def rows(self) -> list[SeparationRow]:
        """The active rows of the last :meth:`compute_rows`, one record each."""
        if not self.n_active:
            return []
        dist, g_robot, g_human, normal, robot_point, bounds = self._rows
        records = []
        for i in range(self.n_active):
            n = np.array(normal[i])
            p = np.array(robot_point[i])
            records.append(
                SeparationRow(
                    int(g_robot[i]),
                    int(g_human[i]),
                    g_human[i] == self._predicted_geom,
                    float(dist[i]),
                    float(bounds[i]),
                    p,
                    p + n * dist[i],
                    n,
                )
            )
        return records

    def compute_qp_inequalities(
        self, configuration: mink.Configuration, dt: float
    ) -> mink.Constraint:
        """The active human and environment rows as a mink constraint (inactive when none)."""
        count = self.compute_rows(configuration, dt)
        active = list(range(count)) + list(range(self.max_rows, self.max_rows + self.n_environment))
        if not active:
            return mink.Constraint()
        return mink.Constraint(G=self.G[active], h=self.h[active])


__all__ = ["HandSeparationLimit", "SeparationRow"]
