"""Reader of the ICL/CMU human assembly recordings (``kind="icl_human_assembly"``).

RealSense + OpenPose, metres, camera frame: whitespace text, 18 numbers a row
(left wrist, right wrist, left elbow, right elbow, left shoulder, right shoulder,
xyz each). The frame rate is not documented: 30 Hz is assumed (``rate=``
overrides). Right wrist and elbow by default.

**Optical frame to z-up**: the camera's optical frame (x right, y down, z
forward) becomes :math:`(X, Y, Z) = (z, -x, -y)`: X away from the camera
(towards the person, who faces it), Y the camera's left, Z up. A tilted camera
leaves its tilt in the data (not corrected).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .rows import data_lines, parse_rows
from .track import FloatArray, HandTrajectory, Side, clean_track

ICL_HUMAN_ASSEMBLY = "icl_human_assembly"
"""The format's ``kind`` name."""
ICL_ASSEMBLY_RATE = 30.0
"""The assumed sample rate [Hz] (not documented by the data set)."""
ICL_ASSEMBLY_FIELDS = 18
"""Numbers in a row."""

OPTICAL_TO_Z_UP: FloatArray = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
"""Rotation from an optical camera frame (x right, y down, z forward) to z-up (X forward)."""

_ICL_COLUMNS = {"right": (3, 9), "left": (0, 6)}
_ICL_PARTS = (
    "L wrist",
    "R wrist",
    "L elbow",
    "R elbow",
    "L shoulder",
    "R shoulder",
)


def read_icl_assembly(path: Path, side: Side, rate: float) -> HandTrajectory:
    """One wrist and its elbow from an assembly recording, turned z-up.

    Args:
        path: The text file.
        side: Which arm.
        rate: Sample rate [Hz].

    Returns:
        The track.

    Raises:
        InputFileError: An unreadable or empty file, a row without 18 fields, or a
            cell that is not a number.
    """
    rows = data_lines(path)
    names = [f"{part} {axis}" for part in _ICL_PARTS for axis in "xyz"]
    wrist, elbow_col = _ICL_COLUMNS[side]
    cols = (wrist, wrist + 1, wrist + 2, elbow_col, elbow_col + 1, elbow_col + 2)
    values = parse_rows(path, rows, names, cols, sep=None)
    hand = values[:, 0:3] @ OPTICAL_TO_Z_UP.T
    elbow = values[:, 3:6] @ OPTICAL_TO_Z_UP.T
    t = np.arange(hand.shape[0]) / rate
    source = f"{ICL_HUMAN_ASSEMBLY}:{path} ({side} wrist/elbow, {rate:g} Hz assumed, z-up)"
    return clean_track(path, t, hand, elbow, source)


__all__ = [
    "ICL_ASSEMBLY_FIELDS",
    "ICL_ASSEMBLY_RATE",
    "ICL_HUMAN_ASSEMBLY",
    "OPTICAL_TO_Z_UP",
    "read_icl_assembly",
]
