"""``qp-psdapf view``.

Replay a saved episode log (``<out>/logs/<method>.npz``): in MuJoCo's interactive
viewer where there is a display, as an MP4 where there is none (or with ``--video``),
or as one PNG still (``--png``).
"""

from __future__ import annotations

import argparse
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.video import (
    VIDEO_FPS,
    VIDEO_HEIGHT,
    VIDEO_WIDTH,
    VideoSettings,
    default_video_path,
    frame_count,
    has_display,
    replay_in_viewer,
    write_still,
    write_video,
)
from ..core.exceptions import ConfigError, InputFileError
from ..sim.log import EpisodeLog
from .progress import progress_bar
from .sim_args import output_file, pixels, positive_number
from .summaries import SUMMARIES

HELP = SUMMARIES["view"]


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the subcommand and its arguments."""
    parser: argparse.ArgumentParser = subparsers.add_parser("view", help=HELP, description=HELP)
    parser.add_argument(
        "log", metavar="LOG", type=Path, help="an episode log (.npz under <out>/logs/)"
    )
    parser.add_argument(
        "--video",
        nargs="?",
        const="",
        default=None,
        metavar="PATH",
        help="write the MP4 even with a display (default PATH: <out>/videos/<method>.mp4 "
        "for <out>/logs/<method>.npz, else LOG with .mp4); without a display it is written "
        "anyway",
    )
    parser.add_argument(
        "--png",
        type=Path,
        default=None,
        metavar="PATH",
        help="write one still (the frame at --frame) as PNG instead",
    )
    parser.add_argument(
        "--frame",
        type=float,
        default=None,
        metavar="T",
        help="time of the still [s] (default: the tick of the smallest separation)",
    )
    parser.add_argument(
        "--fps",
        type=positive_number,
        default=VIDEO_FPS,
        help=f"video frame rate (default {VIDEO_FPS:g})",
    )
    parser.add_argument(
        "--width", type=pixels, default=VIDEO_WIDTH, help=f"image width (default {VIDEO_WIDTH})"
    )
    parser.add_argument(
        "--height",
        type=pixels,
        default=VIDEO_HEIGHT,
        help=f"image height (default {VIDEO_HEIGHT})",
    )
    parser.add_argument(
        "--camera",
        default=None,
        help="a camera of the scene (overview, side; default: a view from the robot's right)",
    )
    parser.add_argument("--no-shadows", action="store_true", help="draw no shadows (faster frames)")
    parser.add_argument(
        "--speed",
        type=positive_number,
        default=1.0,
        help="viewer replay speed (default 1: real time)",
    )
    parser.add_argument("--loop", action="store_true", help="viewer: start over at the end")
    return parser


def load_log(path: Path) -> EpisodeLog:
    """The episode log at ``path``.

    Raises:
        InputFileError: No such file, or not an episode log.
    """
    if not path.is_file():
        raise InputFileError(path, "no such file" if not path.exists() else "not a file")
    try:
        log = EpisodeLog.load(path)
    except (zipfile.BadZipFile, EOFError, KeyError) as error:
        raise InputFileError(path, f"not an episode log: {error}") from error
    except ValueError as error:  # not a .npz of arrays at all (numpy's pickle refusal)
        raise InputFileError(
            path, "not an episode log (a .npz that EpisodeLog.save writes, under <out>/logs/)"
        ) from error
    if len(log) == 0:
        raise InputFileError(path, "the episode log has no ticks")
    return log


def run(args: argparse.Namespace) -> int:
    """Write the still or the video, or open the viewer."""
    if args.frame is not None and args.png is None:
        raise ConfigError("--frame T is the time of the --png still; give --png PATH too")
    log = load_log(args.log)
    settings = VideoSettings(
        args.fps, args.width, args.height, args.camera, shadows=not args.no_shadows
    )
    if args.png is not None:
        at = float(log.t[int(np.argmin(log.separation))]) if args.frame is None else args.frame
        first, last = float(log.t[0]), float(log.t[-1])
        if not first <= at <= last:
            raise ConfigError(f"--frame {at:g} s is outside the episode ({first:g} to {last:g} s)")
        path = write_still(log, at, output_file(args.png, "--png"), settings)
        print(f"still:  {path} (t = {at:.2f} s)")
        return 0
    if args.video is not None or not has_display():
        path = output_file(
            Path(args.video) if args.video else default_video_path(args.log), "--video"
        )
        frames = frame_count(log.t, settings.fps)
        with progress_bar(frames, "video") as bar:
            result = write_video(log, path, settings, progress=lambda _j: bar.update(1))
        print(
            f"video:  {result.path} ({result.frames} frames at {settings.fps:g} fps, "
            f"{result.render_s / max(result.frames, 1) * 1e3:.0f} ms a frame)"
        )
        return 0
    replay_in_viewer(log, speed=args.speed, loop=args.loop)
    return 0
