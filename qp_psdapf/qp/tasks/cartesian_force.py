"""A Cartesian force at the gripper as a work term, and the two P-SDAPF repulsions."""

from __future__ import annotations

import mink
import mujoco
import numba
import numpy as np
import numpy.typing as npt
from mink.tasks import BaseTask

from ...core.exceptions import ConfigError
from ...core.names import GRIPPER_SITE
from .objective_term import ObjectiveParts, ObjectiveTerm
from .sites import site_id
from .term_parameters import SITE_FORCE, TermParameter, row_layout

FloatArray = npt.NDArray[np.float64]

#: A force's row (:func:`~.term_parameters.row_layout`), as :func:`site_force_row` reads it.
SITE_FORCE_ROW = (("weight", 0), ("reference", 0), ("sigma", 0), ("dt", 0), ("force", 3))
_LAYOUT, _SIZE = row_layout(SITE_FORCE_ROW)
_WEIGHT, _REFERENCE, _SIGMA, _DT, _FORCE = (_LAYOUT[name].start for name, _ in SITE_FORCE_ROW)


class CartesianForceTask(BaseTask, ObjectiveTerm):
    r"""A force on the ``gripper`` site, as the linear (work) term of the objective.

    .. math::

        H = 0, \qquad c = -\lambda\, w\, \sigma \Delta t\, J_p^\top F

    Minimising :math:`c^\top \Delta q` rewards moving the site along :math:`F`;
    the attraction task's quadratic bounds the step, so together they add
    :math:`\lambda \sigma \Delta t F` to the site's displacement when ``w`` equals
    the attraction cost squared (the controller's default).

    Attributes:
        force: :math:`F` [m/s], set by :meth:`set_force` each tick.
        weight: :math:`\lambda` [-], the force's individual weight.
        reference: :math:`w`, the attraction cost squared [1/m²].
        sigma: :math:`\sigma` [-], set by :meth:`set_force`.
        dt: :math:`\Delta t` [s], set by :meth:`set_force`.

    All five are kept in :attr:`row`.
    """

    row_kind = SITE_FORCE
    weight = TermParameter()
    reference = TermParameter()
    sigma = TermParameter()
    dt = TermParameter()
    force = TermParameter()

    def __init__(
        self,
        model: mujoco.MjModel,
        weight: float = 1.0,
        reference: float = 1.0,
        site: str = GRIPPER_SITE,
    ) -> None:
        """Build the task (``weight`` >= 0, ``reference`` > 0)."""
        if not weight >= 0.0:
            raise ConfigError(f"{type(self).__name__} weight must be >= 0, got {weight!r}")
        if not reference > 0.0:
            raise ConfigError(f"{type(self).__name__} reference must be > 0, got {reference!r}")
        self.model = model
        self.site = site
        self.site_id = site_id(model, site)
        self.row_layout = _LAYOUT
        self.row = np.zeros(_SIZE)
        self.weight = float(weight)
        self.reference = float(reference)
        self.sigma = 1.0
        self.dt = 0.01
        self._jac = np.zeros((3, model.nv))

    def set_force(self, force: npt.ArrayLike, sigma: float, dt: float) -> None:
        r"""Set :math:`F` [m/s], the speed scale :math:`\sigma` and the tick :math:`\Delta t` [s].

        Args:
            force: The force, shape (3,) [m/s].
            sigma: Speed scale [-].
            dt: Control period [s].
        """
        row = self.row  # the slots written directly: this runs every tick
        row[_FORCE : _FORCE + 3] = force
        row[_SIGMA] = sigma
        row[_DT] = dt

    def linear_term(self, jacobian: FloatArray) -> FloatArray:
        """:math:`c` for a given site Jacobian (shared with the persistent solver)."""
        scale = -self.weight * self.reference * self.sigma * self.dt
        return np.asarray(scale * (self.force @ jacobian))

    def add_to_objective(self, configuration: mink.Configuration, parts: ObjectiveParts) -> None:
        r""":math:`f_s \mathrel{+}= -\lambda w \sigma \Delta t F` (no quadratic part)."""
        site_force_row(parts.buffer, self.row)

    def compute_qp_objective(self, configuration: mink.Configuration) -> mink.Objective:
        r""":math:`(H, c) = (0, -\lambda w \sigma \Delta t J_p^T F)`."""
        mujoco.mj_jacSite(self.model, configuration.data, self._jac, None, self.site_id)
        nv = self.model.nv
        return mink.Objective(np.zeros((nv, nv)), self.linear_term(self._jac))


class DistanceRepulsionTask(CartesianForceTask):
    r"""The distance repulsion :math:`F_{rep} = F_{rep1} + F_{rep2}` as a work term.

    :math:`F_{rep}` is :func:`qp_psdapf.fields.repulsive_force`, evaluated at the
    hand (and, for P-SDAPF, at its predicted position :math:`P_{pre}`); the
    controller computes it and hands it over with :meth:`set_force`.
    """


class VelocityRepulsionTask(CartesianForceTask):
    r"""The velocity repulsion :math:`F_{rev}` as a work term.

    :math:`F_{rev}` is :func:`qp_psdapf.fields.velocity_repulsive_force_safe`
    (the paper's magnitude, always pointing away from the hand; the literal form
    pulls towards it, see ``docs/interpretation.md``), evaluated with the
    predicted hand velocity :math:`V_{pre}` for P-SDAPF.
    """


@numba.njit(cache=True)
def write_force_row(row: FloatArray, force: FloatArray, sigma: float, dt: float) -> None:
    r""":meth:`CartesianForceTask.set_force`, compiled: :math:`F`, :math:`\sigma`, :math:`\Delta t`.

    For :class:`~qp_psdapf.qp.tick_fields.TickFields`' call, which computes the force
    [m/s]; :math:`\Delta t` [s].
    """
    for c in range(3):
        row[_FORCE + c] = force[c]
    row[_SIGMA] = sigma
    row[_DT] = dt


@numba.njit(cache=True)
def site_force_row(buffer: FloatArray, row: FloatArray) -> None:
    """:meth:`CartesianForceTask.add_to_objective` with the parameters of its row."""
    scale = -row[_WEIGHT] * row[_REFERENCE] * row[_SIGMA] * row[_DT]
    site_force_parts(buffer, scale, row[_FORCE : _FORCE + 3])


@numba.njit(cache=True)
def site_force_parts(buffer: FloatArray, scale: float, force: FloatArray) -> None:
    r""":math:`f_s \mathrel{+}= s F` in an :class:`ObjectiveParts` buffer."""
    for k in range(3):
        buffer[3 + k] += scale * force[k]


__all__ = [
    "SITE_FORCE_ROW",
    "CartesianForceTask",
    "DistanceRepulsionTask",
    "VelocityRepulsionTask",
    "site_force_parts",
    "site_force_row",
    "write_force_row",
]
