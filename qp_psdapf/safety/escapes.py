r"""Escape motions of the arm: what it could do the moment a hand comes at it.

An :class:`EscapeMotion` is a fixed motion, fired at one instant and then
followed open loop, as joint-position references for TIAGo's servos
(:class:`~qp_psdapf.robot.servo.ServoReference`), within the joint position,
velocity and acceleration limits (:class:`~qp_psdapf.robot.arm_limits.ArmLimits`):

* ``pose``: to a safe pose, each joint on its own time-optimal profile (full
  acceleration to full speed, braking at full deceleration to stop on the pose):

  .. math::

      v^{des}_j = \operatorname{sign}(e_j)\min\!\left(\dot q_{max,j},
          \sqrt{2 \ddot q_{max,j} |e_j|}\right), \quad
      v_j \leftarrow v_j + \operatorname{clip}(v^{des}_j - v_j, \pm \ddot q_{max,j} \Delta t)

  with :math:`e_j` the distance left to the pose;
* ``stop``: the same profile to where each joint comes to rest braking at full
  deceleration;
* ``cartesian``: the gripper moves ``distance`` along a direction (sideways
  along the table, up, back towards the robot) as fast as the joints allow, by
  damped least-squares differential IK, :math:`\Delta q = J^\top (J J^\top +
  \lambda^2 I)^{-1} \Delta x`, scaled into the velocity and acceleration limits.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.names import GRIPPER_SITE
from ..qp.limits import environment_geoms, robot_collision_geoms
from ..robot import READY_QPOS
from ..robot.arm_limits import ArmLimits

FloatArray = npt.NDArray[np.float64]

#: TIAGo's tucked "home" pose (PAL's play-motion ``home``): the arm folded beside the torso.
HOME_QPOS: tuple[float, ...] = (0.15, 0.20, -1.34, -0.20, 1.94, -1.57, 1.37, 0.0)

#: Gripper points of the safe poses solved by IK: raised, pulled back to the
#: robot's right, and low beside the robot [m].
SAFE_GRIPPER_POINTS: dict[str, tuple[float, float, float]] = {
    "raised": (0.30, -0.25, 1.35),
    "back_right": (0.22, -0.55, 1.00),
    "low_right": (0.30, -0.55, 0.85),
}

#: Directions of the Cartesian escapes (world frame, normalised on use).
CARTESIAN_DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "left": (0.0, 1.0, 0.0),
    "right": (0.0, -1.0, 0.0),
    "up": (0.0, 0.0, 1.0),
    "back": (-1.0, 0.0, 0.0),
    "back_up": (-1.0, 0.0, 1.0),
    "left_up": (0.0, 1.0, 1.0),
    "right_up": (0.0, -1.0, 1.0),
}

#: How far a Cartesian escape takes the gripper [m].
CARTESIAN_DISTANCE = 0.35
#: Cartesian speed a Cartesian escape asks for; the joint limits scale it down [m/s].
CARTESIAN_SPEED = 2.0


@dataclass(frozen=True)
class EscapeMotion:
    """One escape motion.

    Attributes:
        name: Its name in reports (``pose:home``, ``cartesian:left``, ``stop``).
        kind: ``"pose"``, ``"stop"`` or ``"cartesian"``.
        target: The pose (``pose``: 8 joint positions [m, rad]) or the direction
            (``cartesian``: 3 numbers); empty for ``stop``.
        distance: How far a Cartesian escape goes [m].
    """

    name: str
    kind: str
    target: tuple[float, ...] = ()
    distance: float = CARTESIAN_DISTANCE

    def __post_init__(self) -> None:
        if self.kind not in ("pose", "stop", "cartesian"):
            raise ConfigError(f"unknown escape kind {self.kind!r}")
        if self.kind == "pose" and len(self.target) != 8:
            raise ConfigError("a pose escape needs 8 joint positions")
        if self.kind == "cartesian" and (len(self.target) != 3 or not any(self.target)):
            raise ConfigError("a Cartesian escape needs a non-zero direction")

    def references(
        self,
        model: mujoco.MjModel,
        q: FloatArray,
        reference: FloatArray,
        qvel: FloatArray,
        dt: float,
        ticks: int,
        data: mujoco.MjData | None = None,
    ) -> FloatArray:
        """The servo references of the next ``ticks`` control periods, shape (ticks, 8).

        Args:
            model: The scene.
            q: Joint positions when the escape fires [m, rad].
            reference: The servos' reference then [m, rad] (where the motion starts).
            qvel: Joint velocities then [m/s, rad/s].
            dt: Control period [s].
            ticks: Number of periods.
            data: Scratch data of ``model`` for the Cartesian escapes' kinematics
                (allocated when ``None``).
        """
        limits = ArmLimits.from_model(model)
        if self.kind == "cartesian":
            scratch = data if data is not None else mujoco.MjData(model)
            return _cartesian_references(
                model, scratch, limits, q, reference, qvel, self, dt, ticks
            )
        if self.kind == "stop":
            a = limits.acceleration
            target = reference + qvel * np.abs(qvel) / (2.0 * a)
        else:
            target = np.asarray(self.target, dtype=float)
        return time_optimal_references(limits, reference, qvel, limits.clip(target), dt, ticks)


def time_optimal_references(
    limits: ArmLimits,
    start: FloatArray,
    velocity: FloatArray,
    target: FloatArray,
    dt: float,
    ticks: int,
) -> FloatArray:
    """Each joint from ``(start, velocity)`` to rest at ``target`` as fast as its limits allow.

    Within the position and velocity limits always, and within the acceleration
    limits at every tick but the one on which a joint arrives (the last bit of
    distance is closed in that tick, which may ask up to a quarter more deceleration
    for that one tick) or, moving out of its range, stops at its limit.
    """
    p = np.array(start, dtype=float)
    v = np.clip(np.asarray(velocity, dtype=float), -limits.velocity, limits.velocity)
    a, v_max = limits.acceleration, limits.velocity
    out = np.empty((ticks, len(p)))
    for k in range(ticks):
        e = target - p
        # The fastest speed from which braking at a, one tick at a time, still stops
        # on the target: v with v dt + (v - a dt) dt + ... = |e|.
        room = a * dt * (np.sqrt(0.25 + 2.0 * np.abs(e) / (a * dt * dt)) - 0.5)
        desired = np.sign(e) * np.minimum(v_max, room)
        v = v + np.clip(desired - v, -a * dt, a * dt)
        step = v * dt
        arrive = (np.abs(step) >= np.abs(e)) & (np.sign(step) == np.sign(e))
        p = np.where(arrive, target, p + step)
        v = np.where(arrive, 0.0, v)
        clipped = limits.clip(p)  # a joint moving out of its range stops at its limit
        v = np.where(clipped != p, 0.0, v)
        p = clipped
        out[k] = p
    return out


def _cartesian_references(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    limits: ArmLimits,
    q: FloatArray,
    reference: FloatArray,
    qvel: FloatArray,
    escape: EscapeMotion,
    dt: float,
    ticks: int,
) -> FloatArray:
    direction = np.asarray(escape.target, dtype=float)
    direction = direction / np.linalg.norm(direction)
    site = model.site(GRIPPER_SITE).id
    p = np.array(reference, dtype=float)
    v = np.clip(np.asarray(qvel, dtype=float), -limits.velocity, limits.velocity)
    jac = np.zeros((3, model.nv))
    dofs = limits.dofs
    travelled = 0.0
    out = np.empty((ticks, len(p)))
    damping = 1e-2
    for k in range(ticks):
        desired_v = np.zeros_like(p)
        if travelled < escape.distance:
            data.qpos[: len(p)] = p
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            mujoco.mj_jacSite(model, data, jac, None, site)
            j = jac[:, dofs]
            step = min(CARTESIAN_SPEED * dt, escape.distance - travelled)
            dq = j.T @ np.linalg.solve(j @ j.T + damping**2 * np.eye(3), direction * step)
            scale = float(np.min(limits.velocity * dt / np.maximum(np.abs(dq), 1e-12)))
            desired_v = dq * min(1.0, scale) / dt
        change = desired_v - v
        room = limits.acceleration * dt
        ratio = float(np.max(np.abs(change) / room))
        v = v + (change / ratio if ratio > 1.0 else change)
        new = limits.clip(p + v * dt)
        v = (new - p) / dt
        if travelled < escape.distance:
            data.qpos[: len(p)] = new
            before = data.site_xpos[site].copy()
            mujoco.mj_kinematics(model, data)
            travelled += max(float(direction @ (data.site_xpos[site] - before)), 0.0)
            travelled = max(travelled, 0.0)
        p = new
        out[k] = p
    return out


@functools.lru_cache(maxsize=8)
def escape_library(model: mujoco.MjModel) -> tuple[EscapeMotion, ...]:
    """The escapes the oracle tries (cached per model): safe poses, Cartesian moves, a stop."""
    escapes = [
        EscapeMotion("pose:home", "pose", HOME_QPOS),
        EscapeMotion("pose:ready", "pose", READY_QPOS),
    ]
    for name, point in SAFE_GRIPPER_POINTS.items():
        escapes.append(EscapeMotion(f"pose:{name}", "pose", gripper_ik(model, point)))
    for name, direction in CARTESIAN_DIRECTIONS.items():
        escapes.append(EscapeMotion(f"cartesian:{name}", "cartesian", direction))
    escapes.append(EscapeMotion("stop", "stop"))
    return tuple(escapes)


@functools.lru_cache(maxsize=32)
def gripper_ik(
    model: mujoco.MjModel,
    position: tuple[float, float, float],
    start: tuple[float, ...] = READY_QPOS,
    tolerance: float = 2e-3,
) -> tuple[float, ...]:
    """Joint positions (8) that put the gripper at ``position`` [m], from ``start`` (cached).

    mink differential IK with the joint limits, the arm kept 3 cm clear of the table
    and the floor (mink's ``CollisionAvoidanceLimit``), and a light pull to ``start``.

    Raises:
        ConfigError: The point is out of reach (residual above ``tolerance``).
    """
    configuration = mink.Configuration(model)
    q = np.array(start, dtype=float)
    configuration.update(q)
    task = mink.FrameTask(GRIPPER_SITE, "site", position_cost=1.0, orientation_cost=0.0)
    task.set_target(
        mink.SE3.from_rotation_and_translation(mink.SO3.identity(), np.asarray(position))
    )
    posture = mink.PostureTask(model, cost=1e-2)
    posture.set_target(q)
    robot = robot_collision_geoms(model)
    scenery = environment_geoms(model)
    arm = ArmLimits.from_model(model)
    speeds = {name: float(v) for name, v in zip(arm.names, arm.velocity, strict=True)}
    # Small steps at the joints' own speeds: the collision limit is a linearisation.
    limits: list[mink.Limit] = [mink.ConfigurationLimit(model), mink.VelocityLimit(model, speeds)]
    if scenery:
        limits.append(
            mink.CollisionAvoidanceLimit(
                model,
                [([model.geom(g).name for g in robot], [model.geom(g).name for g in scenery])],
                minimum_distance_from_collisions=0.03,
                collision_detection_distance=0.15,
            )
        )
    site = model.site(GRIPPER_SITE).id
    for _ in range(300):
        velocity = mink.solve_ik(configuration, [task, posture], 0.01, "daqp", limits=limits)
        configuration.integrate_inplace(velocity, 0.01)
    error = float(np.linalg.norm(configuration.data.site_xpos[site] - np.asarray(position)))
    if not error <= tolerance or not math.isfinite(error):
        raise ConfigError(f"the gripper cannot reach {position} (residual {error:.3f} m)")
    return tuple(float(v) for v in configuration.q[: len(start)])


__all__ = [
    "CARTESIAN_DIRECTIONS",
    "HOME_QPOS",
    "SAFE_GRIPPER_POINTS",
    "EscapeMotion",
    "escape_library",
    "gripper_ik",
    "time_optimal_references",
]
