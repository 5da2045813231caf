r"""Every robot geom as a capsule that holds it: the robot seen as moving parts.

For the environment's rows the robot plays the part the person plays for the
separation: its geoms become capsules (:math:`[a, b]`, radius :math:`r`) and the
table and floor the shapes they are kept from. A capsule is itself; a sphere a
capsule of zero length; a cylinder its bounding capsule; a box (or a mesh's bounding
box) the capsule along its longest axis with the other two half-sizes' diagonal as
radius; an ellipsoid the sphere of its largest semi-axis. Every one holds its geom,
so a clearance kept from the capsule is kept from the geom.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numba
import numpy as np
import numpy.typing as npt

from .shapes import BOX, CAPSULE, RobotShapes

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


class BoundingCapsules(NamedTuple):
    """The robot geoms' bounding capsules, in their geoms' frames.

    Attributes:
        geoms: Geom ids, shape (R,).
        bodies: Body of each geom, shape (R,).
        local_start: One end of each capsule's core segment, geom frame [m], (R, 3).
        local_end: The other end [m], (R, 3).
        radius: Each capsule's radius [m], (R,).
    """

    geoms: IntArray
    bodies: IntArray
    local_start: FloatArray
    local_end: FloatArray
    radius: FloatArray

    @classmethod
    def from_model(cls, model: mujoco.MjModel, geoms: list[int]) -> BoundingCapsules:
        """The bounding capsules of ``geoms`` (see the module docstring)."""
        shapes = RobotShapes.from_model(model, geoms)
        starts, ends, radii = [], [], []
        for kind, size, offset in zip(shapes.kind, shapes.size, shapes.offset, strict=True):
            axis = np.zeros(3)
            if kind == CAPSULE:
                axis[2] = size[1]
                radius = float(size[0])
            else:
                assert kind == BOX
                k = int(np.argmax(size))
                others = [size[i] for i in range(3) if i != k]
                axis[k] = size[k]
                radius = math.hypot(*others)
            starts.append(offset - axis)
            ends.append(offset + axis)
            radii.append(radius)
        return cls(
            shapes.geoms,
            shapes.bodies,
            np.array(starts, dtype=float).reshape(-1, 3),
            np.array(ends, dtype=float).reshape(-1, 3),
            np.array(radii, dtype=float),
        )


@numba.njit(cache=True, inline="always")
def capsule_segments(
    geoms: IntArray,
    local_start: FloatArray,
    local_end: FloatArray,
    geom_pos: FloatArray,
    geom_mat: FloatArray,
    out_start: FloatArray,
    out_end: FloatArray,
) -> None:
    """The capsules' core segments in the world, from ``data.geom_xpos`` and ``geom_xmat``."""
    for i in range(geoms.shape[0]):
        g = geoms[i]
        rot = geom_mat[g].reshape(3, 3)
        a = local_start[i]
        b = local_end[i]
        for k in range(3):
            out_start[i, k] = (
                geom_pos[g, k] + rot[k, 0] * a[0] + rot[k, 1] * a[1] + rot[k, 2] * a[2]
            )
            out_end[i, k] = geom_pos[g, k] + rot[k, 0] * b[0] + rot[k, 1] * b[1] + rot[k, 2] * b[2]


__all__ = ["BoundingCapsules", "capsule_segments"]
