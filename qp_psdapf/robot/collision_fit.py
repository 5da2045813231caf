r"""Primitive collision shapes fitted to a link's mesh vertices.

MuJoCo cannot read TIAGo's ``.dae`` collision meshes, and distance queries
between primitives are far cheaper than between meshes, so each arm link gets
a bounding capsule (or box) computed from its STL visual mesh at run time.

The capsule is *bounding*: every vertex lies inside it, so a separation
computed against the capsule never overestimates the true clearance. For a
candidate axis :math:`a`, the radius is that of the smallest circle enclosing
the vertices projected on the plane normal to :math:`a`, and the segment is
the shortest one along :math:`a` whose end caps still cover the extreme
vertices:

.. math::

    t_{hi} = \max_i \left(t_i - \sqrt{r^2 - \rho_i^2}\right), \qquad
    t_{lo} = \min_i \left(t_i + \sqrt{r^2 - \rho_i^2}\right)

with :math:`t_i` the coordinate of vertex :math:`i` along the axis and
:math:`\rho_i` its distance from it. The axis giving the smallest volume among
the link frame's axes and the vertices' principal axes is kept.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ..core.exceptions import RobotModelError

FloatArray = npt.NDArray[np.float64]

_STL_TRIANGLE = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])


def read_stl_vertices(path: str | Path) -> FloatArray:
    """Vertices of a binary or ASCII STL file, shape (n, 3), in the file's units.

    Raises:
        RobotModelError: The file is missing, truncated or not an STL.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise RobotModelError(f"cannot read mesh {path}: {error}") from error
    if len(raw) >= 84:
        count = int(np.frombuffer(raw, dtype="<u4", count=1, offset=80)[0])
        if len(raw) == 84 + 50 * count:
            triangles = np.frombuffer(raw, dtype=_STL_TRIANGLE, count=count, offset=84)
            return np.asarray(triangles["vertices"].reshape(-1, 3), dtype=float)
    text = raw.decode("ascii", errors="replace")
    if text.lstrip().startswith("solid"):
        rows = [
            line.split()[1:4] for line in text.splitlines() if line.strip().startswith("vertex")
        ]
        try:
            vertices = np.array(rows, dtype=float)
        except ValueError as error:
            raise RobotModelError(f"{path}: malformed ASCII STL vertex") from error
        if vertices.ndim == 2 and vertices.shape[1] == 3 and len(vertices):
            return vertices
    raise RobotModelError(f"{path}: not a binary or ASCII STL file (or truncated)")


def _circle2(a: FloatArray, b: FloatArray) -> tuple[FloatArray, float]:
    center = (a + b) / 2.0
    return center, float(np.hypot(*(a - center)))


def _circle3(a: FloatArray, b: FloatArray, c: FloatArray) -> tuple[FloatArray, float]:
    d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    if abs(d) < 1e-18:  # collinear: the widest pair spans the circle
        return max((_circle2(a, b), _circle2(a, c), _circle2(b, c)), key=lambda cr: cr[1])
    aa, bb, cc = a @ a, b @ b, c @ c
    ux = (aa * (b[1] - c[1]) + bb * (c[1] - a[1]) + cc * (a[1] - b[1])) / d
    uy = (aa * (c[0] - b[0]) + bb * (a[0] - c[0]) + cc * (b[0] - a[0])) / d
    center = np.array([ux, uy])
    return center, float(np.hypot(*(a - center)))


def _first_outside(
    pts: FloatArray, start: int, stop: int, center: FloatArray, radius: float
) -> int:
    """Index of the first point in ``pts[start:stop]`` outside the circle, or -1."""
    if start >= stop:
        return -1
    block = pts[start:stop] - center
    outside = np.flatnonzero(np.einsum("ij,ij->i", block, block) > (radius + 1e-12) ** 2)
    return int(outside[0]) + start if outside.size else -1


