r"""Real hand trajectories: readers, the transform into the table scene, and a replayed person.

:func:`read_hand_data` reads the recordings of ``../shared/data/hand_motion/``
(and a plain CSV) into a :class:`HandTrajectory`: times from 0 [s], the hand
(wrist) and, when recorded, the elbow [m], in the recording's frame turned
**z-up** (see each format below). :func:`to_table_frame` moves it over the table
of ``models/table.xml`` with a :class:`TableTransform`; :class:`ReplayedPerson`
plays it as a :class:`~qp_psdapf.sim.person.Person`.

Formats (``kind``)
------------------
``"kth_handovers"``
    KTH handovers (OptiTrack Motive, 120 Hz, metres, z up): one CSV per body
    segment, header ``x,y,z,q0,q1,q2,q3``, no time column (:math:`t = i/120`).
    ``path`` is the folder or one of its files; the hand is the giver's right
    hand (``giver_RHand``) and the elbow the origin of its forearm segment
    (``giver_RFArm``) — or, when ``path`` names a ``{giver,taker}_{L,R}Hand``
    file, that hand and its forearm. Segment origins are the proximal joints, so
    "hand" is the wrist. ``side="left"`` picks the left arm.
``"icl_human_assembly"``
    ICL/CMU human assembly (RealSense + OpenPose, metres, camera frame):
    whitespace text, 18 numbers a row (left wrist, right wrist, left elbow, right
    elbow, left shoulder, right shoulder, xyz each). The frame rate is not
    documented: 30 Hz is assumed (``rate=`` overrides). Right wrist and elbow by
    default.
``"icl_intent_traj_kinect"``
    ICL intent/trajectory Kinect V2 set: long CSV
    ``split,traj_index,traj_id,action,step,x,y,z`` of 725 right-wrist
    trajectories, centimetres (converted ×0.01), ~20 Hz (:math:`t = step/20`).
    ``index`` is the trajectory's 0-based position in file order (train 0–543,
    valid 544–603, test 604–724). No elbow.
``"dynamic_handover_zed"``
    Dynamic handovers (ZED2i BODY_34 keypoints, 30 Hz, metres, z up): the
    ``.npz`` with ``names`` and ``<name>__pose_giver`` (T, 34, 3); ``index``
    selects the motion in ``names`` order. The giver's offering arm: wrist 14,
    elbow 13 (the ZED SDK's RIGHT arm; ``side="left"``: 7 and 6).
``"csv"``
    Plain CSV with a header ``t,hand_x,hand_y,hand_z`` and optionally
    ``elbow_x,elbow_y,elbow_z``: seconds and metres, z up, ``t`` strictly
    increasing.

**Camera frames to z-up**: an optical frame (x right, y down, z forward:
RealSense) becomes :math:`(X, Y, Z) = (z, -x, -y)`; a Kinect camera frame (x
to the sensor's left, y up, z forward) becomes :math:`(z, x, y)`: X away from
the camera (towards the person, who faces it), Y the camera's left, Z up. A
tilted camera leaves its tilt in the data (not corrected).

**Bad files** raise :class:`~qp_psdapf.core.exceptions.InputFileError` naming the file,
the 1-based line and the column (``index (name)``): unreadable or non-UTF-8
text, a wrong header, a row with the wrong number of fields, a cell that is not
a number, an out-of-range ``index``, a missing companion file or npz key.

**Missing samples**: a sample whose hand has a NaN, infinite or empty
coordinate is missing. Missing samples at the start and end are trimmed (time
restarts at 0 at the first kept sample); interior ones are filled by linear
interpolation in time (:attr:`HandTrajectory.filled` counts them). An elbow with
fewer than two finite samples is dropped (``None``); otherwise its gaps are
interpolated and its ends held. Fewer than two finite hand samples is an error.
"""

from __future__ import annotations

