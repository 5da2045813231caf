"""Whether a frame's face is usable: the per-frame checks, vectorised over frames.

A frame is *invalid* (kept, with a reason, as a live stream would deliver it) when
OpenFace did not track the face, a measurement is NaN, infinite or empty, the
confidence is low, or a measurement lies outside its physical range. Shared by the
file reader and :meth:`~qp_psdapf.human.openface.OpenFaceFrame.from_values`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from .schema import AU_INTENSITY_MAX

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

DEFAULT_MIN_CONFIDENCE = 0.5
"""Default confidence below which a frame counts as face lost [-].

On every real file in the shared data set OpenFace's confidence is bimodal:
frames it failed on read 0–0.22, tracked frames 0.77–0.98; 0.5 sits in the gap.
"""

#: Per group, the physical range of its values: ``(low, high, as text)``.
PHYSICAL_RANGES: dict[str, tuple[float, float, str]] = {
    "confidence": (0.0, 1.0, "[0, 1]"),
    "au_intensity": (0.0, AU_INTENSITY_MAX, "[0, 5]"),
    "gaze_angle": (-math.pi, math.pi, "[-pi, pi]"),
    "gaze_vectors": (-1.0 - 1e-3, 1.0 + 1e-3, "[-1, 1]"),
    "head_rotation": (-math.pi - 1e-6, math.pi + 1e-6, "[-pi, pi]"),
}


def frame_problems(
    measured: dict[str, FloatArray],
    columns: dict[str, tuple[str, ...]],
    min_confidence: float,
    missing: dict[str, BoolArray] | None,
) -> list[str | None]:
    """The first reason each frame is unusable (``None`` when it is fine), vectorised.

    Checks, in order: ``success = 0``; a NaN, infinite or empty measurement; low
    confidence; a measurement outside its physical range.

    Args:
        measured: Per group (``"success"``, ``"confidence"``, ``"au_intensity"``,
            ...), its values, shape (n, columns of the group).
        columns: Per group, its column names (for the reasons).
        min_confidence: Confidence below which the face counts as lost [-].
        missing: Per group, which cells were empty, shaped as ``measured``;
            ``None`` for live values (no cells).

    Returns:
        One reason (or ``None``) per frame, length n.
    """
    n = next(iter(measured.values())).shape[0]
    reasons: list[str | None] = [None] * n
    pending = np.ones(n, dtype=bool)

    def flag(mask: BoolArray, make: Callable[[int], str]) -> None:
        hit = np.flatnonzero(mask & pending)
        for k in hit:
            reasons[int(k)] = make(int(k))
        pending[hit] = False

    success = measured["success"][:, 0]
    flag(success == 0.0, lambda k: "face not tracked (success = 0)")
    for key, values in measured.items():
        nonfinite = ~np.isfinite(values)
        if np.any(nonfinite):
            empty = missing[key] if missing is not None else np.zeros(values.shape, dtype=bool)
            flag(np.any(nonfinite, axis=1), _describe_nonfinite(values, empty, columns[key]))
    conf = measured["confidence"][:, 0]
    flag(
        np.isfinite(conf) & (conf >= 0.0) & (conf < min_confidence),
        lambda k: f"low confidence {conf[k]:.2f} < {min_confidence:g}",
    )
    for key, (lo, hi, text) in PHYSICAL_RANGES.items():
        if key in measured:
            values = measured[key]
            with np.errstate(invalid="ignore"):
                out = (values < lo) | (values > hi)
            if np.any(out):
                flag(np.any(out, axis=1), _describe_out_of_range(values, out, columns[key], text))
    return reasons


def _describe_nonfinite(
    values: FloatArray, empty: BoolArray, cols: tuple[str, ...]
) -> Callable[[int], str]:
    first = np.argmax(~np.isfinite(values), axis=1)

    def why(k: int) -> str:
        j = int(first[k])
        return f"{cols[j]} is empty" if empty[k, j] else f"{cols[j]} is {values[k, j]}"

    return why


def _describe_out_of_range(
    values: FloatArray, out: BoolArray, cols: tuple[str, ...], text: str
) -> Callable[[int], str]:
    first = np.argmax(out, axis=1)

    def why(k: int) -> str:
        j = int(first[k])
        return f"{cols[j]} = {values[k, j]:g} outside {text}"

    return why
