"""An OpenFace recording (e.g. a ``--face-csv`` file) played on the simulation clock."""

from __future__ import annotations

import bisect
import dataclasses
import math

import numpy as np

from ...core.exceptions import ConfigError
from ...human.estimator import HumanStateEstimator
from ...human.openface import OpenFaceFrame, OpenFaceTrack
from .source import DEFAULT_LATENCY, check_interval, loop_period
from .truth import FaceTruth, face_truth


class ReplayedFace:
    """An OpenFace recording played on the simulation clock.

    The file's first frame is captured at sim time ``offset``; frame :math:`k` at
    ``offset + (t_k - t_0)`` and delivered ``latency`` later, its ``.t`` the sim
    capture time (validity, reasons, values, ``frame_number`` and ``line`` as
    read). With ``loop`` the recording repeats with period
    ``duration + median frame interval``; otherwise no frame follows the last.

    Args:
        track: The recording (:func:`~qp_psdapf.human.read_openface`); not an
            image sequence, at least one frame.
        offset: Sim time of the file's first frame [s].
        loop: Repeat the recording.
        latency: Capture-to-delivery delay [s] (>= 0).
    """

    def __init__(
        self,
        track: OpenFaceTrack,
        *,
        offset: float = 0.0,
        loop: bool = False,
        latency: float = DEFAULT_LATENCY,
    ) -> None:
        if len(track) == 0:
            raise ConfigError(f"ReplayedFace: {track.path} holds no frame")
        if track.is_image_sequence:
            raise ConfigError(
                f"ReplayedFace: {track.path} is an image sequence (all timestamps equal): "
                "it has no time axis to replay"
            )
        if not math.isfinite(offset):
            raise ConfigError(f"ReplayedFace: offset must be finite, got {offset!r}")
        if not (math.isfinite(latency) and latency >= 0.0):
            raise ConfigError(f"ReplayedFace: latency must be >= 0 s, got {latency!r}")
        self.track = track
        self.offset = float(offset)
        self.loop = bool(loop)
        self.latency = float(latency)
        rel = np.asarray(track.timestamp, dtype=float) - float(track.timestamp[0])
        self.period = loop_period(rel)
        self._rel = rel.tolist()
        self._delivery = (rel + (self.offset + self.latency)).tolist()
        self._frames = list(track)

    def capture_time(self, k: int, cycle: int = 0) -> float:
        """Sim capture time of frame ``k`` in loop ``cycle`` [s]."""
        return self.offset + self._rel[k] + cycle * self.period

    def frames(self, t_from: float, t_to: float) -> list[OpenFaceFrame]:
        """The frames delivered in ``(t_from, t_to]`` [s], in order (``.t`` = sim capture time).

        ``t_from`` may be ``-inf``.
        """
        check_interval(t_from, t_to)
        if t_to <= t_from:
            return []
        d = self._delivery
        cycles = [0]
        if self.loop:
            first = 0 if t_from == -math.inf else max(0, math.floor((t_from - d[-1]) / self.period))
            last = max(0, math.floor((t_to - d[0]) / self.period) + 1)
            cycles = list(range(first, last + 1))
        out: list[OpenFaceFrame] = []
        for m in cycles:
            shift = m * self.period
            i0 = bisect.bisect_right(d, t_from - shift)
            i1 = bisect.bisect_right(d, t_to - shift)
            for i in range(i0, i1):
                # guard the float edge of the shifted comparison
                when = d[i] + shift
                if t_from < when <= t_to:
                    out.append(dataclasses.replace(self._frames[i], t=self.capture_time(i, m)))
        return out

    def truth(self, estimator: HumanStateEstimator | None = None) -> FaceTruth:
        """:func:`face_truth` of this replay (same offset and loop)."""
        return face_truth(self.track, offset=self.offset, loop=self.loop, estimator=estimator)


__all__ = ["ReplayedFace"]