import bisect
import math
import re
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError, InputFileError
from ..core.rotations import head_turn, x_axis_turn
from ..core.text import is_number, parse_cell, read_text
from ..core.vectors import vec3
from ..human.state import Expression
from .face import FaceTruth
from .person import (
    DEFAULT_ELBOW_OFFSET,
    DEFAULT_HEAD,
    FACING_QUAT,
    Person,
    PersonSample,
    Vec3Like,
)

FloatArray = npt.NDArray[np.float64]

KTH_HANDOVERS = "kth_handovers"
ICL_HUMAN_ASSEMBLY = "icl_human_assembly"
ICL_INTENT_TRAJ_KINECT = "icl_intent_traj_kinect"
DYNAMIC_HANDOVER_ZED = "dynamic_handover_zed"
PLAIN_CSV = "csv"
KINDS: tuple[str, ...] = (
    KTH_HANDOVERS,
    ICL_HUMAN_ASSEMBLY,
    ICL_INTENT_TRAJ_KINECT,
    DYNAMIC_HANDOVER_ZED,
    PLAIN_CSV,
)
"""The ``kind`` names :func:`read_hand_data` accepts."""

RATES: dict[str, float] = {
    KTH_HANDOVERS: 120.0,
    ICL_HUMAN_ASSEMBLY: 30.0,
    ICL_INTENT_TRAJ_KINECT: 20.0,
    DYNAMIC_HANDOVER_ZED: 30.0,
}
"""Sample rate of each format without a time column [Hz] (ICL assembly: assumed)."""

OPTICAL_TO_Z_UP: FloatArray = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
"""Rotation from an optical camera frame (x right, y down, z forward) to z-up (X forward)."""
KINECT_TO_Z_UP: FloatArray = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
"""Rotation from the Kinect camera frame (x left, y up, z forward) to z-up (X forward)."""

TABLE_POINT: tuple[float, float, float] = (1.00, 0.10, 0.95)
"""Where :meth:`TableTransform.fit` centres the hand's bounding box [m]: over the
table's far half, in front of the person's right side (y = 0.10 like the
scene's default hand), at mid reach height."""
MIN_HAND_HEIGHT = 0.80
"""Lowest hand centre :meth:`TableTransform.fit` allows [m]: table top 0.72 + hand
radius 0.045 + 0.035 clearance."""

_KTH_HEADER = ("x", "y", "z", "q0", "q1", "q2", "q3")
_KINECT_HEADER = ("split", "traj_index", "traj_id", "action", "step", "x", "y", "z")
_KTH_FILE = re.compile(r"^(giver|taker)_([A-Za-z]+)_pose_saved\.csv$")
_KTH_HAND = re.compile(r"^(giver|taker)_([LR])Hand_pose_saved\.csv$")
_ZED_ARMS = {"right": (14, 13), "left": (7, 6)}
_ICL_COLUMNS = {"right": (3, 9), "left": (0, 6)}

Side = Literal["right", "left"]


# --------------------------------------------------------------------------------------------
# The trajectory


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


# --------------------------------------------------------------------------------------------
# Reading


