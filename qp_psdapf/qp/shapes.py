"""The collision geoms the compiled distances read: capsules, boxes and planes.

Every MuJoCo geom with a bounded shape becomes a capsule (spheres, capsules, and the
bounding capsule of a cylinder or the bounding sphere of an ellipsoid) or an oriented
box (boxes, and the bounding box of a mesh); the environment's planes are planes.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
#: The shapes as the distance kernels take them: ``(geoms, kind, size, offset, rbound)``.
ShapeArrays = tuple[IntArray, IntArray, FloatArray, FloatArray, FloatArray]

#: Shape kinds in :class:`RobotShapes` (planes only for the environment).
CAPSULE, BOX, PLANE = 0, 1, 2


class RobotShapes(NamedTuple):
    """The robot's collision geoms as capsules and boxes, in their geoms' frames.

    Attributes:
        geoms: Geom ids, shape (R,).
        bodies: Body of each geom, shape (R,).
        kind: :data:`CAPSULE` or :data:`BOX` per geom, shape (R,).
        size: Capsule: (radius, half-length, 0); box: half-sizes [m], shape (R, 3).
        offset: Shape centre in the geom frame [m] (a mesh's box), shape (R, 3).
        rbound: Radius of a sphere about the shape centre holding the shape [m], (R,).
    """

    geoms: IntArray
    bodies: IntArray
    kind: IntArray
    size: FloatArray
    offset: FloatArray
    rbound: FloatArray

    @property
    def geometry(self) -> ShapeArrays:
        """``(geoms, kind, size, offset, rbound)``: the shapes as the distance kernels take them."""
        return self.geoms, self.kind, self.size, self.offset, self.rbound

    @classmethod
    def from_model(
        cls, model: mujoco.MjModel, geoms: list[int], planes: bool = False
    ) -> RobotShapes:
        """The shapes of ``geoms`` (bounding shapes where MuJoCo's is neither).

        Args:
            model: The MuJoCo model.
            geoms: Geom ids.
            planes: Whether planes are allowed (the environment's floor: the half-space
                below the plane's local z).

        Raises:
            ConfigError: A height field or an SDF geom, or a plane without ``planes``.
        """
        g = mujoco.mjtGeom
        kinds, sizes, offsets = [], [], []
        for geom in geoms:
            kind = int(model.geom_type[geom])
            size = model.geom_size[geom]
            offset = np.zeros(3)
            if kind == g.mjGEOM_SPHERE:
                shape = (CAPSULE, (size[0], 0.0, 0.0))
            elif kind in (g.mjGEOM_CAPSULE, g.mjGEOM_CYLINDER):
                shape = (CAPSULE, (size[0], size[1], 0.0))  # a cylinder's bounding capsule
            elif kind == g.mjGEOM_ELLIPSOID:
                shape = (CAPSULE, (float(np.max(size[:3])), 0.0, 0.0))
            elif kind == g.mjGEOM_BOX:
                shape = (BOX, tuple(size[:3]))
            elif kind == g.mjGEOM_PLANE and planes:
                shape = (PLANE, (0.0, 0.0, 0.0))
            elif kind == g.mjGEOM_MESH:
                aabb = model.geom_aabb[geom]
                offset = np.array(aabb[:3], dtype=float)
                shape = (BOX, tuple(aabb[3:]))
            else:
                name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, geom) or str(geom)
                raise ConfigError(
                    f"robot geom {name!r} has no bounded shape (type {kind}): "
                    "use spheres, capsules, cylinders, ellipsoids, boxes or meshes"
                )
            kinds.append(shape[0])
            sizes.append(shape[1])
            offsets.append(offset)
        size_array = np.array(sizes, dtype=float).reshape(-1, 3)
        kind_array = np.array(kinds, dtype=np.intp)
        rbound = np.where(
            kind_array == CAPSULE,
            size_array[:, 0] + size_array[:, 1],
            np.linalg.norm(size_array, axis=1),
        )
        rbound[kind_array == PLANE] = 1e300  # never culled: a plane is everywhere
        return cls(
            np.array(geoms, dtype=np.intp),
            np.array([int(model.geom_bodyid[x]) for x in geoms], dtype=np.intp),
            kind_array,
            size_array,
            np.array(offsets, dtype=float).reshape(-1, 3),
            rbound,
        )


__all__ = ["BOX", "CAPSULE", "PLANE", "RobotShapes", "ShapeArrays"]
