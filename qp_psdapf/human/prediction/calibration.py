r"""Fitting the arm-motion line :math:`D_{arm} = \alpha + \beta A` (the paper's protocol).

Per person, turns are binned at 5, 15, …, 85° (10° wide) and each bin's median
displacement kept; the bins are averaged across people; an ordinary least-squares
line is fitted through the bin values at the bin centres.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ...core.exceptions import ConfigError

BIN_CENTERS_DEG: tuple[float, ...] = (5.0, 15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0, 85.0)
"""The paper's nine turn-angle bins (centres, 10° wide) [deg]."""
BIN_WIDTH_DEG = 10.0


@dataclass(frozen=True)
class ArmCalibration:
    """The binned data an :class:`~qp_psdapf.human.prediction.ArmMotionModel` was fitted to.

    Attributes:
        bin_centers_deg: Bin centres [deg].
        bin_displacement: Mean over people of each bin's median displacement [m];
            ``None`` for bins nobody's turns fell in.
        people: Number of people.
        turns: Number of turns in all.
    """

    bin_centers_deg: tuple[float, ...]
    bin_displacement: tuple[float | None, ...]
    people: int
    turns: int


def fit_arm_line(
    people: Sequence[tuple[npt.ArrayLike, npt.ArrayLike]],
    bin_centers_deg: Sequence[float] = BIN_CENTERS_DEG,
    bin_width_deg: float = BIN_WIDTH_DEG,
) -> tuple[float, float, ArmCalibration]:
    r"""Fit :math:`D_{arm} = \alpha + \beta A` to people's turns, binned.

    Args:
        people: Per person, ``(turn_angles, arm_displacements)``: the turns'
            angles [rad] (their magnitude is used: left and right turns pool)
            and the arm displacements they led to [m] (>= 0).
        bin_centers_deg: Bin centres [deg].
        bin_width_deg: Bin width [deg]; bin :math:`c` holds the turns in
            :math:`[c - w/2, c + w/2)` (the last bin includes its top edge, 90°).

    Returns:
        ``(alpha, beta, calibration)``: intercept [m], slope [m/rad] and the bin values.

    Raises:
        ConfigError: On malformed data, a turn outside every bin, or fewer than
            two bins with data.
    """
    centers = np.asarray(bin_centers_deg, dtype=float)
    if centers.ndim != 1 or centers.size < 2 or np.any(np.diff(centers) <= 0):
        raise ConfigError("calibrate: bin_centers_deg must be increasing, at least two")
    half = bin_width_deg / 2.0
    if not people:
        raise ConfigError("calibrate: no people")
    per_person = np.full((len(people), centers.size), np.nan)
    turns = 0
    for i, (angles, displacements) in enumerate(people):
        # [deg], rounded so that e.g. radians(30) falls in [30, 40) and not [20, 30)
        a = np.round(np.degrees(np.abs(np.asarray(angles, dtype=float))), 9).reshape(-1)
        d = np.asarray(displacements, dtype=float).reshape(-1)
        if a.shape != d.shape or a.size == 0:
            raise ConfigError(
                f"calibrate: person {i}: angles and displacements must be equally long "
                f"and non-empty, got {a.size} and {d.size}"
            )
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(d))):
            raise ConfigError(f"calibrate: person {i}: NaN or infinite values")
        if np.any(d < 0.0):
            raise ConfigError(f"calibrate: person {i}: displacements must be >= 0 m")
        k = np.searchsorted(centers - half, a, side="right") - 1
        inside = (k >= 0) & (
            (a < centers[np.clip(k, 0, None)] + half)
            | ((k == centers.size - 1) & (a <= centers[-1] + half + 1e-9))
        )
        if not np.all(inside):
            bad = float(a[np.argmax(~inside)])
            raise ConfigError(
                f"calibrate: person {i}: a turn of {bad:.1f}° lies outside every bin "
                f"({centers[0] - half:g}–{centers[-1] + half:g}°)"
            )
        for b in np.unique(k):
            per_person[i, b] = float(np.median(d[k == b]))
        turns += a.size
    has = np.any(np.isfinite(per_person), axis=0)
    if np.count_nonzero(has) < 2:
        raise ConfigError("calibrate: turns fell in fewer than two bins; cannot fit a line")
    bin_mean = np.full(centers.size, np.nan)
    bin_mean[has] = np.nanmean(per_person[:, has], axis=0)
    x = np.radians(centers[has])
    y = bin_mean[has]
    beta, alpha = ordinary_least_squares(x, y)
    calibration = ArmCalibration(
        bin_centers_deg=tuple(float(c) for c in centers),
        bin_displacement=tuple(float(v) if np.isfinite(v) else None for v in bin_mean),
        people=len(people),
        turns=turns,
    )
    return alpha, beta, calibration


def ordinary_least_squares(x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[float, float]:
    r"""Slope and intercept of the least-squares line :math:`y = \alpha + \beta x`.

    .. math::

        \beta = \frac{\sum (x_i - \bar x)(y_i - \bar y)}{\sum (x_i - \bar x)^2}, \qquad
        \alpha = \bar y - \beta \bar x

    Args:
        x: Abscissae, shape (n,), at least two distinct values.
        y: Ordinates, shape (n,).

    Returns:
        ``(beta, alpha)``.

    Raises:
        ConfigError: If the shapes differ, n < 2, or all x are equal.
    """
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.shape != ya.shape or xa.ndim != 1 or xa.size < 2:
        raise ConfigError("ordinary_least_squares: x and y must be 1-D, equally long, n >= 2")
    dx = xa - xa.mean()
    sxx = float(np.dot(dx, dx))
    if sxx == 0.0:
        raise ConfigError("ordinary_least_squares: x values are all equal")
    beta = float(np.dot(dx, ya - ya.mean()) / sxx)
    return beta, float(ya.mean() - beta * xa.mean())
