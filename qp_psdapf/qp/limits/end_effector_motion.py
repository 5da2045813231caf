r"""The Cartesian speed and step bound on the gripper site, over a polytope of directions."""

from __future__ import annotations

import math

import mink
import mujoco
import numba
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from ...core.names import GRIPPER_SITE
from .base import NO_BOUND, checked_period

FloatArray = npt.NDArray[np.float64]


def polytope_directions(kind: str = "26") -> FloatArray:
    """Unit normals of the polytope that stands in for a Euclidean ball.

    ``"26"``: the faces, edges and corners of a cube (a rhombicuboctahedral
    polytope whose inscribed sphere is the ball); ``"14"``: faces and corners;
    ``"6"``: faces only.
    """
    wanted = {"26": (1, 2, 3), "14": (1, 3), "6": (1,)}
    if kind not in wanted:
        raise ConfigError(f"polytope kind must be one of {sorted(wanted)}, got {kind!r}")
    directions = []
    for a in (-1, 0, 1):
        for b in (-1, 0, 1):
            for c in (-1, 0, 1):
                v = np.array([a, b, c], dtype=float)
                if np.count_nonzero(v) in wanted[kind]:
                    directions.append(v / np.linalg.norm(v))
    return np.array(directions)


class EndEffectorMotionLimit(mink.Limit):
    r"""Cartesian speed and step bound on the ``gripper`` site.

    .. math::

        u_k^\top J_p(q)\, \Delta q \le b = \min\!\left(V \Delta t,\ \frac{S}{t_m} \Delta t\right)
        \quad \forall k

    with :math:`J_p` the site's translational Jacobian, :math:`V` the P-SDAPF
    speed and :math:`S` its step size per planning period :math:`t_m`. The unit
    normals :math:`u_k` (:func:`polytope_directions`) make a polytope whose
    inscribed ball has radius :math:`b`: every displacement up to :math:`b` in any
    direction is allowed, and no displacement exceeds :math:`\kappa b` (the
    polytope's circumradius factor: 1.13 for 26 normals, 1.24 for 14). The bound is thus the
    polyhedral norm :math:`\max_k u_k^\top \Delta x \le b`.

    Attributes:
        site: Site name.
        directions: The normals :math:`u_k`, shape (k, 3).
        speed: :math:`V` [m/s].
        step_rate: :math:`S / t_m` [m/s].
    """

    def __init__(
        self, model: mujoco.MjModel, site: str = GRIPPER_SITE, directions: str = "26"
    ) -> None:
        """Build the limit on ``site`` with the polytope ``directions``.

        See :func:`polytope_directions` for ``directions``.
        """
        self.model = model
        self.site = site
        self.site_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
        if self.site_id < 0:
            raise ConfigError(f"model has no site {site!r}")
        self.directions = polytope_directions(directions)
        self.speed = math.inf
        self.step_rate = math.inf

    def set_bounds(self, speed: float, step_rate: float) -> None:
        """Set the P-SDAPF speed :math:`V` and step rate :math:`S/t_m` [m/s] (both > 0)."""
        if not (speed > 0.0 and step_rate > 0.0):
            raise ConfigError(f"speed and step rate must be > 0, got {speed!r}, {step_rate!r}")
        self.speed = float(speed)
        self.step_rate = float(step_rate)

    def bound(self, dt: float) -> float:
        """:math:`b`, the per-tick displacement bound [m]."""
        return min(self.speed, self.step_rate) * dt

    def write_rows(
        self, jacobian: FloatArray, dt: float, A: FloatArray, upper: FloatArray, row: int
    ) -> None:
        r"""The rows :math:`U J_p` and their bound :math:`b` into ``A``, ``upper`` from ``row``.

        ``jacobian`` is the site's translational Jacobian (3, nv); an infinite bound
        is written as :data:`~qp_psdapf.qp.limits.NO_BOUND` (no bound).
        """
        b = self.bound(dt)
        directed_rows(self.directions, jacobian, b if math.isfinite(b) else NO_BOUND, A, upper, row)

    @property
    def binding(self) -> str:
        """Which of the two bounds is the smaller: ``"ee_speed"`` or ``"ee_step"``."""
        return "ee_speed" if self.speed <= self.step_rate else "ee_step"

    def compute_qp_inequalities(
        self, configuration: mink.Configuration, dt: float
    ) -> mink.Constraint:
        r"""Rows :math:`U J_p \Delta q \le b`; inactive while no bound is set."""
        b = self.bound(checked_period(dt))
        if not math.isfinite(b):
            return mink.Constraint()
        jacp = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, configuration.data, jacp, None, self.site_id)
        return mink.Constraint(G=self.directions @ jacp, h=np.full(len(self.directions), b))


@numba.njit(cache=True)
def directed_rows(
    directions: FloatArray,
    jacobian: FloatArray,
    bound: float,
    A: FloatArray,
    upper: FloatArray,
    row: int,
) -> None:
    """``A[row + k, :nv] = directions[k] @ jacobian`` and ``upper[row + k] = bound``."""
    nv = jacobian.shape[1]
    for k in range(directions.shape[0]):
        ux, uy, uz = directions[k, 0], directions[k, 1], directions[k, 2]
        for j in range(nv):
            A[row + k, j] = ux * jacobian[0, j] + uy * jacobian[1, j] + uz * jacobian[2, j]
        upper[row + k] = bound


__all__ = ["EndEffectorMotionLimit", "directed_rows", "polytope_directions"]
