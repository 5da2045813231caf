"""The recorded track: a hand (and elbow) path, and building it from samples with gaps.

Every reader of :mod:`qp_psdapf.sim.data` returns a :class:`HandTrajectory`:
times from 0 [s], the hand (wrist) and, when recorded, the elbow [m], in the
recording's frame turned **z-up**.

**Missing samples** (:func:`clean_track`): a sample whose hand has a NaN,
infinite or empty coordinate is missing. Missing samples at the start and end
are trimmed (time restarts at 0 at the first kept sample); interior ones are
filled by linear interpolation in time (:attr:`HandTrajectory.filled` counts
them). An elbow with fewer than two finite samples is dropped (``None``);
otherwise its gaps are interpolated and its ends held. Fewer than two finite
hand samples is an error.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError, InputFileError

FloatArray = npt.NDArray[np.float64]

Side = Literal["right", "left"]
"""Which arm a reader picks, for formats that hold both."""


@dataclass(frozen=True, eq=False)
class HandTrajectory:
    """A recorded hand (and elbow) path.

    Arrays are read-only after construction.

    Attributes:
        t: Sample times [s], shape (N,), strictly increasing, N >= 2.
        hand: Hand centre (the wrist, for every reader) [m], shape (N, 3).
        elbow: Elbow [m], shape (N, 3), or ``None`` when not recorded.
        source: Where it came from (file, selection, frame).
        filled: Interior hand samples filled by interpolation.
    """

    t: FloatArray
    hand: FloatArray
    elbow: FloatArray | None
    source: str
    filled: int = 0

    def __post_init__(self) -> None:
        t = np.array(self.t, dtype=float).reshape(-1)
        hand = np.array(self.hand, dtype=float)
        if t.size < 2 or hand.shape != (t.size, 3):
            raise ConfigError(
                f"HandTrajectory: need t (N,) and hand (N, 3) with N >= 2, got "
                f"{t.shape} and {hand.shape}"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(hand))):
            raise ConfigError("HandTrajectory: t and hand must be finite")
        if np.any(np.diff(t) <= 0.0):
            raise ConfigError("HandTrajectory: t must be strictly increasing")
        elbow = None
        if self.elbow is not None:
            elbow = np.array(self.elbow, dtype=float)
            if elbow.shape != hand.shape or not np.all(np.isfinite(elbow)):
                raise ConfigError("HandTrajectory: elbow must be finite, shaped like hand")
            elbow.flags.writeable = False
        t.flags.writeable = False
        hand.flags.writeable = False
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "hand", hand)
        object.__setattr__(self, "elbow", elbow)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def path_length(self) -> float:
        """Length of the hand's path [m] (includes tracking jitter)."""
        return float(np.sum(np.linalg.norm(np.diff(self.hand, axis=0), axis=1)))

    @property
    def mean_speed(self) -> float:
        """Path length over duration [m/s]."""
        return self.path_length / self.duration


def _fill(t: FloatArray, values: FloatArray, ok: npt.NDArray[np.bool_]) -> FloatArray:
    """``values`` with the rows not ``ok`` interpolated linearly in ``t`` (ends held)."""
    out = values.copy()
    if not np.all(ok):
        for c in range(values.shape[1]):
            out[~ok, c] = np.interp(t[~ok], t[ok], values[ok, c])
    return out


def clean_track(
    path: Path, t: FloatArray, hand: FloatArray, elbow: FloatArray | None, source: str
) -> HandTrajectory:
    """A track from raw samples: missing hand samples trimmed at the ends, interpolated inside.

    Args:
        path: The file the samples came from, for the error message.
        t: Sample times [s], shape (N,).
        hand: Hand positions [m], shape (N, 3), NaN or infinite where missing.
        elbow: Elbow positions [m], shape (N, 3), or ``None``.
        source: Description of the recording; a note of the filled samples is added.

    Returns:
        The track, time from 0 at the first kept sample.

    Raises:
        InputFileError: Fewer than two finite hand samples.
    """
    ok = np.all(np.isfinite(hand), axis=1)
    if np.count_nonzero(ok) < 2:
        raise InputFileError(path, "fewer than two finite hand samples")
    first = int(np.argmax(ok))
    last = int(ok.size - 1 - np.argmax(ok[::-1]))
    t = t[first : last + 1]
    ok = ok[first : last + 1]
    filled = int(np.count_nonzero(~ok))
    hand = _fill(t, hand[first : last + 1], ok)
    if elbow is not None:
        elbow = elbow[first : last + 1]
        e_ok = np.all(np.isfinite(elbow), axis=1)
        elbow = _fill(t, elbow, e_ok) if np.count_nonzero(e_ok) >= 2 else None
    if filled:
        source += f" [{filled} samples interpolated]"
    return HandTrajectory(t - t[0], hand, elbow, source, filled)


__all__ = ["FloatArray", "HandTrajectory", "Side", "clean_track"]
