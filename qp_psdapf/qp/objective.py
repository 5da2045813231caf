r"""The QP's objective: mink's, assembled in place each tick.

:math:`\tfrac12 \Delta q^\top H \Delta q + c^\top \Delta q` is what ``mink.build_ik``
assembles from the same tasks (tested), times a scale. When every task is an
:class:`~qp_psdapf.qp.tasks.ObjectiveTerm` and the joints are hinges and slides, each
adds itself into the preallocated arrays (the fast path); otherwise mink's own
residuals and objectives are summed, task by task, through mink's contract. When every
term keeps its parameters in a row of a compiled form
(:mod:`~qp_psdapf.qp.tasks.term_parameters`), the whole objective is one compiled
call (:func:`objective_from_rows`).
"""

from __future__ import annotations

from collections.abc import Sequence

import mink
import mujoco
import numba
import numpy as np
import numpy.typing as npt
from mink.tasks import BaseTask

from .tasks import ObjectiveParts, ObjectiveTerm
from .tasks.cartesian_force import site_force_row
from .tasks.goal_attraction import attraction_row
from .tasks.regularisation import damping_row, posture_row
from .tasks.smoothing import smoothing_row
from .tasks.term_parameters import ATTRACTION, DAMPING, NO_ROW, POSTURE, SITE_FORCE, SMOOTHING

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
        self._site = site_id
        #: The terms' rows and kinds, when every term has one (one compiled call).
        self.rows: tuple[FloatArray, ...] | None = None
        if self.fast and terms and all(t.row_kind != NO_ROW for t in terms):
            self.rows = tuple(t.row for t in terms)
            self._kinds = np.array([t.row_kind for t in terms], dtype=np.intp)
        self._views: tuple[object, FloatArray, FloatArray] | None = None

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
        arguments = self.row_arguments(configuration.data)
        if arguments is not None:
            refused = objective_from_rows(
                *arguments, jac, parts.buffer, self.damping, scale, H, c
            )  # fmt: skip
            if refused < 0:
                return
            self._terms[refused].add_to_objective(configuration, parts)  # raises mink's error
        parts.buffer[:] = 0.0
        for term in self._terms:
            term.add_to_objective(configuration, parts)
        combine_parts(jac, parts.buffer, self.damping, scale, H, c)

    @property
    def parts_buffer(self) -> FloatArray:
        """The :class:`~qp_psdapf.qp.tasks.ObjectiveParts` buffer the terms add into."""
        return self._parts.buffer

    def row_arguments(
        self, data: mujoco.MjData
    ) -> tuple[npt.NDArray[np.intp], tuple[FloatArray, ...], FloatArray, FloatArray] | None:
        """:func:`objective_from_rows`' first arguments for ``data``, or ``None``.

        ``(kinds, rows, site position, joints)``, views of ``data`` (built once); ``None``
        unless every term keeps its parameters in a row.
        """
        if self.rows is None:
            return None
        views = self._views
        if views is None or views[0] is not data:
            views = self._views = (data, data.site_xpos[self._site], data.qpos)
        return self._kinds, self.rows, views[1], views[2]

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
def objective_from_rows(
    kinds: npt.NDArray[np.intp],
    rows: tuple[FloatArray, ...],
    x: FloatArray,
    q: FloatArray,
    jac: FloatArray,
    buffer: FloatArray,
    damping: float,
    scale: float,
    H: FloatArray,
    c: FloatArray,
) -> int:
    r"""Every term's parts from its row, then :func:`combine_parts`: the objective in one call.

    Args:
        kinds: Each term's row kind (:mod:`~qp_psdapf.qp.tasks.term_parameters`).
        rows: Each term's row, in the tasks' order.
        x: The site's position [m], (3,).
        q: The joints (hinges and slides) [rad, m], (nv,).
        jac: The site's translational Jacobian, (3, nv).
        buffer: An :class:`ObjectiveParts` buffer (cleared, then written).
        damping: :math:`\mu`, mink's Levenberg-Marquardt damping.
        scale: :math:`s`.
        H: Written, (nv, nv).
        c: Written, (nv,).

    Returns:
        -1; or the first term whose row cannot be added (a posture with a pull and no
        target), ``H`` and ``c`` then not written.
    """
    buffer[:] = 0.0
    for i in range(kinds.shape[0]):
        kind, row = kinds[i], rows[i]
        if kind == ATTRACTION:
            attraction_row(buffer, row, x)
        elif kind == SITE_FORCE:
            site_force_row(buffer, row)
        elif kind == POSTURE:
            if not posture_row(buffer, row, q):
                return i
        elif kind == DAMPING:
            damping_row(buffer, row)
        elif kind == SMOOTHING:
            smoothing_row(buffer, row)
    combine_parts(jac, buffer, damping, scale, H, c)
    return -1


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


__all__ = ["Objective", "combine_parts", "objective_from_rows"]