def read_hand_data(
    path: str | Path,
    *,
    kind: str | None = None,
    index: int = 0,
    side: Side = "right",
    rate: float | None = None,
) -> HandTrajectory:
    """Read one hand trajectory from a recording (formats in the module docstring).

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
        return _read_kth(path, side, hz)
    if kind == ICL_HUMAN_ASSEMBLY:
        return _read_icl_assembly(path, side, hz)
    if kind == ICL_INTENT_TRAJ_KINECT:
        if side != "right":
            raise ConfigError("read_hand_data: the Kinect set holds right wrists only")
        return _read_kinect(path, index, hz)
    if kind == DYNAMIC_HANDOVER_ZED:
        return _read_zed(path, index, side, hz)
    return _read_plain_csv(path)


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
        if (path / "giver_RHand_pose_saved.csv").is_file():
            return KTH_HANDOVERS
        raise InputFileError(
            path, "a folder that is not a KTH handover sample (no giver_RHand_pose_saved.csv)"
        )
    if not path.exists():
        raise InputFileError(path, "no such file")
    if _KTH_FILE.match(path.name):
        return KTH_HANDOVERS
    if path.suffix.lower() == ".npz":
        return DYNAMIC_HANDOVER_ZED
    first = _first_line(path)
    cells = tuple(c.strip() for c in first.split(","))
    if cells == _KINECT_HEADER:
        return ICL_INTENT_TRAJ_KINECT
    if cells == _KTH_HEADER:
        return KTH_HANDOVERS
    if "t" in cells and "hand_x" in cells:
        return PLAIN_CSV
    fields = first.split()
    if len(fields) == 18 and all(_is_number(f) for f in fields):
        return ICL_HUMAN_ASSEMBLY
    shown = first if len(first) <= 60 else first[:57] + "..."
    raise InputFileError(
        path,
        f"unknown hand-data format (first line {shown!r}); pass kind= one of {', '.join(KINDS)}",
        line=1,
    )


def _read_text(path: Path) -> str:
    return read_text(path, "a hand-data file")


def _first_line(path: Path) -> str:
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


def _parse_float(cell: str) -> float:
    """A cell as a float; ``nan`` for empty and non-finite cells (a lost joint)."""
    value = parse_cell(cell)
    return value if math.isfinite(value) else math.nan


def _label(j: int, names: Sequence[str] | None) -> str:
    """``"3 (z)"``: 1-based column index and, when known, its name."""
    if names is not None and 1 <= j <= len(names):
        return f"{j} ({names[j - 1]})"
    return str(j)


def _not_a_number(path: Path, cell: str, line: int, j: int, names: Sequence[str] | None) -> None:
    shown = cell.strip()
    if len(shown) > 24:
        shown = shown[:21] + "..."
    raise InputFileError(path, f"not a number: {shown!r}", line=line, column=_label(j, names))


def _split_lines(text: str) -> list[tuple[int, str]]:
    """Non-empty lines with their 1-based numbers."""
    return [(i, s) for i, s in enumerate(text.splitlines(), start=1) if s.strip()]


def _csv_rows(
    path: Path,
    rows: list[tuple[int, str]],
    names: Sequence[str],
    columns: Sequence[int],
    *,
    sep: str | None = ",",
) -> FloatArray:
    """Parse rows of a numeric table; checks every row's field count, parses ``columns``.

    Args:
        path: For error messages.
        rows: ``(line, text)`` pairs.
        names: Column names (or placeholders), fixing the field count.
        columns: 0-based columns to parse.
        sep: Field separator (``None``: whitespace).

    Returns:
        Shape (len(rows), len(columns)), NaN for empty or non-finite cells.
    """
    n = len(names)
    out = np.empty((len(rows), len(columns)))
    for r, (line, text) in enumerate(rows):
        cells = text.split(sep)
        if len(cells) != n:
            what = "missing" if len(cells) < n else "extra"
            j = min(len(cells), n) + 1
            raise InputFileError(
                path,
                f"expected {n} fields, got {len(cells)} ({what} from column {j})",
                line=line,
                column=_label(j, names) if len(cells) < n else str(j),
            )
        for c, j in enumerate(columns):
            try:
                out[r, c] = _parse_float(cells[j])
            except ValueError:
                _not_a_number(path, cells[j], line, j + 1, names)
    return out


def _header(path: Path, text: str, expected: Sequence[str]) -> list[tuple[int, str]]:
    rows = _split_lines(text)
    if not rows:
        raise InputFileError(path, "empty file")
    line, first = rows[0]
    cells = tuple(c.strip() for c in first.split(","))
    if cells != tuple(expected):
        raise InputFileError(
            path,
            f"header must be {','.join(expected)!r}, got {first.strip()[:60]!r}",
            line=line,
        )
    return rows[1:]


def _read_kth(path: Path, side: Side, rate: float) -> HandTrajectory:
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
    return _clean(hand_file, t, hand, elbow, source)


def _kth_positions(path: Path) -> FloatArray:
    rows = _header(path, _read_text(path), _KTH_HEADER)
    if not rows:
        raise InputFileError(path, "no data rows")
    return _csv_rows(path, rows, _KTH_HEADER, (0, 1, 2))


def _read_icl_assembly(path: Path, side: Side, rate: float) -> HandTrajectory:
    rows = _split_lines(_read_text(path))
    if not rows:
        raise InputFileError(path, "empty file")
    names = [f"{part} {axis}" for part in _ICL_PARTS for axis in "xyz"]
    wrist, elbow_col = _ICL_COLUMNS[side]
    cols = (wrist, wrist + 1, wrist + 2, elbow_col, elbow_col + 1, elbow_col + 2)
    values = _csv_rows(path, rows, names, cols, sep=None)
    hand = values[:, 0:3] @ OPTICAL_TO_Z_UP.T
    elbow = values[:, 3:6] @ OPTICAL_TO_Z_UP.T
    t = np.arange(hand.shape[0]) / rate
    source = f"{ICL_HUMAN_ASSEMBLY}:{path} ({side} wrist/elbow, {rate:g} Hz assumed, z-up)"
    return _clean(path, t, hand, elbow, source)


_ICL_PARTS = (
    "L wrist",
    "R wrist",
    "L elbow",
    "R elbow",
    "L shoulder",
    "R shoulder",
)


def _read_kinect(path: Path, index: int, rate: float) -> HandTrajectory:
    rows = _header(path, _read_text(path), _KINECT_HEADER)
    n = len(_KINECT_HEADER)
    runs: list[tuple[int, int]] = []  # [start, stop) row ranges of each trajectory
    key: tuple[str, str] | None = None
    for r, (line, text) in enumerate(rows):
        cells = text.split(",")
        if len(cells) != n:
            j = min(len(cells), n) + 1
            raise InputFileError(
                path,
                f"expected {n} fields, got {len(cells)}",
                line=line,
                column=_label(j, _KINECT_HEADER) if len(cells) < n else str(j),
            )
        this = (cells[0], cells[1])
        if this != key:
            runs.append((r, r + 1))
            key = this
        else:
            runs[-1] = (runs[-1][0], r + 1)
    if not runs:
        raise InputFileError(path, "no data rows")
    if index >= len(runs):
        raise InputFileError(
            path,
            f"index {index} out of range: the file holds {len(runs)} trajectories "
            f"(0..{len(runs) - 1})",
        )
    r0, r1 = runs[index]
    chosen = rows[r0:r1]
    values = _csv_rows(path, chosen, _KINECT_HEADER, (4, 5, 6, 7))
    steps = values[:, 0]
    for k, (line, _) in enumerate(chosen):
        if steps[k] != k:
            shown = "empty" if math.isnan(steps[k]) else f"{steps[k]:g}"
            raise InputFileError(
                path,
                f"step must count 0, 1, 2, … within a trajectory: expected {k}, got {shown}",
                line=line,
                column=_label(5, _KINECT_HEADER),
            )
    hand = (values[:, 1:4] * 0.01) @ KINECT_TO_Z_UP.T
    cells = chosen[0][1].split(",")
    source = (
        f"{ICL_INTENT_TRAJ_KINECT}:{path}[{index}] (split {cells[0]} #{cells[1]}, id "
        f"{cells[2]}, action {cells[3]}; cm -> m, {rate:g} Hz, z-up)"
    )
    return _clean(path, steps / rate, hand, None, source)


def _read_zed(path: Path, index: int, side: Side, rate: float) -> HandTrajectory:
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
    wrist, elbow = _ZED_ARMS[side]
    t = np.arange(pose.shape[0]) / rate
    source = (
        f"{DYNAMIC_HANDOVER_ZED}:{path}[{index}] ({names[index]}, giver keypoints "
        f"{wrist}/{elbow}, {rate:g} Hz)"
    )
    return _clean(path, t, pose[:, wrist], pose[:, elbow], source)


def _read_plain_csv(path: Path) -> HandTrajectory:
    rows = _split_lines(_read_text(path))
    if not rows:
        raise InputFileError(path, "empty file")
    line, first = rows[0]
    names = [c.strip() for c in first.split(",")]
    for need in ("t", "hand_x", "hand_y", "hand_z"):
        if need not in names:
            raise InputFileError(path, f"missing column {need!r} in the header", line=line)
    elbow_names = ("elbow_x", "elbow_y", "elbow_z")
    has_elbow = [c in names for c in elbow_names]
    if any(has_elbow) and not all(has_elbow):
        raise InputFileError(path, "elbow columns must be all of elbow_x/y/z or none", line=line)
    wanted = ["t", "hand_x", "hand_y", "hand_z"] + (list(elbow_names) if all(has_elbow) else [])
    cols = [names.index(c) for c in wanted]
    data = rows[1:]
    if len(data) < 2:
        raise InputFileError(path, "fewer than two data rows")
    values = _csv_rows(path, data, names, cols)
    t = values[:, 0]
    j_t = cols[0] + 1
    for k, (ln, _) in enumerate(data):
        if math.isnan(t[k]):
            raise InputFileError(
                path, "t must be a finite number", line=ln, column=_label(j_t, names)
            )
        if k and not t[k] > t[k - 1]:
            raise InputFileError(
                path,
                f"t must increase: {t[k]:g} s after {t[k - 1]:g} s",
                line=ln,
                column=_label(j_t, names),
            )
    elbow = values[:, 4:7] if all(has_elbow) else None
    return _clean(path, t, values[:, 1:4], elbow, f"{PLAIN_CSV}:{path}")


def _fill(t: FloatArray, values: FloatArray, ok: npt.NDArray[np.bool_]) -> FloatArray:
    out = values.copy()
    if not np.all(ok):
        for c in range(values.shape[1]):
            out[~ok, c] = np.interp(t[~ok], t[ok], values[ok, c])
    return out


def _clean(
    path: Path, t: FloatArray, hand: FloatArray, elbow: FloatArray | None, source: str
) -> HandTrajectory:
    """Trim missing hand samples at the ends, interpolate interior ones, time from 0."""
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


# --------------------------------------------------------------------------------------------
# Into the table scene


def _rz(yaw: float) -> FloatArray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class TableTransform:
    r"""A rigid motion into the table scene, plus a uniform time scale.

    .. math::

        p' = R_z(\psi)\,p + d, \qquad t' = t_0 + (t - t_0)\,k

    (:math:`t_0` the first sample's time).

    Attributes:
        yaw: Rotation about world z, :math:`\psi` [rad].
        translation: :math:`d` [m], applied after the rotation.
        time_scale: :math:`k` [-] (> 0); 2 plays the motion twice as slowly.
    """

    yaw: float = 0.0
    translation: Vec3Like = (0.0, 0.0, 0.0)
    time_scale: float = 1.0

    def __post_init__(self) -> None:
        if not math.isfinite(self.yaw):
            raise ConfigError(f"TableTransform: yaw must be finite, got {self.yaw!r}")
        if not (math.isfinite(self.time_scale) and self.time_scale > 0.0):
            raise ConfigError(f"TableTransform: time_scale must be > 0, got {self.time_scale!r}")
        object.__setattr__(
            self, "translation", vec3("TableTransform: translation", self.translation)
        )

    @property
    def rotation(self) -> FloatArray:
        r""":math:`R_z(\psi)`, shape (3, 3)."""
        return _rz(self.yaw)

    def apply(self, points: npt.ArrayLike) -> FloatArray:
        """Transform points, shape (..., 3) [m]."""
        p = np.asarray(points, dtype=float)
        return np.asarray(p @ self.rotation.T + np.asarray(self.translation))

    @classmethod
    def fit(
        cls,
        trajectory: HandTrajectory,
        *,
        point: Vec3Like = TABLE_POINT,
        min_height: float = MIN_HAND_HEIGHT,
        time_scale: float = 1.0,
    ) -> TableTransform:
        r"""The default transform of a recording into the table scene.

        1. **Yaw**: the hand's principal horizontal axis (the eigenvector of the
           largest eigenvalue of its xy covariance) is turned onto world y, so the
           main motion runs across the person's front. Of the two yaws that do
           this (:math:`\psi` and :math:`\psi + \pi`): with an elbow, the one that
           puts the mean forearm (elbow − hand) along +x, pointing back to the
           person at x = 1.48; without one, the smaller rotation. (No horizontal
           motion at all: the axis is taken as x.)
        2. **Translation**: the centre of the rotated hand's bounding box goes to
           ``point`` (:data:`TABLE_POINT`, (1.00, 0.10, 0.95) m); then, if the
           lowest hand sample is below ``min_height`` (:data:`MIN_HAND_HEIGHT`,
           0.80 m), everything is raised until it is not.

        No scaling: a recording wider than the table's reach area stays that wide.

        Args:
            trajectory: The recording (z-up, as the readers give it).
            point: Target of the bounding-box centre [m].
            min_height: Lowest allowed hand centre [m].
            time_scale: The transform's :attr:`time_scale`.

        Returns:
            The transform.
        """
        target = np.asarray(vec3("TableTransform.fit: point", point))
        hand = trajectory.hand
        xy = hand[:, :2] - hand[:, :2].mean(axis=0)
        cov = xy.T @ xy / max(1, xy.shape[0])
        w, v = np.linalg.eigh(cov)
        axis = v[:, int(np.argmax(w))] if float(w.max()) > 1e-12 else np.array([1.0, 0.0])
        psi = _wrap(math.pi / 2.0 - math.atan2(float(axis[1]), float(axis[0])))
        options = [psi, _wrap(psi + math.pi)]
        choice = min(options, key=abs)
        if trajectory.elbow is not None:
            d = (trajectory.elbow - hand).mean(axis=0)
            if math.hypot(float(d[0]), float(d[1])) > 1e-6:
                choice = max(options, key=lambda a: float((_rz(a) @ d)[0]))
        rotated = hand @ _rz(choice).T
        lo, hi = rotated.min(axis=0), rotated.max(axis=0)
        shift = target - 0.5 * (lo + hi)
        lowest = float(lo[2] + shift[2])
        if lowest < min_height:
            shift[2] += min_height - lowest
        return cls(choice, (float(shift[0]), float(shift[1]), float(shift[2])), time_scale)


def to_table_frame(
    trajectory: HandTrajectory, transform: TableTransform | None = None
) -> HandTrajectory:
    """A recording moved into the table scene.

    Args:
        trajectory: The recording, as a reader returns it.
        transform: The transform; default :meth:`TableTransform.fit` of the
            trajectory (see there for the rule).

    Returns:
        The moved trajectory (same samples; times scaled about the first one).
    """
    tf = transform if transform is not None else TableTransform.fit(trajectory)
    t = trajectory.t
    t_new = t[0] + (t - t[0]) * tf.time_scale
    elbow = None if trajectory.elbow is None else tf.apply(trajectory.elbow)
    tx, ty, tz = tf.translation
    source = (
        f"{trajectory.source} -> table frame (yaw {math.degrees(tf.yaw):.1f} deg, "
        f"shift ({tx:.3f}, {ty:.3f}, {tz:.3f}) m, time x{tf.time_scale:g})"
    )
    return HandTrajectory(t_new, tf.apply(trajectory.hand), elbow, source, trajectory.filled)


# --------------------------------------------------------------------------------------------
# Replay


class ReplayedPerson(Person):
    r"""A recorded hand, played on the simulation clock, as a :class:`Person`.

    The hand (and elbow, when recorded) is linearly interpolated in time; before
    the first sample the first is held, after the last the last (velocity 0
    outside). Without a recorded elbow it is ``hand + elbow_offset``. The head
    sits at ``head``; without a face truth it faces the robot, the expression is
    neutral and the person attentive. With ``truth`` (:func:`face_truth` of a
    replayed face) expression, attention, turning angle and the raw gaze and head
    angles come from it, and the head turns by the recorded head rotation
    (:math:`h = -\text{pose\_Ry}`, :math:`v = -\text{pose\_Rx}`).

    Args:
        trajectory: The hand path, already in the table frame
            (:func:`to_table_frame`).
        truth: The replayed face's truth, or ``None``.
        offset: Sim time at which the trajectory's first sample plays [s].
        elbow_offset: Elbow minus hand when the data has no elbow [m].
        head: Head centre [m].
        duration: Length of the behaviour [s] (default: ``offset`` + the
            trajectory's duration).
    """

    def __init__(
        self,
        trajectory: HandTrajectory,
        *,
        truth: FaceTruth | None = None,
        offset: float = 0.0,
        elbow_offset: Vec3Like = DEFAULT_ELBOW_OFFSET,
        head: Vec3Like = DEFAULT_HEAD,
        duration: float | None = None,
    ) -> None:
        if not math.isfinite(offset):
            raise ConfigError(f"ReplayedPerson: offset must be finite, got {offset!r}")
        self.trajectory = trajectory
        self.truth = truth
        self.offset = float(offset)
        self.elbow_offset = vec3("ReplayedPerson: elbow_offset", elbow_offset)
        self.head = vec3("ReplayedPerson: head", head)
        self.duration: float = (
            float(duration) if duration is not None else self.offset + trajectory.duration
        )
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ConfigError(f"ReplayedPerson: duration must be > 0 s, got {self.duration!r}")
        self._t = trajectory.t.tolist()
        self._t0 = self._t[0]
        self._p = [tuple(row) for row in trajectory.hand.tolist()]
        self._e = (
            None if trajectory.elbow is None else [tuple(r) for r in trajectory.elbow.tolist()]
        )
        self._head = np.array(self.head)
        self._head.flags.writeable = False
        self._facing = np.array(FACING_QUAT)
        self._facing.flags.writeable = False

    def _interp(
        self, points: list[tuple[float, ...]], tt: float
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        ts = self._t
        k = bisect.bisect_right(ts, tt) - 1
        if k < 0:
            x, y, z = points[0]
            return (x, y, z), (0.0, 0.0, 0.0)
        if k >= len(ts) - 1:
            x, y, z = points[-1]
            return (x, y, z), (0.0, 0.0, 0.0)
        inv = 1.0 / (ts[k + 1] - ts[k])
        f = (tt - ts[k]) * inv
        ax, ay, az = points[k]
        bx, by, bz = points[k + 1]
        dx, dy, dz = bx - ax, by - ay, bz - az
        return (ax + f * dx, ay + f * dy, az + f * dz), (dx * inv, dy * inv, dz * inv)

    def sample(self, t: float) -> PersonSample:
        """The state at sim time ``t`` [s]."""
        tt = t - self.offset + self._t0
        (x, y, z), v = self._interp(self._p, tt)
        if self._e is not None:
            (ex, ey, ez), _ = self._interp(self._e, tt)
        else:
            ox, oy, oz = self.elbow_offset
            ex, ey, ez = x + ox, y + oy, z + oz
        hand_quat = np.array(x_axis_turn(ex - x, ey - y, ez - z))
        if self.truth is None:
            head_quat = self._facing
            expression_ = Expression.NEUTRAL
            attentive = True
            turn = 0.0
            gaze = np.zeros(2)
            rot = np.zeros(3)
        else:
            s = self.truth.at(t)
            head_quat = np.array(head_turn(-s.head_rotation[1], -s.head_rotation[0]))
            expression_ = s.expression
            attentive = s.attentive
            turn = s.turn_angle
            gaze = np.array(s.gaze_angle)
            rot = np.array(s.head_rotation)
        return PersonSample(
            t,
            np.array((x, y, z)),
            np.array((ex, ey, ez)),
            self._head,
            head_quat,
            expression_,
            attentive,
            turn,
            gaze,
            rot,
            np.array(v),
            hand_quat,
        )
