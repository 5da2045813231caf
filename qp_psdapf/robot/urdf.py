"""A small URDF reader: links, joints, inertials and visual/collision shapes.

Only what building the TIAGo arm needs is read; everything is returned as frozen
dataclasses in SI units, with rotations as 3x3 matrices. Parsing errors name the
file and the element.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ..core.exceptions import RobotModelError
from .pose import Pose, rpy_to_matrix

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Shape:
    """A visual or collision shape of a link.

    Attributes:
        kind: ``"mesh"``, ``"box"``, ``"cylinder"`` or ``"sphere"``.
        origin: Pose of the shape in the link frame.
        size: Box full extents (3,), (radius, length) for a cylinder, (radius,)
            for a sphere, or the mesh scale (3,) [m].
        filename: For meshes, the URI as written in the URDF.
        rgba: Colour, when the URDF gives one.
    """

    kind: str
    origin: Pose
    size: FloatArray
    filename: str | None = None
    rgba: FloatArray | None = None


@dataclass(frozen=True)
class Inertial:
    """Mass properties of a link.

    Attributes:
        mass: [kg].
        origin: Pose of the centre of mass frame in the link frame.
        inertia: 3x3 inertia tensor about the centre of mass [kg m^2].
    """

    mass: float
    origin: Pose
    inertia: FloatArray


@dataclass(frozen=True)
class Link:
    """A URDF link."""

    name: str
    inertial: Inertial | None
    visuals: tuple[Shape, ...]
    collisions: tuple[Shape, ...]


@dataclass(frozen=True)
class Joint:
    """A URDF joint.

    Attributes:
        name: Joint name.
        type: ``revolute``, ``continuous``, ``prismatic`` or ``fixed`` (others are
            rejected).
        parent: Parent link name.
        child: Child link name.
        origin: Pose of the child link frame in the parent link frame at zero.
        axis: Unit joint axis in the child frame.
        lower: Lower position limit [rad or m] (``-inf`` when unlimited).
        upper: Upper position limit [rad or m] (``inf`` when unlimited).
        velocity: Velocity limit [rad/s or m/s] (``inf`` when absent).
        effort: Effort limit [N m or N] (``inf`` when absent).
        damping: Viscous damping [N m s/rad or N s/m].
        friction: Coulomb friction [N m or N].
    """

    name: str
    type: str
    parent: str
    child: str
    origin: Pose
    axis: FloatArray
    lower: float = -math.inf
    upper: float = math.inf
    velocity: float = math.inf
    effort: float = math.inf
    damping: float = 0.0
    friction: float = 0.0


@dataclass(frozen=True)
class Urdf:
    """A parsed URDF.

    Attributes:
        path: The file read.
        name: The robot name.
        links: Links by name.
        joints: Joints by name, in file order.
    """

    path: Path
    name: str
    links: dict[str, Link]
    joints: dict[str, Joint]

    def child_joints(self, link: str) -> list[Joint]:
        """Joints whose parent is ``link``, in file order."""
        return [j for j in self.joints.values() if j.parent == link]

    def root_link(self) -> str:
        """The one link that is no joint's child."""
        children = {j.child for j in self.joints.values()}
        roots = [name for name in self.links if name not in children]
        if len(roots) != 1:
            raise RobotModelError(f"{self.path}: expected one root link, found {roots}")
        return roots[0]

    def chain(self, tip: str) -> list[Joint]:
        """Joints from the root link down to link ``tip``, root first."""
        by_child = {j.child: j for j in self.joints.values()}
        joints: list[Joint] = []
        link = tip
        while link in by_child:
            joint = by_child[link]
            joints.append(joint)
            link = joint.parent
        return joints[::-1]


_SUPPORTED_JOINTS = ("revolute", "continuous", "prismatic", "fixed")


def _number(element: ET.Element, key: str, default: str) -> float:
    """Attribute ``key`` of ``element`` as a float (``default`` when absent)."""
    text = element.get(key, default)
    try:
        return float(text)
    except ValueError as error:
        raise RobotModelError(f"<{element.tag} {key}={text!r}>: not a number") from error


