r"""Keep the robot a clearance away from the static scene: the table, the floor.

For a robot–environment pair at distance :math:`d` with gradient
:math:`\nabla d = \partial d / \partial q`, the row is

.. math::

    -\nabla d^\top \Delta q \le \max\big(\xi_e (d - c), 0\big):

a velocity damper with no ISO/TS 15066 terms (the table does not move), and never
infeasible at :math:`\Delta q = 0`: inside the clearance (the servo lagged, or the
scene started there) a row forbids further approach but asks for no recovery, so the
table never forces the elastic problem.

The pairs come from the same compiled kernels as the person's
(:mod:`~qp_psdapf.qp.geometry`), with the roles turned round: the environment's geoms
are the shapes (boxes, planes) and the robot's geoms, each as the capsule that holds it
(:mod:`~qp_psdapf.qp.bounding_capsules`), the moving parts.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from ..bounding_capsules import BoundingCapsules
from ..geometry import pair_buffers
from ..gradients import JointChains
from ..shapes import RobotShapes
from .base import ENVIRONMENT, NO_BOUND, RowBlock
from .fused_rows import environment_rows
from .geoms import environment_geoms, geom_ids, robot_collision_geoms

FloatArray = npt.NDArray[np.float64]


class EnvironmentClearanceLimit(RowBlock):
    r"""The rows of the module docstring, for the closest robot–environment pairs.

    Args:
        model: The MuJoCo model with the robot and its static scene.
        robot_geoms: Robot geoms (default :func:`robot_collision_geoms`).
        environment: Static obstacle geoms (default :func:`environment_geoms`).
        clearance: :math:`c`, the distance kept [m]; 0.02.
        gain: :math:`\xi_e \in (0, 1]` [-]; 0.2.
        max_rows: Rows kept each tick (the closest pairs); 4.
        max_robot_speed: Largest robot point speed [m/s], for the reach of a tick.
        max_dt: Longest tick the reach must cover [s]; 0.02.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        robot_geoms: Sequence[int | str] | None = None,
        environment: Sequence[int | str] | None = None,
        clearance: float = 0.02,
        gain: float = 0.2,
        max_rows: int = 4,
        max_robot_speed: float = 1.0,
        max_dt: float = 0.02,
    ) -> None:
        if not 0.0 < gain <= 1.0:
            raise ConfigError(f"EnvironmentClearanceLimit gain must be in (0, 1], got {gain!r}")
        if max_rows < 1 or not clearance > 0.0:
            raise ConfigError("EnvironmentClearanceLimit needs max_rows >= 1 and clearance > 0")
        robot = (
            geom_ids(model, robot_geoms)
            if robot_geoms is not None
            else robot_collision_geoms(model)
        )
        scenery = (
            geom_ids(model, environment) if environment is not None else environment_geoms(model)
        )
        if set(scenery) & set(robot):
            raise ConfigError("environment geoms must not be robot geoms")
        self.model = model
        self.robot_geoms = robot
        self.environment_geoms = scenery
        self.clearance = float(clearance)
        self.gain = float(gain)
        self.max_rows = int(max_rows)
        self.n_rows = self.max_rows
        # A pair can bind once the robot may close its gap to the clearance within a
        # tick: v_r dt > gain (d - clearance).
        self.reach = self.clearance + float(max_robot_speed) * max_dt / self.gain
        self.shapes = RobotShapes.from_model(model, scenery, planes=True)
        self.capsules = BoundingCapsules.from_model(model, robot)
        self.chains = JointChains.from_model(model)
        self._geom_names = [
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
            for g in range(model.ngeom)
        ]
        r, e = len(robot), len(scenery)
        self._start = np.zeros((r, 3))
        self._end = np.zeros((r, 3))
        self._reach = np.full(r, self.reach)
        self._allowed = np.ones((e, r), dtype=bool)
        size = max(r * e, 1)
        self._buffers = pair_buffers(size)
        self._distance, self._point, self._normal, self._shape, self._part = self._buffers
        self._segments = (self._start, self._end)
        self._chosen = np.zeros(self.max_rows, dtype=np.intp)

        self.G = np.zeros((self.max_rows, model.nv))
        self.h = np.full(self.max_rows, NO_BOUND)
        self.distance = np.zeros(self.max_rows)
        self.kinds = np.full(self.max_rows, ENVIRONMENT, dtype=np.intp)
        self.n_active = 0
        self._arguments: tuple[Any, ...] = ()
        self._own_arguments: tuple[Any, ...] = ()
        self._arguments_data: mujoco.MjData | None = None

    def compute_rows(self, configuration: mink.Configuration, dt: float) -> int:
        """Fill :attr:`G` and :attr:`h` (rows past :attr:`n_active`: 0 and ``NO_BOUND``).

        Returns:
            The number of active rows.
        """
        del dt  # the reach covers any tick up to max_dt
        count = environment_rows(*self.row_arguments(configuration.data))
        self.n_active = count
        return count

    def row_arguments(self, data: mujoco.MjData, shared: bool = True) -> tuple[Any, ...]:
        """:func:`~.fused_rows.environment_rows`' arguments for ``data``: arrays or views.

        Built once. Without ``shared``, as :func:`~qp_psdapf.qp.assembly_kernel.assemble_tick`
        takes them: without the geoms' poses and the joints (the person's rows pass
        them), with the rows' kinds.
        """
        if self._arguments_data is not data:
            capsules, shapes, chains = self.capsules, self.shapes, self.chains
            own = (
                capsules.geoms, capsules.bodies, capsules.local_start, capsules.local_end,
                capsules.radius,
            )  # fmt: skip
            outputs = (*self._segments, *self._buffers, self._chosen, self.G, self.h)
            limits = (self.clearance, self.gain)
            views = (data.geom_xpos, data.geom_xmat)
            rows = (self._allowed, self._reach)
            joints = (chains.chain, *chains.joints(data))
            self._arguments = (
                *shapes.geometry,
                *own,
                *views,
                *rows,
                *joints,
                *limits,
                *outputs,
                self.distance,
            )
            self._own_arguments = (
                *shapes.geometry,
                *own,
                *rows,
                *limits,
                *outputs,
                self.distance,
                self.kinds,
            )
            self._arguments_data = data
        return self._arguments if shared else self._own_arguments

    def _pair(self, row: int) -> tuple[int, int]:
        """``(robot geom, environment geom)`` of active row ``row``."""
        i = int(self._chosen[row])
        return int(self.capsules.geoms[self._part[i]]), int(self.shapes.geoms[self._shape[i]])

    @property
    def row_names(self) -> list[str]:
        """``"clearance:<robot geom>/<environment geom>"`` for each active row."""
        return [self.row_name(row) for row in range(self.n_active)]

    def row_name(self, row: int) -> str:
        """:attr:`row_names`' entry ``row``, made alone (the diagnostics name a few rows)."""
        robot, other = self._pair(row)
        return f"clearance:{self._geom_names[robot]}/{self._geom_names[other]}"

    def row_geoms(self, row: int) -> tuple[int, int] | None:
        """``(robot geom, environment geom)`` of active row ``row``, or ``None``."""
        return self._pair(row) if row < self.n_active else None


__all__ = ["EnvironmentClearanceLimit"]
