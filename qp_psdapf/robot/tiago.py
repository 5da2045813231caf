"""TIAGo as a MuJoCo spec, built at run time from the URDF that ``example-robot-data`` installs.

The torso lift and the 7-DOF arm are joints, with the URDF's joint origins, axes,
position limits, velocity limits (in ``jnt_user[:, 0]``) and effort limits; every
other joint (head, wheels, casters) is fixed at zero. Masses come from the URDF's
inertials (:mod:`~qp_psdapf.robot.inertials`); collision geoms are primitives,
visual geoms STL meshes where they load (:mod:`~qp_psdapf.robot.shapes`). A
position actuator drives every controlled joint, and the site ``gripper`` marks
the tool point.

The URDF's licence (CC BY-NC-ND 3.0) forbids redistributing derivatives, so
nothing generated from it is ever written to the repository: the model is built
in memory each time.

``tiago_no_hand.urdf`` ends at the wrist force-torque sensor; the tool point is
placed where the Hey5 hand variant (``tiago.urdf``) has its grasping frame,
0.13 m along the x axis of ``wrist_ft_tool_link``, and a capsule stands in for
the hand's volume there (``tool_proxy_collision``) so the separation
constraints see something the size of a hand at the end of the arm.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ..core.exceptions import RobotModelError
from ..core.names import GRIPPER_SITE
from .chain import CONTROLLED_JOINTS, TOOL_LINK, controlled_joints
from .inertials import add_inertial
from .meshes import CAPSULE_LINKS, collision_source
from .options import TiagoOptions
from .pose import Pose
from .shapes import add_shape, collision_style
from .tiago_urdf import tiago_urdf
from .urdf import Joint, Urdf


def tiago_spec(options: TiagoOptions | None = None) -> mujoco.MjSpec:
    """Build TIAGo alone as a MuJoCo spec (not yet compiled); see :func:`add_tiago`."""
    spec = mujoco.MjSpec()
    spec.modelname = "tiago"
    add_tiago(spec, options=options)
    return spec


def load_tiago(options: TiagoOptions | None = None) -> mujoco.MjModel:
    """TIAGo alone (no scene), compiled."""
    return tiago_spec(options).compile()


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
    urdf = tiago_urdf(options)
    controlled_joints(urdf)  # raises RobotModelError naming a missing joint
    if TOOL_LINK not in urdf.links:
        raise RobotModelError(f"{urdf.path}: has no link {TOOL_LINK!r}")
    _configure_compiler(spec)
    root = _add_link(spec, spec.worldbody, urdf, urdf.root_link(), Pose(), None, options)
    if frame is not None:
        root.set_frame(frame)
    _add_actuators(spec, urdf, options)
    return root


def _configure_compiler(spec: mujoco.MjSpec) -> None:
    """Radians, masses from the URDF only, bounds for massless links, a velocity column."""
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.boundmass = 1e-4
    spec.compiler.boundinertia = 1e-8
    spec.compiler.balanceinertia = True  # a few URDF links violate the triangle inequality
    spec.nuser_jnt = max(spec.nuser_jnt, 1)  # jnt_user[:, 0] = URDF velocity limit


def _add_link(
    spec: mujoco.MjSpec,
    parent: mujoco.MjsBody,
    urdf: Urdf,
    link_name: str,
    origin: Pose,
    joint: Joint | None,
    options: TiagoOptions,
) -> mujoco.MjsBody:
    """The body of ``link_name`` under ``parent``, then the subtree below it, depth first.

    Args:
        spec: The spec being built.
        parent: The parent link's body (the world body for the root link).
        urdf: The parsed URDF.
        link_name: The link to add.
        origin: Its frame in the parent's at zero joint position [m].
        joint: The joint from the parent (``None`` for the root link); a joint
            not in :data:`CONTROLLED_JOINTS` is fixed.
        options: Build options.

    Returns:
        The link's body.
    """
    link = urdf.links[link_name]
    body = parent.add_body(name=link_name, pos=origin.translation, quat=origin.quat)
    add_inertial(body, link)
    if options.gravity_compensation:
        body.gravcomp = 1.0
    if joint is not None and joint.name in CONTROLLED_JOINTS:
        _add_joint(body, joint, options)
    if options.visual_meshes:
        for index, shape in enumerate(link.visuals):
            add_shape(
                body,
                spec,
                shape,
                f"{link_name}_visual_{index}",
                options,
                urdf.path,
                collision=False,
            )
    for index, shape in enumerate(collision_source(link)):
        suffix = "" if index == 0 else f"_{index}"
        add_shape(
            body,
            spec,
            shape,
            f"{link_name}_collision{suffix}",
            options,
            urdf.path,
            collision=True,
            fit_capsule_link=link_name in CAPSULE_LINKS,
        )
    if link_name == TOOL_LINK:
        _add_tool(body, options)
    for child in urdf.child_joints(link_name):
        _add_link(spec, body, urdf, child.child, child.origin, child, options)
    return body


def _add_joint(body: mujoco.MjsBody, joint: Joint, options: TiagoOptions) -> None:
    """A controlled joint: slide or hinge, the URDF's range, damping, velocity and effort."""
    jtype = (
        mujoco.mjtJoint.mjJNT_SLIDE if joint.type == "prismatic" else mujoco.mjtJoint.mjJNT_HINGE
    )
    limited = math.isfinite(joint.lower) and math.isfinite(joint.upper)
    mj_joint = body.add_joint(
        name=joint.name,
        type=jtype,
        axis=joint.axis,
        range=[joint.lower, joint.upper] if limited else [0.0, 0.0],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE if limited else mujoco.mjtLimited.mjLIMITED_FALSE,
        damping=joint.damping,
        frictionloss=0.0,
        armature=options.armature,
        userdata=[joint.velocity],
    )
    if math.isfinite(joint.effort):
        mj_joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        mj_joint.actfrcrange = [-joint.effort, joint.effort]


def _add_tool(body: mujoco.MjsBody, options: TiagoOptions) -> None:
    """The ``gripper`` site at the tool point, and the capsule standing in for the hand.

    The capsule (radius ``tool_proxy_radius`` [m]) runs along the tool offset,
    from one radius out of the wrist to half a radius short of the tool point.
    """
    offset = np.asarray(options.gripper_offset, dtype=float)
    body.add_site(name=GRIPPER_SITE, pos=offset, size=[0.01, 0.0, 0.0], rgba=[0.1, 0.8, 0.1, 1.0])
    radius = options.tool_proxy_radius
    if radius <= 0.0:
        return
    length = float(np.linalg.norm(offset))
    axis = offset / length if length > 0 else np.array([1.0, 0.0, 0.0])
    start = axis * min(radius, length)
    end = axis * max(length - radius / 2.0, min(radius, length))
    body.add_geom(
        name="tool_proxy_collision",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=np.concatenate([start, end]),
        size=[radius, 0.0, 0.0],
        **collision_style(),
    )


def _add_actuators(spec: mujoco.MjSpec, urdf: Urdf, options: TiagoOptions) -> None:
    """A position servo on every controlled joint, its control range the joint's."""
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


__all__ = ["add_tiago", "load_tiago", "tiago_spec"]