def _floats(text: str | None, count: int, default: float, where: str) -> FloatArray:
    if text is None:
        return np.full(count, default)
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError as error:
        raise RobotModelError(f"{where}: not a list of numbers: {text!r}") from error
    if values.shape != (count,):
        raise RobotModelError(f"{where}: expected {count} numbers, got {text!r}")
    return values


def _origin(element: ET.Element | None, where: str) -> Pose:
    if element is None:
        return Pose()
    xyz = _floats(element.get("xyz"), 3, 0.0, f"{where} <origin xyz>")
    rpy = _floats(element.get("rpy"), 3, 0.0, f"{where} <origin rpy>")
    return Pose(xyz, rpy_to_matrix(rpy))


def _shape(element: ET.Element, materials: dict[str, FloatArray], where: str) -> Shape | None:
    origin = _origin(element.find("origin"), where)
    geometry = element.find("geometry")
    if geometry is None or len(geometry) == 0:
        raise RobotModelError(f"{where}: <geometry> is missing or empty")
    shape = geometry[0]
    rgba = None
    material = element.find("material")
    if material is not None:
        color = material.find("color")
        if color is not None:
            rgba = _floats(color.get("rgba"), 4, 1.0, f"{where} <color>")
        elif material.get("name") in materials:
            rgba = materials[material.get("name", "")]
    if shape.tag == "mesh":
        filename = shape.get("filename")
        if not filename:
            raise RobotModelError(f"{where}: <mesh> without filename")
        scale = _floats(shape.get("scale"), 3, 1.0, f"{where} <mesh scale>")
        return Shape("mesh", origin, scale, filename, rgba)
    if shape.tag == "box":
        return Shape(
            "box", origin, _floats(shape.get("size"), 3, 0.0, f"{where} <box>"), None, rgba
        )
    if shape.tag == "cylinder":
        radius = _number(shape, "radius", "nan")
        length = _number(shape, "length", "nan")
        if not (radius > 0 and length > 0):
            raise RobotModelError(f"{where}: <cylinder> needs positive radius and length")
        return Shape("cylinder", origin, np.array([radius, length]), None, rgba)
    if shape.tag == "sphere":
        radius = _number(shape, "radius", "nan")
        if not radius > 0:
            raise RobotModelError(f"{where}: <sphere> needs a positive radius")
        return Shape("sphere", origin, np.array([radius]), None, rgba)
    return None


def _inertial(element: ET.Element | None, where: str) -> Inertial | None:
    if element is None:
        return None
    mass_element = element.find("mass")
    mass = _number(mass_element, "value", "0") if mass_element is not None else 0.0
    inertia_element = element.find("inertia")
    inertia = np.zeros((3, 3))
    if inertia_element is not None:
        ixx, iyy, izz = (_number(inertia_element, k, "0") for k in ("ixx", "iyy", "izz"))
        ixy, ixz, iyz = (_number(inertia_element, k, "0") for k in ("ixy", "ixz", "iyz"))
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return Inertial(mass, _origin(element.find("origin"), where), inertia)


def _materials(root: ET.Element, path: Path) -> dict[str, FloatArray]:
    """The named top-level ``<material>`` colours (RGBA)."""
    materials: dict[str, FloatArray] = {}
    for material in root.findall("material"):
        color = material.find("color")
        if color is not None and material.get("name"):
            materials[material.get("name", "")] = _floats(color.get("rgba"), 4, 1.0, f"{path}")
    return materials


def _link(element: ET.Element, materials: dict[str, FloatArray], path: Path) -> Link:
    """One ``<link>``: its inertial and its visual and collision shapes."""
    name = element.get("name")
    if not name:
        raise RobotModelError(f"{path}: <link> without a name")
    where = f"{path}: link {name!r}"
    visuals = [_shape(v, materials, f"{where} <visual>") for v in element.findall("visual")]
    collisions = [
        _shape(c, materials, f"{where} <collision>") for c in element.findall("collision")
    ]
    return Link(
        name,
        _inertial(element.find("inertial"), f"{where} <inertial>"),
        tuple(s for s in visuals if s is not None),
        tuple(s for s in collisions if s is not None),
    )


