r"""The objective's fast path: tasks that add themselves to preallocated arrays.

Every task of the controller is a mink task, and ``mink.build_ik`` assembles the
same objective from them (tested). Every term of the controller
has the form

.. math::

    H = J_p^\top \operatorname{diag}(w_s) J_p + \operatorname{diag}(w_j), \qquad
    c = J_p^\top f_s + c_j

with :math:`J_p` the translational Jacobian of the end-effector site, so an
:class:`ObjectiveTerm` adds its site weights :math:`w_s`, site force :math:`f_s`,
joint weights :math:`w_j` and joint linear part :math:`c_j` to
:class:`ObjectiveParts`, and the solver forms :math:`H` and :math:`c` once, compiled,
for all of them. The solver uses the fast
path when every task is an ``ObjectiveTerm`` (and the joints are hinges and slides),
mink's own residuals otherwise: it never needs to know a task's type.

A term whose parameters are kept in a row (:mod:`.term_parameters`) and whose form
is one of the compiled ones (its :attr:`ObjectiveTerm.row_kind`) is added with all
the others in one compiled call; any other term adds itself.
"""

from __future__ import annotations

import abc
from typing import ClassVar, NamedTuple

import mink
import numpy as np
import numpy.typing as npt

from .term_parameters import NO_ROW, Slot

FloatArray = npt.NDArray[np.float64]


class ObjectiveParts(NamedTuple):
    """The parts of the objective the terms add to, views of one flat buffer.

    Attributes:
        buffer: All of them, ``(6 + 2 nv,)``: cleared by one write.
        site_weight: :math:`w_s`, weights of the site's displacement, (3,).
        site_force: :math:`f_s`, linear part through the site, (3,).
        joint_weight: :math:`w_j`, diagonal joint weights, (nv,).
        joint_linear: :math:`c_j`, linear part per joint, (nv,).
    """

    buffer: FloatArray
    site_weight: FloatArray
    site_force: FloatArray
    joint_weight: FloatArray
    joint_linear: FloatArray

    @classmethod
    def zeros(cls, nv: int) -> ObjectiveParts:
        """Zeroed parts for ``nv`` degrees of freedom."""
        buffer = np.zeros(6 + 2 * nv)
        return cls(buffer, buffer[:3], buffer[3:6], buffer[6 : 6 + nv], buffer[6 + nv :])


class ObjectiveTerm(abc.ABC):
    """A cost term that adds itself to a preallocated objective.

    Attributes:
        site_id: The site whose Jacobian the term acts through (-1: none); the fast
            path applies when it is the solver's end-effector site.
        row_kind: The compiled form that reads :attr:`row`
            (:data:`~.term_parameters.NO_ROW`: none, the term adds itself).
        row: The term's parameters, laid out by :attr:`row_layout`.
        row_layout: Where each parameter is in :attr:`row`.
    """

    site_id: int = -1
    row_kind: ClassVar[int] = NO_ROW
    row: FloatArray
    row_layout: dict[str, Slot]

    @abc.abstractmethod
    def add_to_objective(self, configuration: mink.Configuration, parts: ObjectiveParts) -> None:
        """Add this term to ``parts``, in mink's units."""


def diagonal_mask(task: mink.PostureTask, configuration: mink.Configuration) -> FloatArray:
    """The degrees of freedom a posture-like task acts on (1) or leaves free (0).

    Read from the task's own Jacobian (mink leaves a floating base out).
    """
    return np.asarray(np.diag(task.compute_jacobian(configuration)), dtype=float).copy()


__all__ = ["ObjectiveParts", "ObjectiveTerm", "diagonal_mask"]
