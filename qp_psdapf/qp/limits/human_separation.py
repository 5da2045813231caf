r"""Keep every robot geom at the protective distance from every part of every person.

The person reaches the limit as a value (:class:`~qp_psdapf.human.bodies.HumanBodies`,
through :meth:`HumanSeparationLimit.update`), so it works in stock mink::

    limit = HumanSeparationLimit(model)
    limit.update(HumanBodies.hand(hand_position, hand_velocity))
    dq = mink.solve_ik(configuration, tasks, dt, "daqp", limits=[..., limit]) * dt
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, cast

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from ...human.bodies import PART_KINDS, HumanBodies
from ...human.tracking import MAX_HAND_ACCELERATION
from ...robot.arm_limits import dof_accelerations
from ..geometry import pair_buffers
from ..gradients import JointChains
from ..separation import ProtectiveSeparation
from ..shapes import RobotShapes
from .base import NO_BOUND, RowBlock
from .fused_rows import fastest_speed, human_rows
from .geoms import arm_geoms, default_robot_geoms, geom_ids
from .part_layouts import Layout, PartLayouts
from .row_constants import RowConstants
from .separation_rows import HumanSeparationRow

FloatArray = npt.NDArray[np.float64]

#: How far past the robot a part's uncertainty counts in its rows [m]: a set reaching
#: farther past the nearest robot point counts as reaching this far (every pair is in
#: reach anyway, and the rows' numbers stay in range).
MAX_UNCERTAINTY = 1.5


class HumanSeparationLimit(RowBlock):
    r"""A velocity damper keeping every robot geom away from every body part.

    For a pair at distance :math:`d`, with unit normal :math:`n` from the robot witness
    point :math:`p_r` towards the part and the part moving at :math:`v_h`, the distance
    after the tick, linearised, is
    :math:`d^+ \approx d - n^\top J_{p_r} \Delta q + n^\top v_h \Delta t`. The row lets
    the gap to the protective distance :math:`S_p` close by at most a fraction
    :math:`\xi` per tick, with the ISO/TS 15066 bound
    :math:`S_p = S_{static} + c_r\, \max(n^\top J_{p_r} \Delta q, 0) / \Delta t` (only
    the robot's *closing* speed counts: an arm backing away must not shrink its own
    bound):

    .. math::

        \left(1 + \frac{\xi c_r}{\Delta t}\right) n^\top J_{p_r} \Delta q
            \le \xi\,(d - S_{static}) + n^\top v_h \Delta t
        \quad (h \ge 0; \text{coefficient } 1 \text{ when } h < 0),

    where :math:`S_{static} = \max(v (T_r + T_s) + C + Z_d + Z_r + v^2/(2\eta a_n),\
    d_{min} + Z_d + Z_r) + u`: :math:`v` the part's approach speed (at least
    :math:`v_{max}` for a part said to be faster, :mod:`.separation_rows`; plus the
    speed it may have gained unseen, :math:`a_{h,max}` times the perception's extra delay,
    and for a part approaching, the lag of its tracked speed, up to
    :math:`a_{h,max} \tau_{lag}`: :func:`~qp_psdapf.qp.separation.approach_lag`),
    :math:`v^2/(2\eta a_n)` the room the arm needs to reach that speed along :math:`n`
    at the acceleration :math:`a_n = \sum_j |\partial d/\partial q_j|\, \ddot q_{max,j}`
    its joints allow (:meth:`~ProtectiveSeparation.evasion_term`), and :math:`u` the
    part's uncertainty (a lost track's reachable set). Inside the maximum, the arm's
    carry-on :math:`c_r \max(n^\top J_{p_r} \dot q_m - \max(n^\top J_{p_r} \dot q_c, 0),
    0)` counts the robot's share for the speed the arm is *measured* to close at
    (:math:`\dot q_m`) past the one it was last commanded (:math:`\dot q_c`): the
    servos' lag, or the momentum of an escape the command has already turned from
    (:meth:`set_robot_motion`; none until it is called).

    Predicted parts are kept from as if still (:math:`v_h = 0`); path parts (where a
    moving part sweeps next) by the arm proper only. Of the pairs within the detection
    distance (:meth:`detection_distance`, plus each part's uncertainty), the
    ``max_rows`` closest (distance less uncertainty) make rows.

    In a hard QP (stock ``mink.solve_ik``) a row the robot cannot keep, such as a part
    coming at the torso faster than the lift moves, makes the problem infeasible and
    mink raises ``NoSolutionFound``: guard the geoms that can give way
    (``robot_geoms=arm_geoms(model, robot_collision_geoms(model))``), or solve with
    :class:`~qp_psdapf.qp.solver.PsdapfQP`, whose elastic problem lets such rows yield
    while the arm stands still or leaves.

    Args:
        model: The robot's MuJoCo model (the person need not be in it).
        robot_geoms: Robot geoms kept away (default: the TIAGo collision geoms that
            move with the torso, or every colliding geom of a moving body).
        path_geoms: The robot geoms a path part is kept from (default: the arm's, or
            every robot geom).
        separation: ISO/TS 15066 parameters (its :attr:`~ProtectiveSeparation.d_min` is
            the floor).
        gain: Damper gain :math:`\xi \in (0, 1]` [-]; 0.4, the controller's.
        max_rows: Rows kept each tick (the closest pairs).
        max_robot_speed: Largest robot point speed [m/s], for the detection distance.
        speed_margin: Added to the fastest part's speed for the detection distance
            [m/s]; 0.5 m/s is what a hand gains in 20 ms at 25 m/s².
        acceleration: Acceleration limit per degree of freedom, for the evasion term
            [rad/s², m/s²] (default: the URDF's for TIAGo's controlled joints
            (:class:`~qp_psdapf.robot.arm_limits.ArmLimits`), none for other models).
        human_acceleration: :math:`a_{h,max}`, for the speed a part may gain during
            the perception's extra delay [m/s²]; 25 (the tracker's ``MAX_HAND_ACCELERATION``).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        robot_geoms: Sequence[int | str] | None = None,
        path_geoms: Sequence[int | str] | None = None,
        separation: ProtectiveSeparation | None = None,
        gain: float = 0.4,
        max_rows: int = 8,
        max_robot_speed: float = 1.0,
        speed_margin: float = 0.5,
        acceleration: npt.ArrayLike | None = None,
        human_acceleration: float = MAX_HAND_ACCELERATION,
    ) -> None:
        if not 0.0 < gain <= 1.0:
            raise ConfigError(f"HumanSeparationLimit gain must be in (0, 1], got {gain!r}")
        if max_rows < 1:
            raise ConfigError("HumanSeparationLimit max_rows must be >= 1")
        if not (max_robot_speed > 0.0 and speed_margin >= 0.0 and human_acceleration >= 0.0):
            raise ConfigError(
                "HumanSeparationLimit needs max_robot_speed > 0, speed_margin >= 0 "
                "and human_acceleration >= 0"
            )
        self.model = model
        #: The rows' constants, and the home of the parameters they come from.
        self.constants = RowConstants(
            separation or ProtectiveSeparation(), float(gain), float(max_robot_speed),
            float(speed_margin), float(human_acceleration),
        )  # fmt: skip
        self.max_rows = self.n_rows = int(max_rows)

        robot = (
            geom_ids(model, robot_geoms) if robot_geoms is not None else default_robot_geoms(model)
        )
        if not robot:
            raise ConfigError("HumanSeparationLimit needs robot geoms")
        self.shapes = RobotShapes.from_model(model, robot)
        path = (
            geom_ids(model, path_geoms) if path_geoms is not None else arm_geoms(model, robot)
        ) or robot
        self._layouts = PartLayouts(np.isin(self.shapes.geoms, path))
        self.chains = JointChains.from_model(model)
        self.acceleration = dof_accelerations(model, acceleration)
        #: The joints' measured velocity and the last command's [rad/s, m/s], (2, nv):
        #: the arm carried on past its command (the rows' carry-on term).
        self.robot_velocity = np.zeros((2, model.nv))
        self._geom_names = [
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, int(g)) or f"geom{g}"
            for g in self.shapes.geoms
        ]

        nv = model.nv
        self.G = np.zeros((self.max_rows, nv))
        self.h = np.full(self.max_rows, NO_BOUND)
        self.bound = np.zeros(self.max_rows)
        self.kinds = np.zeros(self.max_rows, dtype=np.intp)
        self.n_active = 0
        self.bodies = HumanBodies()
        self.every_part = False
        self._names: tuple[str, ...] = ()
        self._layout: Layout | None = None
        self._allowed = np.zeros((len(robot), 0), dtype=bool)
        self._reserve(0)
        self._chosen = np.zeros(0, dtype=np.intp)
        self._chosen_buffer = np.zeros(self.max_rows, dtype=np.intp)
        self._budget, self._asked = self.max_rows, cast("int | None", None)
        self._closest_measured = np.full(1, math.inf)
        self._reach_override: float | None = None
        self._arguments: tuple[tuple[Any, ...], ...] = ()
        self._fixed_arguments: tuple[Any, ...] = ()
        self._arguments_data: mujoco.MjData | None = None
        self._warm_up()

    def set_robot_motion(self, measured: FloatArray | None, commanded: FloatArray) -> None:
        """The joints' measured velocity and the last command's [rad/s, m/s], for the carry-on.

        Args:
            measured: ``model.nv`` values, or ``None`` (not measured: the arm taken to
                move as commanded, no carry-on).
            commanded: ``model.nv`` values: the velocity the last tick commanded.
        """
        motion = self.robot_velocity
        motion[1] = commanded
        motion[0] = commanded if measured is None else measured

    @property
    def separation(self) -> ProtectiveSeparation:
        """The ISO/TS 15066 parameters (:class:`~.row_constants.RowConstants`' own)."""
        return self.constants.separation

    @property
    def gain(self) -> float:
        r"""The damper gain :math:`\xi` [-]."""
        return self.constants.gain

    @property
    def max_robot_speed(self) -> float:
        """The largest robot point speed, for the detection distance [m/s]."""
        return self.constants.max_robot_speed

    @property
    def speed_margin(self) -> float:
        """Added to the fastest part's speed for the detection distance [m/s]."""
        return self.constants.speed_margin

    @property
    def human_acceleration(self) -> float:
        """:math:`a_{h,max}`, for the speed a part may gain unseen [m/s²]."""
        return self.constants.human_acceleration

    def _warm_up(self) -> None:
        """Compile (or load from numba's cache) the kernels now, not at the first tick."""
        configuration = mink.Configuration(self.model)
        far = np.full(3, 1e3)
        self.update(HumanBodies.hand(far))
        self._reach_override = 1e4
        self.compute_rows(configuration, 0.01)
        self._reach_override = None
        self.update(HumanBodies())

    # -- the person ----------------------------------------------------------------

    def update(
        self,
        bodies: HumanBodies,
        *,
        trusted: bool = False,
        rows: int | None = None,
        every_part: bool = False,
    ) -> None:
        """Take the people's body parts for the next rows.

        Args:
            bodies: Everybody's parts at this tick.
            trusted: Skip :meth:`HumanBodies.checked` (the controller's own parts,
                built by its compiled code, and ``others`` it checked already).
            rows: How many of the ``max_rows`` rows these parts may use (default all).
            every_part: Give each tracked part's nearest pair a row before the others
                (more than one hand: one hand's long path through the arm must not
                take every row from the other; :func:`~.fused_rows.choose_rows_per_part`).

        Raises:
            DataError: Malformed parts (:meth:`HumanBodies.check`): the compiled
                rows index without bounds checks, so they are refused here.
        """
        self.every_part = bool(every_part)
        if trusted and bodies is self.bodies and rows == self._asked:
            return  # the last tick's value again: its arrays hold this tick's parts
        if not trusted:
            bodies = bodies.checked()
        self.bodies, self._asked = bodies, rows
        budget = self.max_rows if rows is None else min(max(int(rows), 1), self.max_rows)
        if budget != self._budget:
            self._budget, self._arguments_data = budget, None  # the kernel's chosen rows
        layout = self._layouts.layout_of(bodies, trusted)
        if layout == self._layout:
            return  # the same parts as last tick: names, pairs and buffers hold
        self._layout = layout
        self._names, self._allowed = self._layouts.names_and_pairs(layout, bodies)
        self._reserve(len(bodies.names))

    def _reserve(self, parts: int) -> None:
        size = max(len(self.shapes.geoms) * parts, 1)
        if getattr(self, "_distance", np.zeros(0)).shape[0] >= size:
            return
        self._buffers = pair_buffers(size)
        self._distance, self._point, self._normal, self._shape, self._part = self._buffers
        self._arguments_data = None  # the kernel's buffers changed

    # -- rows ----------------------------------------------------------------------

    def detection_distance(self, human_speed: float, dt: float) -> float:
        """Distance beyond which a pair cannot bind within a tick [m].

        :meth:`~.row_constants.RowConstants.detection_distance` at the parts' extra delay.
        """
        return self.constants.detection_distance(human_speed, dt, self.bodies.extra_delay)

    def compute_rows(self, configuration: mink.Configuration, dt: float) -> int:
        """Fill :attr:`G` and :attr:`h` (rows past :attr:`n_active`: 0 and ``NO_BOUND``).

        ``configuration`` must have its kinematics up to date (mink's
        ``Configuration.update`` does it).

        Returns:
            The number of active rows.
        """
        if self.bodies.radius.shape[0] == 0:
            self._clear(0)
            return 0
        arguments = self.row_arguments(configuration.data, dt)
        return self.rows_written(human_rows(*arguments))

    def row_arguments(self, data: mujoco.MjData, dt: float) -> tuple[Any, ...]:
        """:func:`~.fused_rows.human_rows`' arguments: this tick's parts, ``data``'s kinematics.

        Call :meth:`rows_written` with what it returns.
        """
        geometry, kinematics, outputs = self._kernel_arguments(data)
        *parts, allowed, detection, reach_cap, params = self.tick_row_arguments(dt)
        return (
            *geometry, *parts, allowed, detection, reach_cap, *kinematics, params, *outputs
        )  # fmt: skip

    def fixed_row_arguments(self, data: mujoco.MjData) -> tuple[Any, ...]:
        """The arguments that stay from tick to tick: shapes, ``data``'s views, outputs.

        In :func:`~.fused_rows.human_rows`' order; the same tuple until the buffers or
        the rows' budget change.
        """
        self._kernel_arguments(data)
        return self._fixed_arguments

    def tick_row_arguments(self, dt: float) -> tuple[Any, ...]:
        """This tick's: the parts, their pairs, the detection distance, the rows' parameters."""
        parts = self.bodies
        velocity = parts.velocity
        params, detection = self.constants.at(fastest_speed(velocity), dt, parts.extra_delay)
        if self._reach_override is not None:  # the warm-up: every kernel must run
            detection = self._reach_override
        return (
            parts.start, parts.end, parts.radius, velocity, parts.uncertainty, parts.kind,
            self._allowed, detection, MAX_UNCERTAINTY, self.every_part, params,
        )  # fmt: skip

    def rows_written(self, k: int) -> int:
        """Take the ``k`` rows the kernel wrote; return ``k``."""
        self._chosen = self._chosen_buffer[:k]  # this tick's rows (the next overwrite them)
        self.n_active = k
        return k

    def _kernel_arguments(self, data: mujoco.MjData) -> tuple[tuple[Any, ...], ...]:
        """The kernel's fixed arguments for ``data`` (arrays and views), built once."""
        if self._arguments_data is not data:
            shapes, chains = self.shapes, self.chains
            self._arguments = (
                (*shapes.geometry, shapes.bodies, data.geom_xpos, data.geom_xmat),
                (chains.chain, *chains.joints(data), self.acceleration, self.robot_velocity),
                (
                    *self._buffers, self._chosen_buffer[: self._budget], self.G, self.h,
                    self.bound, self.kinds, self._closest_measured,
                ),
            )  # fmt: skip
            self._fixed_arguments = tuple(a for group in self._arguments for a in group)
            self._arguments_data = data
        return self._arguments

    def _clear(self, k: int) -> None:
        self.G[k:] = 0.0
        self.h[k:] = NO_BOUND
        self.n_active = k
        if k == 0:
            self._chosen = np.zeros(0, dtype=np.intp)

    # -- what the rows are ---------------------------------------------------------

    @property
    def row_names(self) -> list[str]:
        """``"separation:<robot geom>/<part>"`` for each active row."""
        shapes = self._shape[self._chosen].tolist()
        parts = self._part[self._chosen].tolist()
        return [
            f"separation:{self._geom_names[s]}/{self._names[j]}"
            for s, j in zip(shapes, parts, strict=True)
        ]

    def row_name(self, row: int) -> str:
        """:attr:`row_names`' entry ``row``, made alone (the diagnostics name a few rows)."""
        i = int(self._chosen[row])
        return f"separation:{self._geom_names[self._shape[i]]}/{self._names[self._part[i]]}"

    def min_measured_distance(self) -> float:
        """Smallest distance among the active rows of measured parts [m] (``inf``: none)."""
        return float(self._closest_measured[0]) if self.n_active else math.inf

    @property
    def rows(self) -> list[HumanSeparationRow]:
        """The active rows of the last :meth:`compute_rows`, one record each."""
        records = []
        for row, i in enumerate(self._chosen.tolist()):
            j = int(self._part[i])
            n, p, d = self._normal[i].copy(), self._point[i].copy(), float(self._distance[i])
            geom, kind = int(self.shapes.geoms[self._shape[i]]), PART_KINDS[self.bodies.kind[j]]
            records.append(
                HumanSeparationRow(geom, j, kind, d, float(self.bound[row]), p, p + n * d, n)
            )
        return records


__all__ = ["MAX_UNCERTAINTY", "HumanSeparationLimit", "HumanSeparationRow"]
