"""The attraction to the goal: a residual task on the gripper site."""

from __future__ import annotations

import mink
import mujoco
import numba
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from ...core.names import GRIPPER_SITE
from ...core.python_minmax import py_max, py_min
from .objective_term import ObjectiveParts, ObjectiveTerm
from .sites import site_id
from .term_parameters import ATTRACTION, TermParameter, row_layout

FloatArray = npt.NDArray[np.float64]

#: The attraction's row (:func:`~.term_parameters.row_layout`), as
#: :func:`attraction_row` reads it.
ATTRACTION_ROW = (("gain", 0), ("lm_damping", 0), ("cost", 3), ("goal", 3))
_LAYOUT, _SIZE = row_layout(ATTRACTION_ROW)
_GAIN, _LM_DAMPING, _COST, _GOAL = (_LAYOUT[name].start for name, _ in ATTRACTION_ROW)


class GoalAttractionTask(mink.Task, ObjectiveTerm):
    r"""Attraction of the ``gripper`` site to the goal position (paper's :math:`F_{att}`).

    .. math::

        e(q) = x(q) - x_g, \qquad J(q) = J_p(q), \qquad
        \alpha = \sigma\, k_{att} \Delta t

    so that the task's first-order dynamics :math:`J \Delta q = -\alpha e` is the
    attractive force :math:`F_{att} = k_{att}(x_g - x)` applied for one tick, scaled
    by :math:`\sigma`. The error is in the world frame (unlike mink's
    :class:`~mink.FrameTask`, whose error is a body twist).

    Attributes:
        site: Site name.
        k_att: Attraction gain :math:`k_{att}` [1/s].
        goal: Goal position :math:`x_g` [m] (kept in :attr:`row`, as are ``cost``,
            ``gain`` and ``lm_damping``).
    """

    row_kind = ATTRACTION
    cost = TermParameter()
    gain = TermParameter()
    lm_damping = TermParameter()
    goal = TermParameter()

    def __init__(
        self,
        model: mujoco.MjModel,
        cost: float = 1.0,
        k_att: float = 1.0,
        site: str = GRIPPER_SITE,
    ) -> None:
        """Build the task.

        Args:
            model: MuJoCo model.
            cost: Weight :math:`w_a` of the position residual [1/m].
            k_att: Attraction gain :math:`k_{att}` [1/s] (> 0).
            site: The end-effector site.
        """
        if not cost > 0.0:
            raise ConfigError(f"GoalAttractionTask cost must be > 0, got {cost!r}")
        if not k_att > 0.0:
            raise ConfigError(f"GoalAttractionTask k_att must be > 0, got {k_att!r}")
        self.row_layout = _LAYOUT
        self.row = np.zeros(_SIZE)
        super().__init__(cost=np.full(3, float(cost)), gain=0.0)
        self.model = model
        self.site = site
        self.site_id = site_id(model, site)
        self.k_att = float(k_att)
        self.goal = np.full(3, np.nan)
        self._jac = np.zeros((3, model.nv))

    def set_goal(self, goal: npt.ArrayLike) -> None:
        """Set the goal position [m]."""
        goal = np.asarray(goal, dtype=float)
        if goal.shape != (3,) or not np.all(np.isfinite(goal)):
            raise ConfigError(f"goal must be a finite 3-vector, got {goal!r}")
        self.goal = goal.copy()

    def set_scale(self, sigma: float, dt: float) -> None:
        r"""Set :math:`\alpha = \sigma k_{att} \Delta t` (clipped to mink's [0, 1])."""
        self.row[_GAIN] = min(max(sigma * self.k_att * dt, 0.0), 1.0)

    def compute_error(self, configuration: mink.Configuration) -> FloatArray:
        """:math:`x - x_g` [m] (NaN until :meth:`set_goal`)."""
        return np.asarray(configuration.data.site_xpos[self.site_id] - self.goal)

    def compute_jacobian(self, configuration: mink.Configuration) -> FloatArray:
        """The site's translational Jacobian, shape (3, nv)."""
        mujoco.mj_jacSite(self.model, configuration.data, self._jac, None, self.site_id)
        return self._jac.copy()

    def add_to_objective(self, configuration: mink.Configuration, parts: ObjectiveParts) -> None:
        r""":math:`w_s \mathrel{+}= W^2`, :math:`f_s \mathrel{+}= \alpha W^2 e`."""
        attraction_row(parts.buffer, self.row, configuration.data.site_xpos[self.site_id])


@numba.njit(cache=True)
def write_attraction_row(
    row: FloatArray, goal: FloatArray, sigma: float, k_att: float, dt: float
) -> None:
    r"""The goal [m] and :math:`\alpha = \min(\max(\sigma k_{att} \Delta t, 0), 1)` into ``row``.

    :meth:`GoalAttractionTask.set_scale`'s clip, as Python's ``min`` and ``max`` take it.
    """
    for c in range(3):
        row[_GOAL + c] = goal[c]
    row[_GAIN] = py_min(py_max(sigma * k_att * dt, 0.0), 1.0)


@numba.njit(cache=True)
def attraction_row(buffer: FloatArray, row: FloatArray, x: FloatArray) -> None:
    """:func:`attraction_parts` with the parameters of an :data:`ATTRACTION_ROW` row."""
    cost, goal = row[_COST : _COST + 3], row[_GOAL : _GOAL + 3]
    attraction_parts(buffer, cost, row[_GAIN], x, goal, row[_LM_DAMPING])


@numba.njit(cache=True)
def attraction_parts(
    buffer: FloatArray,
    cost: FloatArray,
    gain: float,
    x: FloatArray,
    goal: FloatArray,
    lm_damping: float,
) -> None:
    r"""The attraction's parts added to an :class:`ObjectiveParts` buffer.

    :math:`w_s \mathrel{+}= W^2`, :math:`f_s \mathrel{+}= W (\alpha W (x - x_g))`, and
    mink's Levenberg-Marquardt term :math:`\mu |\alpha W (x - x_g)|^2` on every joint
    weight when ``lm_damping`` :math:`\mu > 0`.
    """
    nv = (buffer.shape[0] - 6) // 2
    squared = 0.0
    for k in range(3):
        buffer[k] += cost[k] * cost[k]
        weighted_error = cost[k] * (gain * (x[k] - goal[k]))
        buffer[3 + k] += cost[k] * weighted_error
        squared += weighted_error * weighted_error
    if lm_damping > 0.0:
        for j in range(nv):
            buffer[6 + j] += lm_damping * squared


__all__ = [
    "ATTRACTION_ROW",
    "GoalAttractionTask",
    "attraction_parts",
    "attraction_row",
    "write_attraction_row",
]
