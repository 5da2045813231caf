r"""The fall-back when the solver fails: move away from the person, within the box.

The robot's witness points are moved along the separation rows' gradients, each row
weighted by the inverse of its distance (the closest pairs first),

.. math:: d = -\sum_i \frac{G_i}{\max(d_i, 10^{-3})},

less the joints with no room its way (at a limit of the box: scaled as a whole, one
such joint would hold the whole arm still), scaled to the largest step the joint box
allows; with no row, or no room, the arm stands still.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .limits import HumanSeparationLimit
from .solver import PsdapfQP

FloatArray = npt.NDArray[np.float64]


def retreat(limit: HumanSeparationLimit, qp: PsdapfQP) -> FloatArray:
    """The retreat step [rad, m] from ``limit``'s last rows, inside ``qp``'s joint box."""
    nv = qp.nv
    if limit.n_active == 0:
        return np.zeros(nv)
    weights = np.array([1.0 / max(r.distance, 1e-3) for r in limit.rows])
    direction = -(weights @ limit.G[: limit.n_active])
    if not np.all(np.isfinite(direction)):
        return np.zeros(nv)
    lo, hi = qp.lower[:nv], qp.upper[:nv]
    direction = np.where(
        ((direction > 0) & (hi > 0)) | ((direction < 0) & (lo < 0)), direction, 0.0
    )
    if not np.any(direction):
        return np.zeros(nv)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.where(
            direction > 0, hi / direction, np.where(direction < 0, lo / direction, np.inf)
        )
    scale = float(np.min(ratios))
    if not (math.isfinite(scale) and scale > 0.0):
        return np.zeros(nv)
    return np.asarray(direction * scale)


__all__ = ["retreat"]
