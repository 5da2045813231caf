"""Replay an OpenFace track frame by frame, at the recording's pace or as fast as possible."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator

from ..core.exceptions import ConfigError
from .openface import OpenFaceFrame, OpenFaceTrack


def replay(
    track: OpenFaceTrack,
    *,
    realtime: bool = True,
    speed: float = 1.0,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
) -> Iterator[OpenFaceFrame]:
    r"""Yield a track's frames in timestamp order, optionally at their own pace.

    In real time, frame :math:`k` is yielded no earlier than

    .. math::

        w_k = w_0 + (t_k - t_0) / \text{speed}

    on ``clock`` (:math:`w_0` is the clock when the first frame is yielded). A
    consumer slower than the recording is never made to wait: late frames are
    yielded at once (none are dropped), so the replay catches up by running fast.
    An image sequence (all timestamps equal) is yielded without waiting.

    Args:
        track: The frames to replay (the reader guarantees their order).
        realtime: Wait between frames so they arrive at the recording's pace;
            ``False`` yields them as fast as the consumer takes them.
        speed: Playback rate in real time, e.g. 2.0 for twice as fast [-] (> 0).
        clock: Monotonic clock [s]; injectable for tests.
        sleep: Function that waits a number of seconds; injectable for tests.

    Yields:
        Each frame of ``track``.

    Raises:
        ConfigError: If ``speed`` is not positive and finite (a ``ValueError``).
    """
    if not (speed > 0.0 and speed < float("inf")):
        raise ConfigError(f"replay: speed must be positive and finite, got {speed!r}")
    return _replay(track, realtime, speed, clock, sleep)


def _replay(
    track: OpenFaceTrack,
    realtime: bool,
    speed: float,
    clock: Callable[[], float],
    sleep: Callable[[float], None],
) -> Iterator[OpenFaceFrame]:
    if len(track) == 0:
        return
    t0 = float(track.timestamp[0])
    w0: float | None = None
    for frame in track:
        if realtime:
            if w0 is None:
                w0 = clock()
            else:
                wait = w0 + (frame.t - t0) / speed - clock()
                if wait > 0.0:
                    sleep(wait)
        yield frame
