"""A saved episode put back into the scene, one log row at a time, with its markers.

:class:`LogScene` sets TIAGo's joints and the person's mocap bodies from a row of an
:class:`~qp_psdapf.sim.log.EpisodeLog` and draws what the episode is about on top:

* the true hand, in a green halo;
* the predicted hand :math:`P_{pre}` (red), joined to the true hand by a thin red
  line, when the method predicts one;
* the separation: a line between the closest points of the robot's collision geoms
  and the person's geoms, blue at two ``d_min`` or more, amber below, red below
  ``d_min``; none when no pair is within the meter's cap (0.6 m);
* a caption: method, scenario, time, the logged separation and ``d_min``.

The scene is the table scene with TIAGo's visual meshes (the runs use the same scene
with collision geoms only: the joints and geoms are the same). The head turns by the
logged ``turn_angle`` (the gaze, head plus eyes) and the forearm points at the logged
elbow. The table's objects (box, stapler, cup) are not in the log and stay where the
scene puts them; the second hand of the two-handed strike is not drawn.
"""

from __future__ import annotations

import copy
import functools
import math

import mujoco
import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError, DataError
from ...core.names import HAND_BODY, HEAD_BODY
from ...core.rotations import head_quaternion, x_axis_quaternion
from ...qp.limits import human_geoms, robot_collision_geoms
from ...robot import TiagoOptions
from ...robot.scenes import load_scene
from ...safety.meter import SEPARATION_CAP
from ...sim.log import EpisodeLog
from .gl import Overlay

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: The default view (a free camera): from the robot's right, the table in the middle.
VIEW_LOOKAT = (0.8, 0.0, 1.0)
VIEW_DISTANCE = 2.4
VIEW_AZIMUTH = 90.0
VIEW_ELEVATION = -18.0
#: Marker colours (RGBA).
TRUE_HAND_RGBA = (0.1, 0.85, 0.25, 0.35)
PREDICTED_HAND_RGBA = (0.9, 0.1, 0.1, 0.55)
SEPARATION_RGBA = {"clear": (0.2, 0.55, 1.0, 1.0), "near": (1.0, 0.7, 0.0, 1.0)}
VIOLATION_RGBA = (1.0, 0.05, 0.05, 1.0)
#: Marker sizes [m].
TRUE_HAND_RADIUS = 0.07
PREDICTED_HAND_RADIUS = 0.045
LINE_RADIUS = 0.006
#: Slack when matching a frame's time to the log's ticks [s].
TIME_SLACK = 1e-9

_IDENTITY = np.eye(3).reshape(9)


@functools.lru_cache(maxsize=1)
def _video_model() -> mujoco.MjModel:
    """The table scene with visual meshes, built once per process (copied per use)."""
    model = load_scene("table", TiagoOptions(visual_meshes=True))
    # Software OpenGL (Mesa's llvmpipe) spends most of a frame on the floor's mirror
    # pass and a 4096 px shadow map: no mirror, a 1024 px shadow map, no multisampling
    # draw a frame in about a quarter of the time (~70 ms at 640 x 480 on two cores).
    model.mat_reflectance[:] = 0.0
    model.vis.quality.shadowsize = 1024
    model.vis.quality.offsamples = 0
    return model


def video_model() -> mujoco.MjModel:
    """A fresh copy of the scene the videos draw (the caller may change it)."""
    return copy.copy(_video_model())


def frame_count(t: FloatArray, fps: float) -> int:
    """Frames of an episode logged at times ``t`` [s]: ``floor((t[-1] - t[0]) fps) + 1``.

    One frame every ``1 / fps`` seconds of log time from the first tick, the last at
    or before the last tick: 60 for 2 s at 100 Hz (ticks 0 … 1.99 s) and 30 fps.

    Raises:
        ConfigError: ``fps`` is not positive.
    """
    if not fps > 0:
        raise ConfigError(f"fps must be positive, got {fps}")
    if len(t) == 0:
        return 0
    return math.floor((float(t[-1]) - float(t[0])) * fps + TIME_SLACK) + 1


def frame_rows(t: FloatArray, fps: float) -> IntArray:
    """The log row each frame shows: the last tick at or before ``t[0] + j / fps``."""
    times = float(t[0]) + np.arange(frame_count(t, fps)) / fps if len(t) else np.zeros(0)
    rows = np.searchsorted(t, times + TIME_SLACK, side="right") - 1
    return np.clip(rows, 0, max(len(t) - 1, 0)).astype(np.int64)


