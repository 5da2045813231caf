"""The AU scale of a source: OpenFace's 0–5, or files rescaled to 0–1."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ..openface import AU_INTENSITY_MAX


def detect_au_scale(au_intensity: npt.ArrayLike) -> float:
    """Guess the AU scale of a whole file: 5.0 (OpenFace) or 1.0 (rescaled to 0–1).

    Rescaled files (e.g. FACSvatar's "clean" files) never exceed 1; raw OpenFace
    intensities of any real recording do (blinks, AU45, alone reach 1–3). A
    very short and very still neutral clip can stay below 1 and is then taken as
    rescaled: its intensities get multiplied by 5, which errs towards detecting
    an expression (slowing the robot), the cautious side. Pass the scale
    explicitly when it is known.

    Args:
        au_intensity: AU intensities, any shape; NaNs are ignored.

    Returns:
        1.0 when every finite value lies in [0, 1], else 5.0.
    """
    a = np.asarray(au_intensity, dtype=float)
    finite = a[np.isfinite(a)]
    if finite.size and float(finite.max()) <= 1.0:
        return 1.0
    return AU_INTENSITY_MAX
