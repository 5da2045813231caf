"""Reader of the ICL intent/trajectory Kinect V2 set (``kind="icl_intent_traj_kinect"``).

One long CSV ``split,traj_index,traj_id,action,step,x,y,z`` of 725 right-wrist
trajectories, centimetres (converted ×0.01), ~20 Hz (:math:`t = step/20`).
``index`` is the trajectory's 0-based position in file order (train 0–543, valid
544–603, test 604–724); a trajectory is a run of rows with the same ``split`` and
``traj_index``, whose ``step`` counts 0, 1, 2, …. No elbow.

**Kinect frame to z-up**: the Kinect camera frame (x to the sensor's left, y up,
z forward) becomes :math:`(X, Y, Z) = (z, x, y)`: X away from the camera (towards
the person, who faces it), Y the camera's left, Z up. A tilted camera leaves its
tilt in the data (not corrected).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...core.exceptions import InputFileError
from .rows import Row, check_field_count, column_label, header_rows, parse_rows
from .track import FloatArray, HandTrajectory, clean_track

ICL_INTENT_TRAJ_KINECT = "icl_intent_traj_kinect"
"""The format's ``kind`` name."""
KINECT_RATE = 20.0
"""The recordings' sample rate [Hz]."""
KINECT_HEADER = ("split", "traj_index", "traj_id", "action", "step", "x", "y", "z")
"""The file's header."""

KINECT_TO_Z_UP: FloatArray = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
"""Rotation from the Kinect camera frame (x left, y up, z forward) to z-up (X forward)."""


def _runs(path: Path, rows: list[Row]) -> list[tuple[int, int]]:
    """The ``[start, stop)`` row ranges of each trajectory, checking every row's field count."""
    runs: list[tuple[int, int]] = []
    key: tuple[str, str] | None = None
    for r, (line, text) in enumerate(rows):
        cells = text.split(",")
        check_field_count(path, line, cells, KINECT_HEADER, where=False)
        this = (cells[0], cells[1])
        if this != key:
            runs.append((r, r + 1))
            key = this
        else:
            runs[-1] = (runs[-1][0], r + 1)
    if not runs:
        raise InputFileError(path, "no data rows")
    return runs


def read_kinect(path: Path, index: int, rate: float) -> HandTrajectory:
    """One right-wrist trajectory of the Kinect set, in metres, turned z-up.

    Args:
        path: The CSV file.
        index: The trajectory's 0-based position in the file.
        rate: Sample rate [Hz].

    Returns:
        The track (no elbow).

    Raises:
        InputFileError: A wrong header, a row with the wrong field count, a cell
            that is not a number, a ``step`` out of sequence, or ``index`` out of
            range.
    """
    rows = header_rows(path, KINECT_HEADER)
    runs = _runs(path, rows)
    if index >= len(runs):
        raise InputFileError(
            path,
            f"index {index} out of range: the file holds {len(runs)} trajectories "
            f"(0..{len(runs) - 1})",
        )
    r0, r1 = runs[index]
    chosen = rows[r0:r1]
    values = parse_rows(path, chosen, KINECT_HEADER, (4, 5, 6, 7))
    steps = values[:, 0]
    for k, (line, _) in enumerate(chosen):
        if steps[k] != k:
            shown = "empty" if math.isnan(steps[k]) else f"{steps[k]:g}"
            raise InputFileError(
                path,
                f"step must count 0, 1, 2, … within a trajectory: expected {k}, got {shown}",
                line=line,
                column=column_label(5, KINECT_HEADER),
            )
    hand = (values[:, 1:4] * 0.01) @ KINECT_TO_Z_UP.T
    cells = chosen[0][1].split(",")
    source = (
        f"{ICL_INTENT_TRAJ_KINECT}:{path}[{index}] (split {cells[0]} #{cells[1]}, id "
        f"{cells[2]}, action {cells[3]}; cm -> m, {rate:g} Hz, z-up)"
    )
    return clean_track(path, steps / rate, hand, None, source)


__all__ = [
    "ICL_INTENT_TRAJ_KINECT",
    "KINECT_HEADER",
    "KINECT_RATE",
    "KINECT_TO_Z_UP",
    "read_kinect",
]
