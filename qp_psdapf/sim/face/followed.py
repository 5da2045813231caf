"""An OpenFace CSV followed while OpenFace writes it, on the simulation clock (``--follow``).

:class:`FollowedFace` is the live counterpart of
:class:`~qp_psdapf.sim.face.ReplayedFace`: the frames come from an
:class:`~qp_psdapf.human.openface.follower.OpenFaceFollower` as their rows arrive,
and they are placed on the sim clock by OpenFace's own timestamps, as a replay
places them: the first frame captured at sim time ``offset``, frame :math:`k` at
``offset + (t_k - t_0)``, delivered ``latency`` later.

**Pacing.** A tick at sim time :math:`t` may only use the frames delivered by
:math:`t`, and it cannot know that none is still to come until a frame delivered
after :math:`t` has arrived. So :meth:`FollowedFace.frames` *blocks* (the follower
polls the file) until such a frame has arrived: when the simulation runs ahead of
the writer it waits for it, and the episode runs at the writer's pace, i.e. in real
time behind a live OpenFace. Where the rows are already in the file (a writer ahead
of the simulation, or finished) nothing waits. Which frame a tick uses depends on the
timestamps only, never on when the rows arrived, so a run is the run of the
finished file unless the writer stalls.

**A stalled writer** (no new byte for the follower's ``stall_timeout``): the face is
lost, the worst case. The tick that finds the stall gets one invalid frame ("OpenFace
stalled"), captured at that tick, and the episode goes on without waiting. Each
further tick takes whatever rows have arrived since, without blocking; once rows come
again the pacing resumes. Rows that arrive after a stall are delivered at the first
tick after they arrive, with their (old) capture times, which the estimator judges
stale (invalid) until the frames are fresh again.

**A finished writer** (the follower's rule: the writer's process gone, or its
``end_after`` silence): the tick after the last frame gets one invalid frame ("the
OpenFace recording ended"), since the person's face is no longer observed, and the
episode runs on to its duration without waiting.

**A file that breaks** while it is followed (truncated or replaced): the face is lost
for the rest of the episode (one invalid frame with the reason). A file that is not
an OpenFace CSV, or that never appears, stops the episode: the follower's
:class:`~qp_psdapf.core.exceptions.InputFileError` before the first frame propagates.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Iterator
from dataclasses import replace

from ...core.exceptions import ConfigError, InputFileError
from ...human.openface import OpenFaceFrame
from ...human.openface.follower import OpenFaceFollower, WriterStalledError
from .source import DEFAULT_LATENCY, check_interval


class FollowedFace:
    """An OpenFace CSV followed while it is written, played on the simulation clock.

    Args:
        follower: The file's follower (not iterated elsewhere).
        offset: Sim time of the file's first frame [s].
        latency: Capture-to-delivery delay [s] (>= 0).

    Attributes:
        waited: Wall time the ticks spent waiting for rows [s].
        stalls: How many stalls were met.
        ended: Why the stream ended (``None`` while it goes on).
    """

    def __init__(
        self,
        follower: OpenFaceFollower,
        *,
        offset: float = 0.0,
        latency: float = DEFAULT_LATENCY,
    ) -> None:
        if not math.isfinite(offset):
            raise ConfigError(f"FollowedFace: offset must be finite, got {offset!r}")
        if not (math.isfinite(latency) and latency >= 0.0):
            raise ConfigError(f"FollowedFace: latency must be >= 0 s, got {latency!r}")
        self.follower = follower
        self.offset = float(offset)
        self.latency = float(latency)
        self.waited = 0.0
        self.stalls = 0
        self.ended: str | None = None
        self._t0: float | None = None
        self._pending: deque[tuple[float, OpenFaceFrame]] = deque()  # (delivery, frame)
        self._newest = -math.inf  # delivery time of the newest frame that arrived
        self._frames = 0
        self._stalled = False
        self._lost: str | None = None  # the reason of an invalid frame still to deliver
        self._iterator: Iterator[OpenFaceFrame] | None = None

    def frames(self, t_from: float, t_to: float) -> list[OpenFaceFrame]:
        """The frames delivered by ``t_to`` and not yet returned [s], in order.

        Blocks until a frame delivered after ``t_to`` has arrived, or the writer
        stalls or finishes (see the module). ``.t`` is the sim capture time.

        Raises:
            InputFileError: Before the first frame: the file never appeared, or it
                is not an OpenFace CSV.
        """
        check_interval(t_from, t_to)
        if t_to <= t_from:
            return []
        self._pump(t_to)
        out = []
        while self._pending and self._pending[0][0] <= t_to:
            out.append(self._pending.popleft()[1])
        if self._lost is not None and not self._pending:
            out.append(
                OpenFaceFrame(
                    t=t_to, valid=False, invalid_reason=self._lost, success=False, confidence=0.0
                )
            )
            self._lost = None
        return out

    def _pump(self, t_to: float) -> None:
        """Take the frames that arrived; wait for more while none is delivered after ``t_to``."""
        if self.ended is not None:
            return
        if self._stalled:
            if not self._take(self.follower.read_available()):
                return
            self._stalled = False  # rows again: paced again
        start = time.monotonic()
        try:
            while self._newest <= t_to:
                if self._iterator is None:
                    self._iterator = iter(self.follower)
                self._take([next(self._iterator)])
        except StopIteration:
            self._end("the OpenFace recording ended")
        except WriterStalledError as error:
            self._iterator = None  # resumes from the follower's place
            self._stalled = True
            self.stalls += 1
            self._lost = f"OpenFace stalled: {error.reason}"
        except InputFileError as error:
            if not self._frames:
                raise
            self._end(f"the OpenFace stream broke: {error.reason}")
        finally:
            self.waited += time.monotonic() - start

    def _take(self, frames: list[OpenFaceFrame]) -> bool:
        """Queue arrived frames on the sim clock; whether there were any."""
        for frame in frames:
            if self._t0 is None:
                self._t0 = frame.t
            capture = self.offset + (frame.t - self._t0)
            self._newest = max(self._newest, capture + self.latency)
            self._pending.append((capture + self.latency, replace(frame, t=capture)))
        self._frames += len(frames)
        return bool(frames)

    def _end(self, why: str) -> None:
        self.ended = why
        self._lost = why
        self.follower.close()


__all__ = ["FollowedFace"]
