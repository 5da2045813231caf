"""Videos of saved episodes: offscreen MP4s, PNG stills, and the interactive replay.

A video is drawn from an :class:`~qp_psdapf.sim.log.EpisodeLog` alone (the same code
serves ``qp-psdapf compare --video`` and ``qp-psdapf view``): TIAGo's joints and the
person's mocap bodies are set from each row, MuJoCo computes the scene and draws it
offscreen, and imageio's ffmpeg encodes the frames as H.264 MP4.

Frames: one every ``1 / fps`` seconds of log time from the first tick, each showing
the last tick at or before its time, so an episode logged at ``t[0] … t[N-1]`` gives
``floor((t[N-1] - t[0]) * fps) + 1`` frames (:func:`frame_count`): 60 for a 2 s
episode at 100 Hz (ticks 0 … 1.99 s) and the default 30 fps, 640 x 480 px.

Modules: ``gl`` (the OpenGL context, chosen per use: MuJoCo reads ``MUJOCO_GL`` only
at its import; :class:`OffscreenRenderer`), ``scene`` (:class:`LogScene`: a log row as
a scene, its markers and caption), ``writer`` (:func:`write_video`,
:func:`write_videos`, :func:`write_still`; imageio is optional: ``pip install
'qp-psdapf[video]'``), ``interactive`` (:func:`replay_in_viewer`).
"""

from __future__ import annotations

from .gl import GL_BACKENDS, OffscreenRenderer, gl_backend, has_display
from .interactive import replay_in_viewer
from .scene import LogScene, frame_count, frame_rows, video_model
from .writer import (
    INSTALL_HINT,
    VIDEO_FPS,
    VIDEO_HEIGHT,
    VIDEO_WIDTH,
    VideoResult,
    VideoSettings,
    default_video_path,
    imageio_module,
    render_frame,
    write_still,
    write_video,
    write_videos,
)

__all__ = [
    "GL_BACKENDS",
    "INSTALL_HINT",
    "VIDEO_FPS",
    "VIDEO_HEIGHT",
    "VIDEO_WIDTH",
    "LogScene",
    "OffscreenRenderer",
    "VideoResult",
    "VideoSettings",
    "default_video_path",
    "frame_count",
    "frame_rows",
    "gl_backend",
    "has_display",
    "imageio_module",
    "render_frame",
    "replay_in_viewer",
    "video_model",
    "write_still",
    "write_video",
    "write_videos",
]
