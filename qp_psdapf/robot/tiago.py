"""TIAGo, built at run time from the URDF that ``example-robot-data`` installs.

Two models of the same kinematic chain come out of one URDF:

* a MuJoCo model (:func:`tiago_spec`, :func:`load_tiago`): the torso lift and the
  7-DOF arm as joints, with the URDF's joint origins, axes, position limits,
  velocity limits (in ``jnt_user[:, 0]``) and effort limits; every other joint
  (head, wheels, casters) fixed at zero. Collision geoms are primitives: the
  URDF's own boxes, cylinders and spheres, and for links whose collision mesh is
  a ``.dae`` (which MuJoCo cannot load) a bounding capsule or box fitted to the
  link's STL visual mesh (:mod:`qp_psdapf.collision_fit`). STL visual meshes
  are attached where they load. A position actuator drives every controlled
  joint, and the site ``gripper`` marks the tool point.
* a Pinocchio model (:func:`tiago_pinocchio`) of the same chain, the other
  joints locked at zero, with a ``gripper`` frame at the same tool point.

The URDF's licence (CC BY-NC-ND 3.0) forbids redistributing derivatives, so
nothing generated from it is ever written to the repository: both models are
built in memory each time.

``tiago_no_hand.urdf`` ends at the wrist force-torque sensor; the tool point is
placed where the Hey5 hand variant (``tiago.urdf``) has its grasping frame,
0.13 m along the x axis of ``wrist_ft_tool_link``, and a capsule stands in for
the hand's volume there (``tool_proxy_collision``) so the separation
constraints see something the size of a hand at the end of the arm.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from ..core.exceptions import RobotDataNotFound, RobotModelError
from ..core.names import GRIPPER_SITE
from .collision_fit import Box, Capsule, fit_box, fit_capsule, read_stl_vertices
from .urdf import Joint, Link, Pose, Shape, Urdf, read_urdf

FloatArray = npt.NDArray[np.float64]

#: The joints the controllers move, in MuJoCo ``qpos`` order.
CONTROLLED_JOINTS: tuple[str, ...] = (
    "torso_lift_joint",
    "arm_1_joint",
    "arm_2_joint",
    "arm_3_joint",
    "arm_4_joint",
    "arm_5_joint",
    "arm_6_joint",
    "arm_7_joint",
)

#: A ready pose, gripper above the near edge of the table at about (0.45, -0.20,
#: 1.05) m, clear of the table, every joint inside its range [m, rad].
READY_QPOS: tuple[float, ...] = (0.10, 0.33, -0.38, -2.85, 2.03, 0.42, -1.07, 0.0)

#: The arm joints (the torso lift excluded).
ARM_JOINTS: tuple[str, ...] = CONTROLLED_JOINTS[1:]


#: Link that carries the tool point.
TOOL_LINK = "wrist_ft_tool_link"

#: Geom group of collision geoms (visual meshes are in group 2), as in mink's examples.
COLLISION_GROUP = 3
VISUAL_GROUP = 2

#: Contact bits: robot geoms collide with the environment and the human, not with
#: themselves (the fitted primitives of neighbouring links overlap by design).
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 1, 2 | 4

#: Environment variable that points at a TIAGo URDF to use instead of the installed one.
URDF_ENV = "QP_PSDAPF_TIAGO_URDF"

_DISTRIBUTION = "example-robot-data"
_URDF_SUFFIX = "robots/tiago_description/robots/{variant}.urdf"
_PACKAGE_PREFIX = "package://example-robot-data/"

#: Links whose ``.dae`` collision mesh is replaced by a capsule fitted to the visual
#: STL; any other link with a mesh gets a fitted box.
_CAPSULE_LINKS = frozenset(f"arm_{i}_link" for i in range(1, 7))


@dataclass(frozen=True)
class TiagoOptions:
    """How to build TIAGo.

    Attributes:
        variant: URDF file name (without ``.urdf``) in example-robot-data's
            ``tiago_description/robots``.
        urdf_path: Use this URDF instead of the installed one (also settable with
            the ``QP_PSDAPF_TIAGO_URDF`` environment variable).
        gripper_offset: Tool point in the ``wrist_ft_tool_link`` frame [m].
        tool_proxy_radius: Radius of the capsule standing in for the hand's volume [m].
        collision_margin: Padding added to every fitted capsule radius and box half
            extent [m]; PAL's own collision config pads the forearm links by 0.025 m.
        visual_meshes: Attach the STL visual meshes (off: faster compile, same physics).
        arm_kp: Position gain of the arm actuators [N m/rad].
        arm_kv: Velocity gain of the arm actuators [N m s/rad].
        torso_kp: Position gain of the torso lift actuator [N/m].
        torso_kv: Velocity gain of the torso lift actuator [N s/m].
        armature: Reflected rotor inertia added to every controlled joint [kg m^2].
        gravity_compensation: Compensate gravity on the moving bodies, as TIAGo's
            own controllers do, so the position servos only track motion.
    """

    variant: str = "tiago_no_hand"
    urdf_path: Path | None = None
    gripper_offset: tuple[float, float, float] = (0.13, 0.0, 0.0)
    tool_proxy_radius: float = 0.045
    collision_margin: float = 0.0
    visual_meshes: bool = True
    arm_kp: float = 300.0
    arm_kv: float = 10.0
    torso_kp: float = 30000.0
    torso_kv: float = 3000.0
    armature: float = 0.01
    gravity_compensation: bool = True


@dataclass(frozen=True)
class JointLimits:
    """Limits of the controlled joints, straight from the URDF, in ``CONTROLLED_JOINTS`` order.

    Attributes:
        names: Joint names.
        lower: Lower position limits [m or rad].
        upper: Upper position limits [m or rad].
        velocity: Velocity limits [m/s or rad/s].
        effort: Effort limits [N or N m].
    """

    names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    velocity: FloatArray
    effort: FloatArray = field(repr=False)


def find_tiago_urdf(variant: str = "tiago_no_hand", distribution: str = _DISTRIBUTION) -> Path:
    """Locate a TIAGo URDF among the installed files of ``example-robot-data``.

    The ``QP_PSDAPF_TIAGO_URDF`` environment variable, when set, wins.

    Args:
        variant: URDF name without extension (``tiago_no_hand``, ``tiago``, …).
        distribution: The Python distribution that ships the URDF.

    Returns:
        The URDF path.

    Raises:
        RobotDataNotFound: The distribution is not installed, or does not ship the
            variant (the message lists the variants it has).
    """
    override = os.environ.get(URDF_ENV)
    if override:
        path = Path(override)
        if not path.is_file():
            raise RobotDataNotFound(f"{URDF_ENV}={override!r}: no such file")
        return path
    try:
        files = metadata.files(distribution)
    except metadata.PackageNotFoundError as error:
        raise RobotDataNotFound(
            f"the {distribution!r} package is not installed; TIAGo's URDF comes from it. "
            f"Install it with: pip install {distribution}"
        ) from error
    if files is None:
        raise RobotDataNotFound(
            f"{distribution!r} is installed but lists no files (RECORD missing)"
        )
    suffix = _URDF_SUFFIX.format(variant=variant)
    variants = []
    for entry in files:
        posix = entry.as_posix()
        if posix.endswith(suffix):
            path = Path(str(entry.locate()))
            if path.is_file():
                return path
            raise RobotDataNotFound(
                f"{distribution!r} lists {posix} but the file is missing: {path}"
            )
        if "/tiago_description/robots/" in posix and posix.endswith(".urdf"):
            variants.append(posix.rsplit("/", 1)[-1][: -len(".urdf")])
    raise RobotDataNotFound(
        f"{distribution!r} does not ship the TIAGo URDF {variant!r}"
        + (f"; it has: {', '.join(sorted(variants))}" if variants else "")
    )


def _resolve_mesh(uri: str, urdf_path: Path) -> Path:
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
def _fitted_primitive(
    path: str, scale: tuple[float, ...], capsule: bool, margin: float
) -> Capsule | Box:
    vertices = _mesh_vertices(path) * np.asarray(scale)
    return fit_capsule(vertices, margin) if capsule else fit_box(vertices, margin)


def _urdf(options: TiagoOptions) -> Urdf:
    path = options.urdf_path or find_tiago_urdf(options.variant)
    return _read_urdf_cached(str(path))


@functools.lru_cache(maxsize=8)
def _read_urdf_cached(path: str) -> Urdf:
    return read_urdf(path)


def tiago_limits(options: TiagoOptions | None = None) -> JointLimits:
    """Position, velocity and effort limits of the controlled joints, from the URDF."""
    urdf = _urdf(options or TiagoOptions())
    joints = []
    for name in CONTROLLED_JOINTS:
        if name not in urdf.joints:
            raise RobotModelError(f"{urdf.path}: has no joint {name!r}")
        joints.append(urdf.joints[name])
    return JointLimits(
        CONTROLLED_JOINTS,
        np.array([j.lower for j in joints]),
        np.array([j.upper for j in joints]),
        np.array([j.velocity for j in joints]),
        np.array([j.effort for j in joints]),
    )


def _add_inertial(body: mujoco.MjsBody, link: Link) -> None:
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


def _add_shape(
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
    geom_type = mujoco.mjtGeom
    kwargs: dict[str, object]
    if collision:
        kwargs = {
            "contype": ROBOT_CONTYPE,
            "conaffinity": ROBOT_CONAFFINITY,
            "group": COLLISION_GROUP,
            "rgba": [0.9, 0.3, 0.3, 0.35],
            "density": 0.0,
        }
    else:
        kwargs = {"contype": 0, "conaffinity": 0, "group": VISUAL_GROUP, "density": 0.0}
        if shape.rgba is not None:
            kwargs["rgba"] = shape.rgba
    origin = shape.origin
    if shape.kind == "box":
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_BOX,
            size=shape.size / 2.0,
            pos=origin.translation,
            quat=origin.quat,
            **kwargs,
        )
    elif shape.kind == "cylinder":
        radius, length = shape.size
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_CYLINDER,
            size=[radius, length / 2.0, 0.0],
            pos=origin.translation,
            quat=origin.quat,
            **kwargs,
        )
    elif shape.kind == "sphere":
        body.add_geom(
            name=name,
            type=geom_type.mjGEOM_SPHERE,
            size=[shape.size[0], 0.0, 0.0],
            pos=origin.translation,
            **kwargs,
        )
    elif shape.kind == "mesh":
        assert shape.filename is not None
        path = _resolve_mesh(shape.filename, urdf_path)
        if collision:
            prim = _fitted_primitive(
                str(path), tuple(shape.size), fit_capsule_link, options.collision_margin
            )
            if isinstance(prim, Capsule) and np.linalg.norm(prim.end - prim.start) < 1e-6:
                body.add_geom(
                    name=name,
                    type=geom_type.mjGEOM_SPHERE,
                    pos=origin.apply(prim.start),
                    size=[prim.radius, 0.0, 0.0],
                    **kwargs,
                )
            elif isinstance(prim, Capsule):
                start, end = origin.apply(prim.start), origin.apply(prim.end)
                body.add_geom(
                    name=name,
                    type=geom_type.mjGEOM_CAPSULE,
                    fromto=np.concatenate([start, end]),
                    size=[prim.radius, 0.0, 0.0],
                    **kwargs,
                )
            else:
                pose = origin.compose(Pose(prim.center, prim.rotation))
                body.add_geom(
                    name=name,
                    type=geom_type.mjGEOM_BOX,
                    size=prim.half_extents,
                    pos=pose.translation,
                    quat=pose.quat,
                    **kwargs,
                )
        else:
            if path.suffix.lower() != ".stl" or not path.is_file():
                return  # MuJoCo reads STL/OBJ/MSH only; TIAGo's .dae visuals are skipped
            mesh_name = f"{name}_mesh"
            spec.add_mesh(name=mesh_name, file=str(path), scale=shape.size)
            body.add_geom(
                name=name,
                type=geom_type.mjGEOM_MESH,
                meshname=mesh_name,
                pos=origin.translation,
                quat=origin.quat,
                **kwargs,
            )


def _collision_source(link: Link) -> list[Shape]:
    """The shapes to build a link's collision geoms from.

    The URDF's primitives are kept as they are; a mesh collision is replaced by
    the link's STL visual mesh, to be fitted with a primitive.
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


