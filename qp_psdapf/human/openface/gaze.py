r"""OpenFace 2's gaze angles from the two eyes' gaze vectors (``GazeAnalysis::GetGazeAngle``)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def gaze_angle_from_vectors(gaze_0: npt.ArrayLike, gaze_1: npt.ArrayLike) -> FloatArray:
    r"""OpenFace 2's gaze angles from the two eyes' unit gaze vectors.

    .. math::

        \bar g = \tfrac12 (g_0 + g_1), \quad
        (\theta_x, \theta_y) = \left(\operatorname{atan2}(\bar g_x, -\bar g_z),\
        \operatorname{atan2}(\bar g_y, -\bar g_z)\right)

    Args:
        gaze_0: Left-eye gaze vector(s) in the camera frame, shape (..., 3) [-].
        gaze_1: Right-eye gaze vector(s), shape (..., 3) [-].

    Returns:
        ``(gaze_angle_x, gaze_angle_y)``, shape (..., 2) [rad].
    """
    g = 0.5 * (np.asarray(gaze_0, dtype=float) + np.asarray(gaze_1, dtype=float))
    with np.errstate(invalid="ignore"):
        ax = np.arctan2(g[..., 0], -g[..., 2])
        ay = np.arctan2(g[..., 1], -g[..., 2])
    return np.stack([ax, ay], axis=-1)
