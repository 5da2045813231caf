"""Reader of the dynamic handovers (``kind="dynamic_handover_zed"``).

ZED2i BODY_34 keypoints, 30 Hz, metres, z up: the ``.npz`` with ``names`` and
``<name>__pose_giver`` (T, 34, 3); ``index`` selects the motion in ``names``
order. The giver's offering arm: wrist 14, elbow 13 (the ZED SDK's RIGHT arm;
``side="left"``: 7 and 6).
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from ...core.exceptions import InputFileError
from .track import FloatArray, HandTrajectory, Side, clean_track

DYNAMIC_HANDOVER_ZED = "dynamic_handover_zed"
"""The format's ``kind`` name."""
ZED_RATE = 30.0
"""The recordings' sample rate [Hz]."""

_ZED_ARMS = {"right": (14, 13), "left": (7, 6)}


def _giver_pose(path: Path, index: int) -> tuple[str, FloatArray]:
    """The name of motion ``index`` and its giver keypoints [m], shape (T, 34, 3)."""
    try:
        archive = np.load(path, allow_pickle=False)
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as error:
        raise InputFileError(path, f"not a readable .npz archive ({error})") from None
    with archive:
        if "names" not in archive.files:
            raise InputFileError(path, "no 'names' array: not the dynamic-handover npz")
        try:
            names = [str(n) for n in archive["names"].reshape(-1)]
        except ValueError as error:
            raise InputFileError(path, f"cannot read 'names' ({error})") from None
        if index >= len(names):
            raise InputFileError(
                path,
                f"index {index} out of range: the file holds {len(names)} motions "
                f"(0..{len(names) - 1})",
            )
        key = f"{names[index]}__pose_giver"
        if key not in archive.files:
            raise InputFileError(path, f"no array {key!r}")
        try:
            pose = np.asarray(archive[key], dtype=float)
        except ValueError as error:
            raise InputFileError(path, f"cannot read {key!r} ({error})") from None
    if pose.ndim != 3 or pose.shape[1] != 34 or pose.shape[2] != 3:
        raise InputFileError(path, f"{key!r} must have shape (T, 34, 3), got {pose.shape}")
    return names[index], pose


def read_zed(path: Path, index: int, side: Side, rate: float) -> HandTrajectory:
    """The giver's wrist and elbow in one motion of the dynamic-handover npz.

    Args:
        path: The ``.npz`` file.
        index: The motion's position in ``names``.
        side: Which arm (``"right"``: the ZED SDK's right, keypoints 14 and 13).
        rate: Sample rate [Hz].

    Returns:
        The track.

    Raises:
        InputFileError: Not a readable npz, a missing key, ``index`` out of range,
            or a pose array of the wrong shape.
    """
    name, pose = _giver_pose(path, index)
    wrist, elbow = _ZED_ARMS[side]
    t = np.arange(pose.shape[0]) / rate
    source = (
        f"{DYNAMIC_HANDOVER_ZED}:{path}[{index}] ({name}, giver keypoints "
        f"{wrist}/{elbow}, {rate:g} Hz)"
    )
    return clean_track(path, t, pose[:, wrist], pose[:, elbow], source)


__all__ = ["DYNAMIC_HANDOVER_ZED", "ZED_RATE", "read_zed"]
