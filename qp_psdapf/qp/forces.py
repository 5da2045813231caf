r"""The P-SDAPF repulsions at the gripper, summed over the person's obstacle points.

:math:`F_{rep}` (:func:`~qp_psdapf.fields.repulsive_force`) and :math:`F_{rev}`
(:func:`~qp_psdapf.fields.velocity_repulsive_force_safe`) at the current hand and, for
P-SDAPF, at the predicted one; both vanish beyond their influence radii, so far
points are skipped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from .. import fields as eq
from ..planners import PsdapfConfig

FloatArray = npt.NDArray[np.float64]

_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)


def repulsive_forces(
    config: PsdapfConfig,
    x: FloatArray,
    v_ee: FloatArray,
    goal: FloatArray,
    points: Sequence[tuple[FloatArray, FloatArray]],
) -> tuple[FloatArray, FloatArray]:
    """:math:`(F_{rep}, F_{rev})` at the gripper ``x`` [m] moving at ``v_ee`` [m/s].

    Args:
        config: The P-SDAPF gains and radii.
        x: Gripper position [m].
        v_ee: Gripper velocity [m/s].
        goal: Goal position [m] (the second repulsion term scales with its distance).
        points: ``(position [m], velocity [m/s])`` of each obstacle point.
    """
    f = config
    f_rep, f_rev = _ZERO3, _ZERO3
    for x_o, v_o in points:
        p = _distance(x, x_o)
        if p < f.p0:
            f_rep = f_rep + eq.repulsive_force(x, goal, x_o, f.k_rep, f.p0, f.n)
        if p < f.p_max:
            f_rev = f_rev + eq.velocity_repulsive_force_safe(
                x, v_ee, x_o, v_o, f.k_ro, f.p_min, f.p_max, f.gamma
            )
    return f_rep, f_rev


def _distance(a: FloatArray, b: FloatArray) -> float:
    """Euclidean distance of two 3-vectors, in plain floats (cheaper than numpy here)."""
    dx, dy, dz = float(a[0] - b[0]), float(a[1] - b[1]), float(a[2] - b[2])
    return math.sqrt(dx * dx + dy * dy + dz * dz)


__all__ = ["repulsive_forces"]