class LogScene:
    """An episode's log replayed in the table scene.

    Args:
        log: The episode.
        camera: A camera of the scene (``overview``, ``side``), or ``None`` for the
            default view (:data:`VIEW_LOOKAT` …).
        model: The scene to draw in, shared with a renderer (default: a fresh
            :func:`video_model`).

    Raises:
        DataError: The log is empty or its series have the wrong shapes.
        ConfigError: ``camera`` is not one of the scene's.
    """

    def __init__(
        self, log: EpisodeLog, camera: str | None = None, model: mujoco.MjModel | None = None
    ) -> None:
        log.validate()
        if len(log) == 0:
            raise DataError("the episode log has no ticks")
        self.log = log
        self.model = video_model() if model is None else model
        self.data = mujoco.MjData(self.model)
        self.camera = self._camera(camera)
        self.d_min = float(log.meta.get("d_min", math.nan))
        self.row = 0
        m = self.model
        self._hand = int(m.body_mocapid[m.body(HAND_BODY).id])
        self._head = int(m.body_mocapid[m.body(HEAD_BODY).id])
        self._hand_quat = m.body_quat[m.body(HAND_BODY).id].copy()
        self._pairs = [(r, h) for r in robot_collision_geoms(m) for h in human_geoms(m)]
        self._fromto = np.zeros(6)
        self.show(0)

    def _camera(self, name: str | None) -> mujoco.MjvCamera:
        camera = mujoco.MjvCamera()
        if name is None:
            camera.type = mujoco.mjtCamera.mjCAMERA_FREE
            camera.lookat[:] = VIEW_LOOKAT
            camera.distance = VIEW_DISTANCE
            camera.azimuth = VIEW_AZIMUTH
            camera.elevation = VIEW_ELEVATION
            return camera
        index = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        if index < 0:
            names = [self.model.camera(i).name for i in range(self.model.ncam)]
            raise ConfigError(f"the scene has no camera {name!r}; it has {', '.join(names)}")
        camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        camera.fixedcamid = index
        return camera

    def row_at(self, time: float) -> int:
        """The row shown at ``time`` [s]: the last tick at or before it (clipped to the log)."""
        row = int(np.searchsorted(self.log.t, time + TIME_SLACK, side="right")) - 1
        return min(max(row, 0), len(self.log) - 1)

    def show(self, row: int) -> None:
        """Put the scene in the state of log row ``row`` (joints, person) and compute it."""
        log, data = self.log, self.data
        self.row = row
        data.qpos[:8] = log.q[row]
        data.mocap_pos[self._hand] = log.hand[row]
        forearm = log.elbow[row] - log.hand[row]
        finite = bool(np.all(np.isfinite(forearm)))
        data.mocap_quat[self._hand] = x_axis_quaternion(forearm) if finite else self._hand_quat
        data.mocap_pos[self._head] = log.head[row]
        turn = float(log.turn_angle[row])
        data.mocap_quat[self._head] = head_quaternion(turn if math.isfinite(turn) else 0.0, 0.0)
        mujoco.mj_forward(self.model, data)

    def closest(self) -> tuple[float, FloatArray, FloatArray] | None:
        """The closest robot–person pair of the state shown.

        Returns:
            ``(distance [m], point on the robot [m], point on the person [m])``, or
            ``None`` when no pair is within :data:`SEPARATION_CAP`.
        """
        best: tuple[float, FloatArray, FloatArray] | None = None
        for robot, person in self._pairs:
            distance = mujoco.mj_geomDistance(
                self.model, self.data, robot, person, SEPARATION_CAP, self._fromto
            )
            if distance < SEPARATION_CAP and (best is None or distance < best[0]):
                best = (float(distance), self._fromto[:3].copy(), self._fromto[3:].copy())
        return best

    def decorate(self, scene: mujoco.MjvScene) -> None:
        """Add the markers of the row shown to ``scene`` (after MuJoCo filled it)."""
        log, row = self.log, self.row
        hand = np.asarray(log.hand[row], dtype=float)
        _sphere(scene, hand, TRUE_HAND_RADIUS, TRUE_HAND_RGBA)
        predicted = np.asarray(log.predicted_hand[row], dtype=float)
        if np.all(np.isfinite(predicted)):
            _sphere(scene, predicted, PREDICTED_HAND_RADIUS, PREDICTED_HAND_RGBA)
            _line(scene, hand, predicted, 0.5 * LINE_RADIUS, PREDICTED_HAND_RGBA)
        pair = self.closest()
        if pair is not None:
            _line(scene, pair[1], pair[2], LINE_RADIUS, self._separation_rgba(pair[0]))

    def _separation_rgba(self, distance: float) -> tuple[float, float, float, float]:
        if not math.isfinite(self.d_min):
            return SEPARATION_RGBA["clear"]
        if distance < self.d_min:
            return VIOLATION_RGBA
        return SEPARATION_RGBA["near" if distance < 2.0 * self.d_min else "clear"]

    def overlays(self) -> list[Overlay]:
        """The caption of the row shown (top left) and the legend (top right)."""
        log, row = self.log, self.row
        meta = log.meta
        separation = float(log.separation[row])
        shown = (
            f">= {SEPARATION_CAP:.2f} m" if separation >= SEPARATION_CAP else f"{separation:.3f} m"
        )
        caption = (
            "method\nscenario\nt\nseparation\nd_min",
            f"{meta.get('method', '?')}\n{meta.get('scenario', '?')} (seed {meta.get('seed', '?')})"
            f"\n{float(log.t[row]):.2f} s\n{shown}\n{self.d_min:.3f} m",
        )
        legend = (
            "true hand\npredicted hand\nseparation",
            "green halo\nred ball\nline (amber < 2 d_min, red < d_min)",
        )
        return [
            (int(mujoco.mjtGridPos.mjGRID_TOPLEFT), *caption),
            (int(mujoco.mjtGridPos.mjGRID_TOPRIGHT), *legend),
        ]


def _add(
    scene: mujoco.MjvScene, kind: int, size: FloatArray, pos: FloatArray, rgba: tuple[float, ...]
) -> mujoco.MjvGeom | None:
    """A user geom appended to ``scene``, or ``None`` when the scene is full."""
    if scene.ngeom >= scene.maxgeom:
        return None
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(geom, kind, size, pos, _IDENTITY, np.asarray(rgba, dtype=np.float32))
    scene.ngeom += 1
    return geom


def _sphere(
    scene: mujoco.MjvScene, centre: FloatArray, radius: float, rgba: tuple[float, ...]
) -> None:
    _add(scene, mujoco.mjtGeom.mjGEOM_SPHERE, np.full(3, radius), centre, rgba)


def _line(
    scene: mujoco.MjvScene,
    start: FloatArray,
    end: FloatArray,
    radius: float,
    rgba: tuple[float, ...],
) -> None:
    geom = _add(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), start, rgba)
    if geom is not None:
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, radius, start, end)


__all__ = [
    "LogScene",
    "frame_count",
    "frame_rows",
    "video_model",
]
