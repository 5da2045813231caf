r"""Keep the robot a clearance away from the static scene: the table, the floor.

For a robot–environment pair at distance :math:`d` with gradient
:math:`\nabla d = \partial d / \partial q`, the row is

.. math::

    -\nabla d^\top \Delta q \le \max\big(\xi_e (d - c), 0\big):

a velocity damper with no ISO/TS 15066 terms (the table does not move), and never
infeasible at :math:`\Delta q = 0`: inside the clearance (the servo lagged, or the
scene started there) a row forbids further approach but asks for no recovery, so the
table never forces the elastic problem.

The environment is part of the model, so MuJoCo's own collision pipeline finds the
pairs: one ``mj_collision`` on a private copy of the model in which only robot and
environment geoms collide, with the reach of a tick as the environment's margin, and
``mj_makeConstraint`` for the gradients (``efc_J``), in C.
"""

from __future__ import annotations

from collections.abc import Sequence

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from ...exceptions import ConfigError
from .base import NO_BOUND, RowBlock
from .geoms import collision_only_model, environment_geoms, geom_ids, robot_collision_geoms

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
        reach = self.clearance + float(max_robot_speed) * max_dt / self.gain
        cm = collision_only_model(model, robot, scenery, reach, constraints=True)
        self._collision_model = cm
        self._is_robot = np.zeros(model.ngeom, dtype=bool)
        self._is_robot[robot] = True
        self._geom_names = [
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
            for g in range(model.ngeom)
        ]

        self.G = np.zeros((self.max_rows, model.nv))
        self.h = np.full(self.max_rows, NO_BOUND)
        self.distance = np.zeros(self.max_rows)
        self.n_active = 0
        self._pairs: list[tuple[int, int]] = []

    @property
    def collision_model(self) -> mujoco.MjModel:
        """The private model in which only robot–environment pairs collide."""
        return self._collision_model

    def compute_rows(self, configuration: mink.Configuration, dt: float) -> int:
        """Fill :attr:`G` and :attr:`h` (rows past :attr:`n_active`: 0 and ``NO_BOUND``).

        Note that ``mj_collision`` writes the contacts into ``configuration.data``.

        Returns:
            The number of active rows.
        """
        del dt  # the reach covers any tick up to max_dt
        data = configuration.data
        cm = self._collision_model
        mujoco.mj_collision(cm, data)
        count = 0
        self._pairs = []
        if data.ncon:
            mujoco.mj_makeConstraint(cm, data)
            nefc = data.nefc
            distances = data.efc_pos[:nefc]
            order = np.argsort(distances, kind="stable")[: self.max_rows]
            contact_of_row = data.efc_id
            gradients = data.efc_J.reshape(nefc, self.model.nv)
            gain, clearance = self.gain, self.clearance
            for row in order.tolist():
                c = int(contact_of_row[row])
                g1, g2 = (int(g) for g in data.contact.geom[c])
                robot, other = (g1, g2) if self._is_robot[g1] else (g2, g1)
                d = float(distances[row])
                # efc_J is the gradient of the contact distance in the joints.
                np.negative(gradients[row], out=self.G[count])
                self.h[count] = max(gain * (d - clearance), 0.0)
                self.distance[count] = d
                self._pairs.append((robot, other))
                count += 1
        self.G[count:] = 0.0
        self.h[count:] = NO_BOUND
        self.n_active = count
        return count

    @property
    def row_names(self) -> list[str]:
        """``"clearance:<robot geom>/<environment geom>"`` for each active row."""
        names = self._geom_names
        return [f"clearance:{names[r]}/{names[o]}" for r, o in self._pairs]

    @property
    def row_kind(self) -> list[str]:
        """``"environment"`` for each active row."""
        return ["environment"] * self.n_active

    def row_geoms(self, row: int) -> tuple[int, int] | None:
        """``(robot geom, environment geom)`` of active row ``row``, or ``None``."""
        return self._pairs[row] if row < self.n_active else None


__all__ = ["EnvironmentClearanceLimit"]
