"""A saved episode replayed in MuJoCo's interactive viewer, at real time."""

from __future__ import annotations

import time

from ...sim.log import EpisodeLog
from .scene import LogScene


def replay_in_viewer(log: EpisodeLog, speed: float = 1.0, loop: bool = False) -> None:
    """Step through ``log`` in ``mujoco.viewer`` at ``speed`` times real time.

    The markers and the caption are those of the videos (:class:`~.scene.LogScene`).
    Returns when the window is closed; at the end of the log the last tick stays on
    screen, or the replay starts over with ``loop``. Needs a display.

    Args:
        log: The episode.
        speed: Replay speed [-] (1: real time).
        loop: Start over at the end instead of holding the last tick.
    """
    import mujoco.viewer

    scene = LogScene(log)
    t = log.t
    with mujoco.viewer.launch_passive(
        scene.model, scene.data, show_left_ui=False, show_right_ui=False
    ) as viewer:
        viewer.cam.lookat[:] = scene.camera.lookat
        viewer.cam.distance = scene.camera.distance
        viewer.cam.azimuth = scene.camera.azimuth
        viewer.cam.elevation = scene.camera.elevation
        started = time.perf_counter()
        shown = -1
        while viewer.is_running():
            elapsed = (time.perf_counter() - started) * speed
            if loop and elapsed > t[-1] - t[0]:
                started = time.perf_counter()
                elapsed = 0.0
            row = scene.row_at(float(t[0]) + elapsed)
            if row != shown:
                with viewer.lock():
                    scene.show(row)
                    viewer.user_scn.ngeom = 0
                    scene.decorate(viewer.user_scn)
                viewer.set_texts(
                    [(None, gridpos, left, right) for gridpos, left, right in scene.overlays()]
                )
                viewer.sync()
                shown = row
            time.sleep(min(log.dt, 0.02) / max(speed, 1e-3))


__all__ = ["replay_in_viewer"]
