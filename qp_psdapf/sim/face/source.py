"""What a face stream is, and its clock: the protocol, the default rate and latency.

A :class:`FaceSource` delivers :class:`~qp_psdapf.human.OpenFaceFrame` values on
the simulation clock: :meth:`FaceSource.frames` returns the frames *delivered*
in ``(t_from, t_to]``, in order, each with its *capture* time as ``.t``
(delivery = capture + latency).
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError
from ...human.openface import OpenFaceFrame

FloatArray = npt.NDArray[np.float64]

DEFAULT_RATE = 30.0
"""OpenFace frame rate [Hz]."""
DEFAULT_LATENCY = 0.033
"""Capture-to-delivery delay of a face frame [s] (one frame at 30 Hz)."""


class FaceSource(Protocol):
    """A stream of OpenFace frames on the simulation clock."""

    def frames(self, t_from: float, t_to: float) -> list[OpenFaceFrame]:
        """The frames delivered in ``(t_from, t_to]`` [s], in order; ``.t`` = capture time.

        ``t_from`` may be ``-inf`` (everything delivered up to ``t_to``).
        """
        ...


def check_interval(t_from: float, t_to: float) -> None:
    """Check the interval a :meth:`FaceSource.frames` call asks for.

    Args:
        t_from: Start, excluded [s]: finite or ``-inf``.
        t_to: End, included [s]: finite.

    Raises:
        ConfigError: Either bound is out of range.
    """
    if math.isnan(t_from) or t_from == math.inf:
        raise ConfigError(f"frames: t_from must be finite or -inf, got {t_from!r}")
    if not math.isfinite(t_to):
        raise ConfigError(f"frames: t_to must be finite, got {t_to!r}")


def loop_period(rel: FloatArray) -> float:
    """The period of a recording played in a loop: its length plus one median frame interval.

    Args:
        rel: Capture times relative to the first frame [s], shape (n,), n >= 1.

    Returns:
        The period [s] (one frame at :data:`DEFAULT_RATE` for a single frame).
    """
    step = float(np.median(np.diff(rel))) if rel.size > 1 else 1.0 / DEFAULT_RATE
    return float(rel[-1]) + step


__all__ = ["DEFAULT_LATENCY", "DEFAULT_RATE", "FaceSource", "check_interval", "loop_period"]
