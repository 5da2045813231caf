r"""The objective's fast path: tasks that add themselves to preallocated arrays.

Every task of the controller is a mink task, and ``mink.build_ik`` assembles the
same objective from them (tested). An :class:`ObjectiveTerm` can also add its
:math:`\tfrac12 \Delta q^\top H \Delta q + c^\top \Delta q` to the solver's
preallocated ``H`` and ``c`` in place, given this tick's translational Jacobian
:math:`J_p` of the end-effector site; a term acting through that site adds its
linear part to ``site_force`` instead, and the solver applies
:math:`c \mathrel{+}= J_p^\top f` once for all of them. The solver uses the fast
path when every task is an ``ObjectiveTerm`` (and the joints are hinges and slides),
mink's own residuals otherwise: it never needs to know a task's type.
"""

from __future__ import annotations

import abc

import mink
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


class ObjectiveTerm(abc.ABC):
    """A cost term that adds itself to a preallocated objective.

    Attributes:
        site_id: The site whose Jacobian the term acts through (-1: none); the fast
            path applies when it is the solver's end-effector site.
    """

    site_id: int = -1

    @abc.abstractmethod
    def add_to_objective(
        self,
        configuration: mink.Configuration,
        site_jacobian: FloatArray,
        H: FloatArray,
        c: FloatArray,
        site_force: FloatArray,
    ) -> None:
        """Add this term to ``H`` (nv, nv), ``c`` (nv,) or ``site_force`` (3,), in mink's units."""


def diagonal_mask(task: mink.PostureTask, configuration: mink.Configuration) -> FloatArray:
    """The degrees of freedom a posture-like task acts on (1) or leaves free (0).

    Read from the task's own Jacobian (mink leaves a floating base out).
    """
    return np.asarray(np.diag(task.compute_jacobian(configuration)), dtype=float).copy()


__all__ = ["ObjectiveTerm", "diagonal_mask"]
