"""The videos and stills of saved episodes: MP4 through imageio's ffmpeg, PNG.

imageio and imageio-ffmpeg (which ships an ffmpeg binary) are optional: ``pip install
'qp-psdapf[video]'``. Every file is written under a temporary name in its folder
and renamed when complete, so a reader never sees half a video.
"""

from __future__ import annotations

import os
import secrets
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...core.exceptions import ConfigError, MissingDependencyError
from ...sim.log import EpisodeLog
from .gl import OffscreenRenderer, UInt8Array
from .scene import LogScene, frame_rows

#: Frames per second of log time.
VIDEO_FPS = 30.0
#: Image size [px] (multiples of 16, as H.264 wants).
VIDEO_WIDTH = 640
VIDEO_HEIGHT = 480
INSTALL_HINT = "pip install 'qp-psdapf[video]'"


@dataclass(frozen=True)
class VideoSettings:
    """How a video is drawn.

    Attributes:
        fps: Frames per second of log time (one frame every ``1 / fps`` s of the log).
        width: Image width [px]; a multiple of 16 keeps ffmpeg from resizing.
        height: Image height [px].
        camera: A camera of the scene (``overview``, ``side``) or ``None`` for the
            default view.
        shadows: Draw shadows (off: a frame in about a third of the time).
    """

    fps: float = VIDEO_FPS
    width: int = VIDEO_WIDTH
    height: int = VIDEO_HEIGHT
    camera: str | None = None
    shadows: bool = True

    def __post_init__(self) -> None:
        if not self.fps > 0:
            raise ConfigError(f"fps must be positive, got {self.fps}")
        if self.width < 16 or self.height < 16:
            raise ConfigError(f"image size must be at least 16x16, got {self.width}x{self.height}")


@dataclass(frozen=True)
class VideoResult:
    """A video written.

    Attributes:
        path: The MP4 file.
        frames: Frames in it.
        render_s: Wall time spent drawing the frames [s].
        total_s: Wall time of the whole video, encoding included [s].
    """

    path: Path
    frames: int
    render_s: float
    total_s: float


def imageio_module() -> Any:
    """The ``imageio.v2`` module, once imageio-ffmpeg has found its ffmpeg binary.

    Raises:
        MissingDependencyError: imageio or imageio-ffmpeg is not installed.
    """
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg
    except ImportError as error:
        missing = error.name or error
        raise MissingDependencyError(
            f"videos need imageio and imageio-ffmpeg ({missing} is missing): {INSTALL_HINT}"
        ) from error
    try:
        imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError as error:  # the wheel's binary is gone and none is on PATH
        raise MissingDependencyError(
            f"no ffmpeg for the videos ({error}): {INSTALL_HINT}"
        ) from error
    return imageio


def default_video_path(log_path: str | Path) -> Path:
    """Where the video of a saved log goes: ``<run>/videos/<name>.mp4`` beside ``<run>/logs/``.

    A log outside a ``logs`` folder gets its video beside it (``<name>.mp4``).
    """
    log_path = Path(log_path)
    if log_path.parent.name == "logs":
        return log_path.parent.parent / "videos" / f"{log_path.stem}.mp4"
    return log_path.with_suffix(".mp4")


def _temporary(path: Path) -> Path:
    """A temporary name beside ``path`` with its suffix (ffmpeg picks the format by it)."""
    return path.with_name(f".{path.stem}.{os.getpid()}.{secrets.token_hex(4)}{path.suffix}")


def _renderer(settings: VideoSettings, scene: LogScene) -> OffscreenRenderer:
    return OffscreenRenderer(scene.model, settings.width, settings.height, shadows=settings.shadows)


def render_frame(scene: LogScene, renderer: OffscreenRenderer, row: int) -> UInt8Array:
    """The image of log row ``row``: the state, its markers and its caption."""
    scene.show(row)
    return renderer.render(scene.data, scene.camera, scene.decorate, scene.overlays())


def write_video(
    log: EpisodeLog,
    path: str | Path,
    settings: VideoSettings | None = None,
    progress: Callable[[int], None] | None = None,
) -> VideoResult:
    """Write the MP4 of an episode: :func:`~.scene.frame_count` frames at ``settings.fps``.

    Args:
        log: The episode.
        path: The MP4 file (folders created; replaced when complete).
        settings: Frame rate, size, camera.
        progress: Called with each frame's index once it is drawn.

    Returns:
        What was written.

    Raises:
        MissingDependencyError: imageio or imageio-ffmpeg is missing, or no offscreen
            OpenGL context can be opened.
    """
    return write_videos([(log, Path(path))], settings, progress)[0]


def write_videos(
    jobs: Iterable[tuple[EpisodeLog, Path]],
    settings: VideoSettings | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[VideoResult]:
    """Write one MP4 per ``(log, path)``, all drawn by one OpenGL context."""
    settings = settings or VideoSettings()
    imageio = imageio_module()
    results = []
    renderer: OffscreenRenderer | None = None
    try:
        for log, path in jobs:
            scene = LogScene(log, settings.camera, None if renderer is None else renderer.model)
            if renderer is None:
                renderer = _renderer(settings, scene)
            results.append(_encode(imageio, scene, renderer, Path(path), settings, progress))
    finally:
        if renderer is not None:
            renderer.close()
    return results


def _encode(
    imageio: Any,
    scene: LogScene,
    renderer: OffscreenRenderer,
    path: Path,
    settings: VideoSettings,
    progress: Callable[[int], None] | None,
) -> VideoResult:
    """Draw every frame of ``scene``'s log into ``path``."""
    started = time.perf_counter()
    render_s = 0.0
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    rows = frame_rows(scene.log.t, settings.fps)
    try:
        writer = imageio.get_writer(
            tmp,
            format="FFMPEG",
            mode="I",
            fps=settings.fps,
            codec="libx264",
            pixelformat="yuv420p",
            macro_block_size=16,
            ffmpeg_log_level="error",
        )
        with writer:
            for j, row in enumerate(rows):
                drawing = time.perf_counter()
                frame = render_frame(scene, renderer, int(row))
                render_s += time.perf_counter() - drawing
                writer.append_data(frame)
                if progress is not None:
                    progress(j)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return VideoResult(path, len(rows), render_s, time.perf_counter() - started)


def write_still(
    log: EpisodeLog,
    at: float,
    path: str | Path,
    settings: VideoSettings | None = None,
) -> Path:
    """Write the frame of an episode at time ``at`` [s] (the last tick at or before it) as PNG.

    Raises:
        MissingDependencyError: imageio is missing, or no offscreen OpenGL context.
    """
    settings = settings or VideoSettings()
    imageio = imageio_module()
    scene = LogScene(log, settings.camera)
    with _renderer(settings, scene) as renderer:
        frame = render_frame(scene, renderer, scene.row_at(at))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    try:
        imageio.imwrite(tmp, frame, format="PNG", optimize=True)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


__all__ = [
    "INSTALL_HINT",
    "VIDEO_FPS",
    "VIDEO_HEIGHT",
    "VIDEO_WIDTH",
    "VideoResult",
    "VideoSettings",
    "default_video_path",
    "imageio_module",
    "render_frame",
    "write_still",
    "write_video",
    "write_videos",
]
