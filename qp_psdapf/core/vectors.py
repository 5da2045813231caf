"""Checked 3-vectors for configuration values (points, offsets, directions)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from .exceptions import ConfigError

Vec3Like = Sequence[float] | npt.NDArray[np.float64]
"""Three numbers: a tuple, list or shape-(3,) array (stored as a tuple of floats)."""


def vec3(name: str, value: Vec3Like) -> tuple[float, float, float]:
    """``value`` as three finite plain floats.

    Raises:
        ConfigError: Not three finite numbers (the message starts with ``name``).
    """
    a = np.asarray(value, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ConfigError(f"{name} must be three finite numbers, got {value!r}")
    return (float(a[0]), float(a[1]), float(a[2]))


__all__ = ["Vec3Like", "vec3"]
