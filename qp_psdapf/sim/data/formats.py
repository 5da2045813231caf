"""The hand-data formats: telling them apart, and the one entry point that reads any.

:func:`read_hand_data` reads the recordings of ``../shared/data/hand_motion/``
(and a plain CSV) into a :class:`~qp_psdapf.sim.data.track.HandTrajectory`,
through the reader of its ``kind`` (:data:`KINDS`): ``"kth_handovers"``
(:mod:`~qp_psdapf.sim.data.kth`), ``"icl_human_assembly"``
(:mod:`~qp_psdapf.sim.data.icl_assembly`), ``"icl_intent_traj_kinect"``
(:mod:`~qp_psdapf.sim.data.kinect`), ``"dynamic_handover_zed"``
(:mod:`~qp_psdapf.sim.data.zed`) and ``"csv"``
(:mod:`~qp_psdapf.sim.data.plain_csv`); each module describes its format.
:func:`detect_kind` finds the kind from the file's name and first line.

**Bad files** raise :class:`~qp_psdapf.core.exceptions.InputFileError` naming the
file, the 1-based line and the column (``index (name)``): unreadable or non-UTF-8
text, a wrong header, a row with the wrong number of fields, a cell that is not a
number, an out-of-range ``index``, a missing companion file or npz key.
"""

from __future__ import annotations

import math
from pathlib import Path

from ...core.exceptions import ConfigError, InputFileError
from ...core.text import is_number
from .icl_assembly import (
    ICL_ASSEMBLY_FIELDS,
    ICL_ASSEMBLY_RATE,
    ICL_HUMAN_ASSEMBLY,
    read_icl_assembly,
)
from .kinect import ICL_INTENT_TRAJ_KINECT, KINECT_HEADER, KINECT_RATE, read_kinect
from .kth import KTH_FILE, KTH_FOLDER_MARK, KTH_HANDOVERS, KTH_HEADER, KTH_RATE, read_kth
from .plain_csv import PLAIN_CSV, read_plain_csv
from .track import HandTrajectory, Side
from .zed import DYNAMIC_HANDOVER_ZED, ZED_RATE, read_zed

KINDS: tuple[str, ...] = (
    KTH_HANDOVERS,
    ICL_HUMAN_ASSEMBLY,
    ICL_INTENT_TRAJ_KINECT,
    DYNAMIC_HANDOVER_ZED,
    PLAIN_CSV,
)
"""The ``kind`` names :func:`read_hand_data` accepts."""

RATES: dict[str, float] = {
    KTH_HANDOVERS: KTH_RATE,
    ICL_HUMAN_ASSEMBLY: ICL_ASSEMBLY_RATE,
    ICL_INTENT_TRAJ_KINECT: KINECT_RATE,
    DYNAMIC_HANDOVER_ZED: ZED_RATE,
}
"""Sample rate of each format without a time column [Hz] (ICL assembly: assumed)."""


