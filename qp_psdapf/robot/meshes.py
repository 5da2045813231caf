"""TIAGo's meshes: where a URDF mesh URI points, and the primitive fitted to a link's mesh.

MuJoCo cannot load TIAGo's ``.dae`` collision meshes, so a link whose collision
is such a mesh collides through a bounding capsule (the arm links) or box (any
other link) fitted to its STL visual mesh (:mod:`~qp_psdapf.robot.collision_fit`).
The STL files are read, and the primitives fitted, once a process.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ..core.exceptions import RobotModelError
from .collision_fit import Box, Capsule, fit_box, fit_capsule, read_stl_vertices
from .urdf import Link, Shape

FloatArray = npt.NDArray[np.float64]

_PACKAGE_PREFIX = "package://example-robot-data/"

#: Links whose ``.dae`` collision mesh is replaced by a capsule fitted to the visual
#: STL; any other link with a mesh gets a fitted box.
CAPSULE_LINKS = frozenset(f"arm_{i}_link" for i in range(1, 7))


def resolve_mesh(uri: str, urdf_path: Path) -> Path:
    """The file a URDF mesh URI names.

    Args:
        uri: The ``filename`` of a ``<mesh>``: ``package://example-robot-data/…``,
            ``file://…`` or a path relative to the URDF.
        urdf_path: The URDF that holds it.

    Returns:
        The mesh path (not checked to exist).

    Raises:
        RobotModelError: A ``package://`` URI of another package.
    """
    if uri.startswith(_PACKAGE_PREFIX):
        # urdf_path = <share>/example-robot-data/robots/<pkg>/robots/<name>.urdf
        share = urdf_path.parents[3]
        return share / uri[len(_PACKAGE_PREFIX) :]
    if uri.startswith("package://"):
        raise RobotModelError(f"{urdf_path}: cannot resolve mesh URI {uri!r}")
    if uri.startswith("file://"):
        return Path(uri[len("file://") :])
    return urdf_path.parent / uri


@functools.cache
def _mesh_vertices(path: str) -> FloatArray:
    return read_stl_vertices(path)


@functools.lru_cache(maxsize=64)
def fitted_primitive(
    path: str, scale: tuple[float, ...], capsule: bool, margin: float
) -> Capsule | Box:
    """The bounding primitive of an STL mesh (cached).

    Args:
        path: The STL file.
        scale: The URDF's mesh scale per axis.
        capsule: Fit a capsule (else a box).
        margin: Padding added to the capsule radius or the box half extents [m].

    Returns:
        The primitive, in the mesh frame [m].

    Raises:
        RobotModelError: The file is not a readable STL.
    """
    vertices = _mesh_vertices(path) * np.asarray(scale)
    return fit_capsule(vertices, margin) if capsule else fit_box(vertices, margin)


def collision_source(link: Link) -> list[Shape]:
    """The shapes to build a link's collision geoms from.

    The URDF's primitives are kept as they are; a mesh collision is replaced by
    the link's STL visual mesh, to be fitted with a primitive.

    Args:
        link: The URDF link.

    Returns:
        Its primitive collisions and STL collision meshes, then (if it has a
        non-STL collision mesh) its STL visual meshes.
    """
    shapes: list[Shape] = []
    meshes_needed = False
    for shape in link.collisions:
        if shape.kind == "mesh":
            if shape.filename and shape.filename.lower().endswith(".stl"):
                shapes.append(shape)
            else:
                meshes_needed = True
        else:
            shapes.append(shape)
    if meshes_needed:
        shapes.extend(
            v
            for v in link.visuals
            if v.kind == "mesh" and v.filename and v.filename.lower().endswith(".stl")
        )
    return shapes


__all__ = ["CAPSULE_LINKS", "collision_source", "fitted_primitive", "resolve_mesh"]
