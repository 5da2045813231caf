"""A URDF shape as a MuJoCo geom: primitives as they are, meshes fitted or attached.

Collision geoms are primitives only: the URDF's own boxes, cylinders and spheres,
and for a collision mesh the capsule or box fitted to it
(:func:`~qp_psdapf.robot.meshes.fitted_primitive`). Visual geoms are the URDF's
primitives and its STL meshes (MuJoCo reads STL, OBJ and MSH only: TIAGo's
``.dae`` visuals are skipped). Visual geoms neither collide nor weigh.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from ..core.exceptions import RobotModelError
from .collision_fit import Box, Capsule
from .meshes import fitted_primitive, resolve_mesh
from .options import TiagoOptions
from .pose import Pose
from .urdf import Shape

#: Geom group of collision geoms (visual meshes are in group 2), as in mink's examples.
COLLISION_GROUP = 3
VISUAL_GROUP = 2

#: Contact bits: robot geoms collide with the environment and the human, not with
#: themselves (the fitted primitives of neighbouring links overlap by design).
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 1, 2 | 4

#: A fitted capsule shorter than this is a sphere [m].
_POINT_CAPSULE = 1e-6


def collision_style() -> dict[str, object]:
    """Contact bits, group and colour of a robot collision geom (``add_geom`` keywords)."""
    return {
        "contype": ROBOT_CONTYPE,
        "conaffinity": ROBOT_CONAFFINITY,
        "group": COLLISION_GROUP,
        "rgba": [0.9, 0.3, 0.3, 0.35],
    }


def _style(shape: Shape, collision: bool) -> dict[str, object]:
    """``add_geom`` keywords of a massless collision or visual geom of ``shape``."""
    if collision:
        return {**collision_style(), "density": 0.0}
    style: dict[str, object] = {
        "contype": 0,
        "conaffinity": 0,
        "group": VISUAL_GROUP,
        "density": 0.0,
    }
    if shape.rgba is not None:
        style["rgba"] = shape.rgba
    return style


def add_shape(
    body: mujoco.MjsBody,
    spec: mujoco.MjSpec,
    shape: Shape,
    name: str,
    options: TiagoOptions,
    urdf_path: Path,
    *,
    collision: bool,
    fit_capsule_link: bool = False,
) -> None:
    """Add ``shape`` to ``body`` as a collision or a visual geom named ``name``.

    Args:
        body: The link's body.
        spec: The spec (visual meshes are added to its assets as ``<name>_mesh``).
        shape: The URDF shape, in the link frame [m].
        name: The geom's name.
        options: Build options (``collision_margin`` pads fitted primitives).
        urdf_path: The URDF, to resolve mesh URIs against.
        collision: A collision geom (else a visual one).
        fit_capsule_link: For a collision mesh, fit a capsule (else a box).

    Raises:
        RobotModelError: A mesh URI cannot be resolved, or a collision mesh is
            not a readable STL.
    """
    style = _style(shape, collision)
    if shape.kind != "mesh":
        _add_primitive(body, name, shape, style)
        return
    if shape.filename is None:
        raise RobotModelError(f"{urdf_path}: mesh of {name!r} has no filename")
    path = resolve_mesh(shape.filename, urdf_path)
    if collision:
        prim = fitted_primitive(
            str(path), tuple(shape.size), fit_capsule_link, options.collision_margin
        )
        _add_fitted(body, name, shape.origin, prim, style)
    else:
        _add_visual_mesh(body, spec, name, shape, path, style)


def _add_primitive(body: mujoco.MjsBody, name: str, shape: Shape, style: dict[str, object]) -> None:
    """The URDF's box, cylinder or sphere as the same MuJoCo geom (half sizes) [m]."""
    geom_type = mujoco.mjtGeom
    origin = shape.origin
    if shape.kind == "box":
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_BOX,
            size=shape.size / 2.0,
            pos=origin.translation,
            quat=origin.quat,
            **style,
        )
    elif shape.kind == "cylinder":
        radius, length = shape.size
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_CYLINDER,
            size=[radius, length / 2.0, 0.0],
            pos=origin.translation,
            quat=origin.quat,
            **style,
        )
    elif shape.kind == "sphere":
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_SPHERE,
            size=[shape.size[0], 0.0, 0.0],
            pos=origin.translation,
            **style,
        )


def _add_fitted(
    body: mujoco.MjsBody,
    name: str,
    origin: Pose,
    prim: Capsule | Box,
    style: dict[str, object],
) -> None:
    """A fitted primitive (mesh frame ``origin`` in the link frame) as a geom [m].

    A capsule of (nearly) zero length becomes a sphere.
    """
    geom_type = mujoco.mjtGeom
    if isinstance(prim, Capsule) and np.linalg.norm(prim.end - prim.start) < _POINT_CAPSULE:
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_SPHERE,
            pos=origin.apply(prim.start),
            size=[prim.radius, 0.0, 0.0],
            **style,
        )
    elif isinstance(prim, Capsule):
        start, end = origin.apply(prim.start), origin.apply(prim.end)
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_CAPSULE,
            fromto=np.concatenate([start, end]),
            size=[prim.radius, 0.0, 0.0],
            **style,
        )
    else:
        pose = origin.compose(Pose(prim.center, prim.rotation))
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_BOX,
            size=prim.half_extents,
            pos=pose.translation,
            quat=pose.quat,
            **style,
        )


def _add_visual_mesh(
    body: mujoco.MjsBody,
    spec: mujoco.MjSpec,
    name: str,
    shape: Shape,
    path: Path,
    style: dict[str, object],
) -> None:
    """An STL visual mesh as a mesh asset and geom; any other file is skipped."""
    if path.suffix.lower() != ".stl" or not path.is_file():
        return  # MuJoCo reads STL/OBJ/MSH only; TIAGo's .dae visuals are skipped
    mesh_name = f"{name}_mesh"
    spec.add_mesh(name=mesh_name, file=str(path), scale=shape.size)
    body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=mesh_name,
        pos=shape.origin.translation,
        quat=shape.origin.quat,
        **style,
    )


__all__ = [
    "COLLISION_GROUP",
    "ROBOT_CONAFFINITY",
    "ROBOT_CONTYPE",
    "VISUAL_GROUP",
    "add_shape",
    "collision_style",
]