def _axis(element: ET.Element, jtype: str, where: str) -> FloatArray:
    """A joint's unit axis (the URDF default x when absent; as written for a fixed joint)."""
    axis_element = element.find("axis")
    axis = _floats(
        axis_element.get("xyz") if axis_element is not None else None, 3, 0.0, f"{where} <axis>"
    )
    if jtype == "fixed":
        return axis
    if axis_element is None:
        axis = np.array([1.0, 0.0, 0.0])  # the URDF default
    norm = float(np.linalg.norm(axis))
    if norm == 0.0:
        raise RobotModelError(f"{where}: zero joint axis")
    return axis / norm


def _limits(element: ET.Element, jtype: str, where: str) -> tuple[float, float, float, float]:
    """A joint's ``(lower, upper, velocity, effort)`` [rad or m, rad/s or m/s, N m or N]."""
    limit = element.find("limit")
    lower, upper, velocity, effort = -math.inf, math.inf, math.inf, math.inf
    if limit is not None:
        velocity = _number(limit, "velocity", "inf")
        effort = _number(limit, "effort", "inf")
        if jtype in ("revolute", "prismatic"):
            lower = _number(limit, "lower", "0")
            upper = _number(limit, "upper", "0")
    elif jtype in ("revolute", "prismatic"):
        raise RobotModelError(f"{where}: a {jtype} joint needs <limit>")
    return lower, upper, velocity, effort


def _joint(element: ET.Element, links: dict[str, Link], path: Path) -> Joint:
    """One ``<joint>`` between two of ``links``."""
    name = element.get("name")
    jtype = element.get("type")
    if not name or not jtype:
        raise RobotModelError(f"{path}: <joint> without name or type")
    where = f"{path}: joint {name!r}"
    if jtype not in _SUPPORTED_JOINTS:
        raise RobotModelError(f"{where}: unsupported type {jtype!r}")
    parent = element.find("parent")
    child = element.find("child")
    if parent is None or child is None:
        raise RobotModelError(f"{where}: <parent> and <child> are required")
    parent_link, child_link = parent.get("link", ""), child.get("link", "")
    for link in (parent_link, child_link):
        if link not in links:
            raise RobotModelError(f"{where}: refers to unknown link {link!r}")
    axis = _axis(element, jtype, where)
    lower, upper, velocity, effort = _limits(element, jtype, where)
    dynamics = element.find("dynamics")
    damping = _number(dynamics, "damping", "0") if dynamics is not None else 0.0
    friction = _number(dynamics, "friction", "0") if dynamics is not None else 0.0
    return Joint(
        name,
        jtype,
        parent_link,
        child_link,
        _origin(element.find("origin"), where),
        axis,
        lower,
        upper,
        velocity,
        effort,
        damping,
        friction,
    )


def read_urdf(path: str | Path) -> Urdf:
    """Read a URDF file.

    Args:
        path: The ``.urdf`` file.

    Returns:
        The parsed robot.

    Raises:
        RobotModelError: The file is missing, is not XML, or holds an element this
            reader cannot interpret (its name is given).
    """
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except FileNotFoundError as error:
        raise RobotModelError(f"URDF not found: {path}") from error
    except ET.ParseError as error:
        raise RobotModelError(f"{path}: not valid XML ({error})") from error
    if root.tag != "robot":
        raise RobotModelError(f"{path}: root element is <{root.tag}>, expected <robot>")
    materials = _materials(root, path)
    links: dict[str, Link] = {}
    for element in root.findall("link"):
        link = _link(element, materials, path)
        links[link.name] = link
    joints: dict[str, Joint] = {}
    for element in root.findall("joint"):
        joint = _joint(element, links, path)
        joints[joint.name] = joint
    return Urdf(path, root.get("name", ""), links, joints)
