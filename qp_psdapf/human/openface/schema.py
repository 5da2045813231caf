"""The columns of an OpenFace FeatureExtraction CSV, and which of them a file has.

The names and groups OpenFace 2.x (and 1.x) writes, the AU intensity scale, the
header's checks, and :class:`ColumnLayout`, which column groups a header holds
(all-or-nothing per group, see :mod:`qp_psdapf.human.openface`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ...core.exceptions import InputFileError
from ...core.text import is_number

AU_NAMES: tuple[str, ...] = (
    "AU01_r",
    "AU02_r",
    "AU04_r",
    "AU05_r",
    "AU06_r",
    "AU07_r",
    "AU09_r",
    "AU10_r",
    "AU12_r",
    "AU14_r",
    "AU15_r",
    "AU17_r",
    "AU20_r",
    "AU23_r",
    "AU25_r",
    "AU26_r",
    "AU45_r",
)
"""The 17 action-unit intensity columns OpenFace 2.x (and 1.x) writes, in file order."""

GAZE_ANGLE_COLUMNS: tuple[str, str] = ("gaze_angle_x", "gaze_angle_y")
GAZE_VECTOR_COLUMNS: tuple[str, ...] = (
    "gaze_0_x",
    "gaze_0_y",
    "gaze_0_z",
    "gaze_1_x",
    "gaze_1_y",
    "gaze_1_z",
)
HEAD_ROTATION_COLUMNS: tuple[str, str, str] = ("pose_Rx", "pose_Ry", "pose_Rz")
HEAD_TRANSLATION_COLUMNS: tuple[str, str, str] = ("pose_Tx", "pose_Ty", "pose_Tz")
REQUIRED_COLUMNS: tuple[str, str, str] = ("timestamp", "confidence", "success")

AU_INTENSITY_MAX = 5.0
"""Top of OpenFace's AU intensity scale (FACS A–E mapped onto 1–5) [-]."""


def column_label(j1: int, names: Sequence[str] | None) -> str:
    """``"5 (AU12_r)"``: a 1-based column index and, when it exists, its name.

    Args:
        j1: The 1-based column index.
        names: The header's names, or ``None`` to give the bare index.

    Returns:
        The label an :class:`~qp_psdapf.core.exceptions.InputFileError` names.
    """
    if names is not None and 1 <= j1 <= len(names):
        return f"{j1} ({names[j1 - 1]})"
    return str(j1)


def parse_header(path: Path, header: str) -> list[str]:
    """The column names of a header line, stripped and checked.

    Args:
        path: The file, for the messages.
        header: The first line, without its line end.

    Returns:
        The names, in file order.

    Raises:
        InputFileError: No header (the line starts with a number), an empty or a
            duplicate name.
    """
    names = [n.strip() for n in header.split(",")]
    if is_number(names[0]):
        raise InputFileError(
            path, f"no header line: the first line starts with a number ({names[0]!r})", line=1
        )
    seen: dict[str, int] = {}
    for j, name in enumerate(names, start=1):
        if not name:
            raise InputFileError(path, "empty column name in the header", line=1, column=j)
        if name in seen:
            raise InputFileError(
                path,
                f"duplicate column name {name!r} (also column {seen[name]})",
                line=1,
                column=f"{j} ({name})",
            )
        seen[name] = j
    return names


@dataclass(frozen=True)
class ColumnLayout:
    """Which column groups a file has.

    Attributes:
        has_au: The 17 AU intensities (:data:`AU_NAMES`).
        gaze: ``"angles"`` (:data:`GAZE_ANGLE_COLUMNS`), ``"vectors"``
            (:data:`GAZE_VECTOR_COLUMNS` only, the OpenFace 1.x header) or ``"none"``.
        has_rotation: The head rotation (:data:`HEAD_ROTATION_COLUMNS`).
        has_translation: The head translation (:data:`HEAD_TRANSLATION_COLUMNS`).
    """

    has_au: bool
    gaze: str  # "angles", "vectors" or "none"
    has_rotation: bool
    has_translation: bool

    @classmethod
    def resolve(cls, path: Path, index: dict[str, int], names: Sequence[str]) -> ColumnLayout:
        """The layout of a header, checked.

        Args:
            path: The file, for the messages.
            index: Column index of each name.
            names: The names, in file order.

        Returns:
            The groups the header holds.

        Raises:
            InputFileError: A required column is missing, a group is half there, or
                there is no AU, gaze or head-pose group at all.
        """
        for name in REQUIRED_COLUMNS:
            if name not in index:
                raise InputFileError(path, f"missing required column {name!r}", line=1)

        def present(cols: Sequence[str], what: str) -> bool:
            have = [c for c in cols if c in index]
            if have and len(have) != len(cols):
                lacking = [c for c in cols if c not in index]
                raise InputFileError(
                    path,
                    f"missing required column{'s' if len(lacking) > 1 else ''} "
                    f"{', '.join(repr(c) for c in lacking)}: the file has {what} "
                    f"columns ({', '.join(have[:3])}{', …' if len(have) > 3 else ''}) "
                    "but not all of them",
                    line=1,
                )
            return bool(have)

        has_au = present(AU_NAMES, "action-unit intensity")
        if present(GAZE_ANGLE_COLUMNS, "gaze-angle"):
            gaze = "angles"
        elif present(GAZE_VECTOR_COLUMNS, "gaze-vector"):
            gaze = "vectors"
        else:
            gaze = "none"
        has_rotation = present(HEAD_ROTATION_COLUMNS, "head-rotation")
        has_translation = present(HEAD_TRANSLATION_COLUMNS, "head-translation")
        if not (has_au or gaze != "none" or has_rotation):
            raise InputFileError(
                path,
                "no action-unit, gaze or head-pose columns: not an OpenFace "
                f"FeatureExtraction file? (columns: {', '.join(names[:6])}"
                f"{', …' if len(names) > 6 else ''})",
                line=1,
            )
        return cls(has_au, gaze, has_rotation, has_translation)
