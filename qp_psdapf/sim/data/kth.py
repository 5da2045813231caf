"""Reader of the KTH handovers (``kind="kth_handovers"``).

OptiTrack Motive, 120 Hz, metres, z up: one CSV per body segment, header
``x,y,z,q0,q1,q2,q3``, no time column (:math:`t = i/120`). ``path`` is the folder
or one of its files; the hand is the giver's right hand (``giver_RHand``) and the
elbow the origin of its forearm segment (``giver_RFArm``) — or, when ``path``
names a ``{giver,taker}_{L,R}Hand`` file, that hand and its forearm. Segment
origins are the proximal joints, so "hand" is the wrist. ``side="left"`` picks
the left arm.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ...core.exceptions import InputFileError
from .rows import header_rows, parse_rows
from .track import FloatArray, HandTrajectory, Side, clean_track

KTH_HANDOVERS = "kth_handovers"
"""The format's ``kind`` name."""
KTH_RATE = 120.0
"""The recordings' sample rate [Hz]."""
KTH_HEADER = ("x", "y", "z", "q0", "q1", "q2", "q3")
"""The header of every segment file."""
KTH_FILE = re.compile(r"^(giver|taker)_([A-Za-z]+)_pose_saved\.csv$")
"""The name of a segment file."""
KTH_FOLDER_MARK = "giver_RHand_pose_saved.csv"
"""The file that marks a folder as a KTH handover sample."""

_KTH_HAND = re.compile(r"^(giver|taker)_([LR])Hand_pose_saved\.csv$")


def read_kth(path: Path, side: Side, rate: float) -> HandTrajectory:
    """One hand (wrist) and its elbow from a KTH handover sample.

    Args:
        path: The folder, or one of its segment files.
        side: The giver's arm, unless ``path`` names a hand file.
        rate: Sample rate [Hz].

    Returns:
        The track; no elbow when the forearm file is absent.

    Raises:
        InputFileError: A missing hand file, a malformed segment file, or a forearm
            file with another number of samples.
    """
    folder = path if path.is_dir() else path.parent
    match = None if path.is_dir() else _KTH_HAND.match(path.name)
    if match:
        role, letter = match.group(1), match.group(2)
    else:
        role, letter = "giver", "R" if side == "right" else "L"
    hand_file = folder / f"{role}_{letter}Hand_pose_saved.csv"
    elbow_file = folder / f"{role}_{letter}FArm_pose_saved.csv"
    if not hand_file.is_file():
        raise InputFileError(hand_file, "no such file (the KTH hand segment)")
    hand = _kth_positions(hand_file)
    elbow = None
    if elbow_file.is_file():
        elbow = _kth_positions(elbow_file)
        if elbow.shape != hand.shape:
            raise InputFileError(
                elbow_file,
                f"{elbow.shape[0]} samples, but the hand file {hand_file.name} has {hand.shape[0]}",
            )
    t = np.arange(hand.shape[0]) / rate
    source = (
        f"{KTH_HANDOVERS}:{hand_file}"
        f"{f' + {elbow_file.name}' if elbow is not None else ''} ({rate:g} Hz)"
    )
    return clean_track(hand_file, t, hand, elbow, source)


def _kth_positions(path: Path) -> FloatArray:
    """The ``x, y, z`` columns of one segment file [m], shape (N, 3)."""
    rows = header_rows(path, KTH_HEADER)
    if not rows:
        raise InputFileError(path, "no data rows")
    return parse_rows(path, rows, KTH_HEADER, (0, 1, 2))


__all__ = [
    "KTH_FILE",
    "KTH_FOLDER_MARK",
    "KTH_HANDOVERS",
    "KTH_HEADER",
    "KTH_RATE",
    "read_kth",
]