def tiago_spec(options: TiagoOptions | None = None) -> mujoco.MjSpec:
    """Build TIAGo alone as a MuJoCo spec (not yet compiled); see :func:`add_tiago`."""
    spec = mujoco.MjSpec()
    spec.modelname = "tiago"
    add_tiago(spec, options=options)
    return spec


def add_tiago(
    spec: mujoco.MjSpec,
    frame: mujoco.MjsFrame | None = None,
    options: TiagoOptions | None = None,
) -> mujoco.MjsBody:
    """Build TIAGo into an existing spec, its root link at ``frame`` (else the world origin).

    Building in place (rather than compiling TIAGo apart and attaching it) keeps
    the URDF's names unprefixed: joints ``arm_1_joint`` …, site ``gripper``.
    The spec's compiler is set to radians, no inertia from geoms (masses come from
    the URDF only), and lower bounds on mass and inertia for massless URDF links.

    Args:
        spec: The spec to add to (a scene, or an empty one).
        frame: A frame of the world body to mount the robot's root link on.
        options: Build options; defaults to :class:`TiagoOptions`.

    Returns:
        The root body (``base_footprint``).

    Raises:
        RobotDataNotFound: The URDF is not installed.
        RobotModelError: The URDF lacks a controlled joint or the tool link.
    """
    options = options or TiagoOptions()
    urdf = _urdf(options)
    for name in CONTROLLED_JOINTS:
        if name not in urdf.joints:
            raise RobotModelError(f"{urdf.path}: has no joint {name!r}")
    if TOOL_LINK not in urdf.links:
        raise RobotModelError(f"{urdf.path}: has no link {TOOL_LINK!r}")

    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.boundmass = 1e-4
    spec.compiler.boundinertia = 1e-8
    spec.compiler.balanceinertia = True  # a few URDF links violate the triangle inequality
    spec.nuser_jnt = max(spec.nuser_jnt, 1)  # jnt_user[:, 0] = URDF velocity limit

    controlled = set(CONTROLLED_JOINTS)

    def add_link(
        parent: mujoco.MjsBody, link_name: str, origin: Pose, joint: Joint | None
    ) -> mujoco.MjsBody:
        link = urdf.links[link_name]
        body = parent.add_body(name=link_name, pos=origin.translation, quat=origin.quat)
        if parent is spec.worldbody and frame is not None:
            body.set_frame(frame)
        _add_inertial(body, link)
        if options.gravity_compensation:
            body.gravcomp = 1.0
        if joint is not None and joint.name in controlled:
            jtype = (
                mujoco.mjtJoint.mjJNT_SLIDE
                if joint.type == "prismatic"
                else mujoco.mjtJoint.mjJNT_HINGE
            )
            limited = math.isfinite(joint.lower) and math.isfinite(joint.upper)
            mj_joint = body.add_joint(
                name=joint.name,
                type=jtype,
                axis=joint.axis,
                range=[joint.lower, joint.upper] if limited else [0.0, 0.0],
                limited=mujoco.mjtLimited.mjLIMITED_TRUE
                if limited
                else mujoco.mjtLimited.mjLIMITED_FALSE,
                damping=joint.damping,
                frictionloss=0.0,
                armature=options.armature,
                userdata=[joint.velocity],
            )
            if math.isfinite(joint.effort):
                mj_joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
                mj_joint.actfrcrange = [-joint.effort, joint.effort]
        for index, shape in enumerate(link.visuals):
            if options.visual_meshes:
                _add_shape(
                    body,
                    spec,
                    shape,
                    f"{link_name}_visual_{index}",
                    options,
                    urdf.path,
                    collision=False,
                )
        for index, shape in enumerate(_collision_source(link)):
            suffix = "" if index == 0 else f"_{index}"
            _add_shape(
                body,
                spec,
                shape,
                f"{link_name}_collision{suffix}",
                options,
                urdf.path,
                collision=True,
                fit_capsule_link=link_name in _CAPSULE_LINKS,
            )
        if link_name == TOOL_LINK:
            offset = np.asarray(options.gripper_offset, dtype=float)
            body.add_site(
                name=GRIPPER_SITE, pos=offset, size=[0.01, 0.0, 0.0], rgba=[0.1, 0.8, 0.1, 1.0]
            )
            radius = options.tool_proxy_radius
            if radius > 0.0:
                length = float(np.linalg.norm(offset))
                axis = offset / length if length > 0 else np.array([1.0, 0.0, 0.0])
                start = axis * min(radius, length)
                end = axis * max(length - radius / 2.0, min(radius, length))
                body.add_geom(
                    name="tool_proxy_collision",
                    type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                    fromto=np.concatenate([start, end]),
                    size=[radius, 0.0, 0.0],
                    contype=ROBOT_CONTYPE,
                    conaffinity=ROBOT_CONAFFINITY,
                    group=COLLISION_GROUP,
                    rgba=[0.9, 0.3, 0.3, 0.35],
                )
        for child in urdf.child_joints(link_name):
            add_link(body, child.child, child.origin, child)
        return body

    root = add_link(spec.worldbody, urdf.root_link(), Pose(), None)

    for name in CONTROLLED_JOINTS:
        joint = urdf.joints[name]
        prismatic = joint.type == "prismatic"
        kp = options.torso_kp if prismatic else options.arm_kp
        kv = options.torso_kv if prismatic else options.arm_kv
        actuator = spec.add_actuator(
            name=f"{name}_position", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        actuator.set_to_position(kp=kp, kv=kv)
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.ctrlrange = [joint.lower, joint.upper]
        actuator.inheritrange = 0.0
    return root


def load_tiago(options: TiagoOptions | None = None) -> mujoco.MjModel:
    """TIAGo alone (no scene), compiled."""
    return tiago_spec(options).compile()


def tiago_pinocchio(options: TiagoOptions | None = None) -> tuple[object, int]:
    """The same chain as a Pinocchio model.

    Every joint that is not in :data:`CONTROLLED_JOINTS` is locked at zero, and a
    frame ``gripper`` is added at the tool point.

    Returns:
        ``(model, gripper_frame_id)``; ``model.nq == model.nv == 8`` in
        ``CONTROLLED_JOINTS`` order.
    """
    import pinocchio as pin

    options = options or TiagoOptions()
    path = options.urdf_path or find_tiago_urdf(options.variant)
    full = pin.buildModelFromUrdf(str(path))
    lock = [full.getJointId(n) for n in full.names[1:] if n not in CONTROLLED_JOINTS]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    names = tuple(model.names[1:])
    if names != CONTROLLED_JOINTS:
        raise RobotModelError(f"{path}: Pinocchio joint order {names} != {CONTROLLED_JOINTS}")
    tool_id = model.getFrameId(TOOL_LINK)
    tool = model.frames[tool_id]
    placement = tool.placement * pin.SE3(np.eye(3), np.asarray(options.gripper_offset, dtype=float))
    frame_id = model.addFrame(
        pin.Frame(GRIPPER_SITE, tool.parentJoint, tool_id, placement, pin.FrameType.OP_FRAME)
    )
    return model, int(frame_id)