def read_hand_data(
    path: str | Path,
    *,
    kind: str | None = None,
    index: int = 0,
    side: Side = "right",
    rate: float | None = None,
) -> HandTrajectory:
    """Read one hand trajectory from a recording (formats: each reader's module).

    Args:
        path: The file (or, for ``kth_handovers``, the folder).
        kind: One of :data:`KINDS`; ``None`` detects it (:func:`detect_kind`).
        index: Which trajectory, for files holding several (Kinect CSV, ZED npz).
        side: ``"right"`` or ``"left"`` arm, for formats with both.
        rate: Sample rate [Hz] overriding the format's (formats without a time
            column only).

    Returns:
        The trajectory, z-up recording frame, time from 0.

    Raises:
        InputFileError: On a malformed or unreadable file, or ``index`` out of range.
        ConfigError: On bad arguments (unknown ``kind``, ``side`` or ``rate``).
    """
    path = Path(path)
    if side not in ("right", "left"):
        raise ConfigError(f"read_hand_data: side must be 'right' or 'left', got {side!r}")
    if rate is not None and not (math.isfinite(rate) and rate > 0.0):
        raise ConfigError(f"read_hand_data: rate must be > 0 Hz, got {rate!r}")
    if isinstance(index, bool) or not isinstance(index, int) or index < 0:
        raise ConfigError(f"read_hand_data: index must be a non-negative integer, got {index!r}")
    kind = detect_kind(path) if kind is None else kind
    if kind not in KINDS:
        raise ConfigError(f"read_hand_data: unknown kind {kind!r}; known: {', '.join(KINDS)}")
    if not path.exists():
        raise InputFileError(path, "no such file")
    hz = rate if rate is not None else RATES.get(kind, 0.0)
    if kind == KTH_HANDOVERS:
        return read_kth(path, side, hz)
    if kind == ICL_HUMAN_ASSEMBLY:
        return read_icl_assembly(path, side, hz)
    if kind == ICL_INTENT_TRAJ_KINECT:
        if side != "right":
            raise ConfigError("read_hand_data: the Kinect set holds right wrists only")
        return read_kinect(path, index, hz)
    if kind == DYNAMIC_HANDOVER_ZED:
        return read_zed(path, index, side, hz)
    return read_plain_csv(path)


def _first_line(path: Path) -> str:
    """The file's first line, stripped (bad UTF-8 replaced; ``""`` for a blank start)."""
    try:
        with path.open("rb") as f:
            head = f.read(4096)
    except OSError as error:
        raise InputFileError(path, f"cannot read: {error.strerror or error}") from None
    text = head.decode("utf-8-sig", errors="replace")
    return text.splitlines()[0].strip() if text.strip() else ""


def _is_number(text: str) -> bool:
    """A number or an empty cell (an empty position field is still a position row)."""
    return not text.strip() or is_number(text)


def detect_kind(path: str | Path) -> str:
    """The format of a hand-data file, from its name and first line.

    Rules, in order: a folder holding ``giver_RHand_pose_saved.csv``, or a
    ``*_pose_saved.csv`` file → ``kth_handovers``; ``.npz`` →
    ``dynamic_handover_zed``; a first line ``split,traj_index,…`` →
    ``icl_intent_traj_kinect``; ``x,y,z,q0,…`` → ``kth_handovers``; a header with
    ``t`` and ``hand_x`` → ``csv``; 18 whitespace-separated numbers →
    ``icl_human_assembly``.

    Raises:
        InputFileError: When the file is missing or matches no format.
    """
    path = Path(path)
    if path.is_dir():
        if (path / KTH_FOLDER_MARK).is_file():
            return KTH_HANDOVERS
        raise InputFileError(
            path, f"a folder that is not a KTH handover sample (no {KTH_FOLDER_MARK})"
        )
    if not path.exists():
        raise InputFileError(path, "no such file")
    if KTH_FILE.match(path.name):
        return KTH_HANDOVERS
    if path.suffix.lower() == ".npz":
        return DYNAMIC_HANDOVER_ZED
    first = _first_line(path)
    cells = tuple(c.strip() for c in first.split(","))
    if cells == KINECT_HEADER:
        return ICL_INTENT_TRAJ_KINECT
    if cells == KTH_HEADER:
        return KTH_HANDOVERS
    if "t" in cells and "hand_x" in cells:
        return PLAIN_CSV
    fields = first.split()
    if len(fields) == ICL_ASSEMBLY_FIELDS and all(_is_number(f) for f in fields):
        return ICL_HUMAN_ASSEMBLY
    shown = first if len(first) <= 60 else first[:57] + "..."
    raise InputFileError(
        path,
        f"unknown hand-data format (first line {shown!r}); pass kind= one of {', '.join(KINDS)}",
        line=1,
    )


__all__ = ["KINDS", "RATES", "detect_kind", "read_hand_data"]