def enclosing_circle(points: FloatArray) -> tuple[FloatArray, float]:
    """Smallest circle enclosing 2-D points (Welzl's move-to-front, on the convex hull).

    Args:
        points: Shape (n, 2), n >= 1 [m].

    Returns:
        ``(center, radius)`` [m].
    """
    pts = points
    if len(pts) > 3:
        from scipy.spatial import ConvexHull, QhullError

        with contextlib.suppress(QhullError):  # degenerate (collinear): keep every point
            pts = pts[ConvexHull(pts).vertices]
    pts = pts[np.random.default_rng(0).permutation(len(pts))]
    n = len(pts)
    center, radius = pts[0], 0.0
    i = _first_outside(pts, 1, n, center, radius)
    while i >= 0:
        center, radius = pts[i], 0.0
        j = _first_outside(pts, 0, i, center, radius)
        while j >= 0:
            center, radius = _circle2(pts[i], pts[j])
            k = _first_outside(pts, 0, j, center, radius)
            while k >= 0:
                center, radius = _circle3(pts[i], pts[j], pts[k])
                k = _first_outside(pts, k + 1, j, center, radius)
            j = _first_outside(pts, j + 1, i, center, radius)
        i = _first_outside(pts, i + 1, n, center, radius)
    return np.asarray(center, dtype=float), radius


@dataclass(frozen=True)
class Capsule:
    """A capsule: the points within ``radius`` of the segment ``start``–``end`` [m]."""

    start: FloatArray
    end: FloatArray
    radius: float

    @property
    def volume(self) -> float:
        """Volume [m^3]."""
        length = float(np.linalg.norm(self.end - self.start))
        return math.pi * self.radius**2 * length + 4.0 / 3.0 * math.pi * self.radius**3

    def distance(self, points: npt.ArrayLike) -> FloatArray:
        """Signed distance of points (..., 3) to the capsule surface [m] (< 0 inside)."""
        p = np.asarray(points, dtype=float)
        seg = self.end - self.start
        length_sq = float(seg @ seg)
        t = np.zeros(p.shape[:-1]) if length_sq == 0.0 else ((p - self.start) @ seg) / length_sq
        closest = self.start + np.clip(t, 0.0, 1.0)[..., None] * seg
        return np.asarray(np.linalg.norm(p - closest, axis=-1) - self.radius)


@dataclass(frozen=True)
class Box:
    """An oriented box: centre [m], rotation (columns are its axes), half extents [m]."""

    center: FloatArray
    rotation: FloatArray
    half_extents: FloatArray

    @property
    def volume(self) -> float:
        """Volume [m^3]."""
        return float(8.0 * np.prod(self.half_extents))


def _capsule_along(points: FloatArray, axis: FloatArray, margin: float) -> Capsule:
    axis = axis / np.linalg.norm(axis)
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    w = np.cross(axis, u)
    t = points @ axis
    planar = np.stack([points @ u, points @ w], axis=1)
    center2, radius = enclosing_circle(planar)
    rho = np.linalg.norm(planar - center2, axis=1)
    reach = np.sqrt(np.maximum(radius**2 - rho**2, 0.0))
    t_hi = float(np.max(t - reach))
    t_lo = float(np.min(t + reach))
    if t_lo > t_hi:  # a sphere suffices; put it mid-way
        t_lo = t_hi = 0.5 * (t_lo + t_hi)
    base = center2[0] * u + center2[1] * w
    # Padding after the fit is a Minkowski sum: the segment stays, the radius grows.
    return Capsule(base + t_lo * axis, base + t_hi * axis, float(radius + margin))


def fit_capsule(points: npt.ArrayLike, margin: float = 0.0) -> Capsule:
    """Smallest-volume bounding capsule among a few candidate axes.

    Args:
        points: Vertices, shape (n, 3) [m], in the frame the capsule is wanted in.
        margin: Extra radius added after fitting [m] (>= 0).

    Returns:
        A capsule containing every point (to within ``margin``).
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
        raise RobotModelError("fit_capsule needs an (n >= 2, 3) array of points")
    if margin < 0.0:
        raise RobotModelError("fit_capsule margin must be >= 0")
    pts = np.unique(pts, axis=0)  # STL files repeat each vertex once per triangle
    centered = pts - pts.mean(axis=0)
    _, _, vt = np.linalg.svd(centered, full_matrices=False)
    candidates = [*np.eye(3), *vt]
    capsules = [_capsule_along(pts, axis, margin) for axis in candidates]
    return min(capsules, key=lambda c: c.volume)


def fit_box(points: npt.ArrayLike, margin: float = 0.0) -> Box:
    """Bounding box aligned with the points' frame (the link frame) [m].

    Args:
        points: Vertices, shape (n, 3) [m].
        margin: Added to every half extent [m] (>= 0).
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 1:
        raise RobotModelError("fit_box needs an (n, 3) array of points")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return Box((lo + hi) / 2.0, np.eye(3), (hi - lo) / 2.0 + margin)
