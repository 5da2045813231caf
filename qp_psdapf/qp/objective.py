r"""The QP's objective: mink's, assembled in place each tick.

:math:`\tfrac12 \Delta q^\top H \Delta q + c^\top \Delta q` is what ``mink.build_ik``
assembles from the same tasks (tested), times a scale. When every task is an
:class:`~qp_psdapf.qp.tasks.ObjectiveTerm` and the joints are hinges and slides, each
adds itself into the preallocated arrays (the fast path); otherwise mink's own
residuals and objectives are summed, task by task, through mink's contract.
"""

from __future__ import annotations

from collections.abc import Sequence

import mink
import numba
import numpy as np
import numpy.typing as npt
from mink.tasks import BaseTask

from .tasks import ObjectiveParts, ObjectiveTerm

FloatArray = npt.NDArray[np.float64]


class Objective:
    """Writes the objective of ``tasks`` into given arrays.

    Args:
        tasks: The cost terms (mink tasks).
        site_id: The end-effector site whose Jacobian the solver computes each tick.
        simple_joints: Whether every joint is a hinge or a slide (``nq == nv``).
        damping: Levenberg-Marquardt damping on the diagonal, as ``mink.build_ik``'s.
        nv: Degrees of freedom.
    """

    def __init__(
        self,
        tasks: Sequence[BaseTask],
        site_id: int,
        simple_joints: bool,
        damping: float,
        nv: int,
    ) -> None:
        self.tasks = list(tasks)
        self.damping = float(damping)
        terms = [t for t in self.tasks if isinstance(t, ObjectiveTerm)]
        self._terms = terms
        self._parts = ObjectiveParts.zeros(nv)
        #: Whether the fast path applies (tests may switch it off to compare).
        self.fast = (
            simple_joints
            and len(terms) == len(self.tasks)
            and all(t.site_id in (-1, site_id) for t in terms)
        )

    def write(
        self,
        configuration: mink.Configuration,
        jac: FloatArray,
        scale: float,
        H: FloatArray,
        c: FloatArray,
    ) -> None:
        """``H`` and ``c`` times ``scale``, given this tick's site Jacobian ``jac``.

        When :attr:`fast`, every task adds its parts
        (:class:`~qp_psdapf.qp.tasks.ObjectiveTerm`) and :func:`combine_parts` forms the
        objective once: the same numbers as mink's contract task by task (tested).
        """
        if not self.fast:
            self._generic(configuration, scale, H, c)
            return
        parts = self._parts
        parts.buffer[:] = 0.0
        for term in self._terms:
            term.add_to_objective(configuration, parts)
        combine_parts(jac, parts.buffer, self.damping, scale, H, c)

    def _generic(
        self,
        configuration: mink.Configuration,
        scale: float,
        H: FloatArray,
        c: FloatArray,
    ) -> None:
        """Mink's objective through mink's contract, task by task (any mink task)."""
        nv = H.shape[0]
        H[:] = 0.0
        c[:] = 0.0
        mu_total = 0.0
        for task in self.tasks:
            residual = task.compute_qp_residual(configuration)
            if residual is None:
                H_task, c_task = task.compute_qp_objective(configuration)
                H += H_task
                c += c_task
            else:
                wj, we, mu = residual
                H += wj.T @ wj
                c -= we @ wj
                mu_total += mu
        H.flat[:: nv + 1] += self.damping + mu_total
        H *= scale
        c *= scale


@numba.njit(cache=True)
def combine_parts(
    jac: FloatArray, buffer: FloatArray, damping: float, scale: float, H: FloatArray, c: FloatArray
) -> None:
    r"""The objective from an :class:`ObjectiveParts` buffer.

    :math:`H = s (J^\top \operatorname{diag}(w_s) J + \operatorname{diag}(w_j + \mu))`,
    :math:`c = s (J^\top f_s + c_j)`.

    Args:
        jac: The site's translational Jacobian :math:`J`, (3, nv).
        buffer: :attr:`ObjectiveParts.buffer`, (6 + 2 nv,).
        damping: :math:`\mu`, mink's Levenberg-Marquardt damping.
        scale: :math:`s`.
        H: Written, (nv, nv).
        c: Written, (nv,).
    """
    nv = jac.shape[1]
    for a in range(nv):
        for b in range(a, nv):
            value = 0.0
            for k in range(3):
                value += jac[k, a] * buffer[k] * jac[k, b]
            if a == b:
                value += buffer[6 + a] + damping
            H[a, b] = value * scale
            H[b, a] = value * scale
        linear = buffer[6 + nv + a]
        for k in range(3):
            linear += jac[k, a] * buffer[3 + k]
        c[a] = linear * scale


__all__ = ["Objective", "combine_parts"]
