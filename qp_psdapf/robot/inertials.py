"""A link's mass properties, from the URDF's ``<inertial>`` onto a MuJoCo body.

Masses and inertias come from the URDF only (the spec computes none from the
geoms); a link without mass is left to the compiler's lower bounds.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .pose import Pose
from .urdf import Link


def add_inertial(body: mujoco.MjsBody, link: Link) -> None:
    """Give ``body`` the explicit mass, centre of mass and principal inertia of ``link``.

    The URDF's inertia tensor (about the centre of mass, in the inertial origin
    frame) is diagonalised; its principal axes become the body's ``iquat`` and
    its eigenvalues (at least 1e-8 kg m^2) the body's ``inertia``.

    Args:
        body: The MuJoCo body of the link.
        link: The URDF link (mass [kg], inertia [kg m^2]); nothing is set when it
            has no inertial or no positive mass.
    """
    inertial = link.inertial
    if inertial is None or inertial.mass <= 0.0:
        return
    body.explicitinertial = True
    body.mass = inertial.mass
    body.ipos = inertial.origin.translation
    # Diagonalise the inertia tensor (expressed in the inertial origin frame).
    eigvals, eigvecs = np.linalg.eigh(inertial.inertia)
    if np.linalg.det(eigvecs) < 0:
        eigvecs[:, 0] = -eigvecs[:, 0]
    principal = Pose(np.zeros(3), inertial.origin.rotation @ eigvecs)
    body.iquat = principal.quat
    body.inertia = np.maximum(eigvals, 1e-8)


__all__ = ["add_inertial"]
