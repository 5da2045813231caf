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
import numpy as np
import numpy.typing as npt
from mink.tasks import BaseTask

from .tasks import ObjectiveTerm

FloatArray = npt.NDArray[np.float64]


class Objective:
    """Writes the objective of ``tasks`` into given arrays.

    Args:
        tasks: The cost terms (mink tasks).
        site_id: The end-effector site whose Jacobian the solver computes each tick.
        simple_joints: Whether every joint is a hinge or a slide (``nq == nv``).
        damping: Levenberg-Marquardt damping on the diagonal, as ``mink.build_ik``'s.
    """

    def __init__(
        self, tasks: Sequence[BaseTask], site_id: int, simple_joints: bool, damping: float
    ) -> None:
        self.tasks = list(tasks)
        self.damping = float(damping)
        terms = [t for t in self.tasks if isinstance(t, ObjectiveTerm)]
        self._terms = terms
        self._site_force = np.zeros(3)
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
        """``H`` and ``c`` times ``scale``, given this tick's site Jacobian ``jac``."""
        if self.fast:
            self._fast(configuration, jac, scale, H, c)
        else:
            self._generic(configuration, scale, H, c)

    def _fast(
        self,
        configuration: mink.Configuration,
        jac: FloatArray,
        scale: float,
        H: FloatArray,
        c: FloatArray,
    ) -> None:
        """Every task adds itself in place (:class:`~qp_psdapf.qp.tasks.ObjectiveTerm`).

        The same numbers as :meth:`_generic` (tested); the terms acting
        through the end-effector site are summed as one 3-vector first.
        """
        H[:] = 0.0
        c[:] = 0.0
        force = self._site_force
        force[:] = 0.0
        for term in self._terms:
            term.add_to_objective(configuration, jac, H, c, force)
        c += force @ jac
        H.flat[:: H.shape[0] + 1] += self.damping
        H *= scale
        c *= scale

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


__all__ = ["Objective"]
