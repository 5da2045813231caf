r"""The hand as the controller perceived it, replayed from an episode's measurements.

The evasion oracle (:mod:`~qp_psdapf.safety.oracle`) judges the first sign of an
approach on what the controller saw, not on the true motion: the delivered hand
measurements, with their latency and noise. A new frame is *believed* if no hand
could have got there since the last believed one (farther than
``max_hand_speed`` times the elapsed time plus ``jump_tolerance``: a phantom); the
perceived velocity is taken over the last three believed frames. The noise of that
velocity is estimated from the believed positions themselves (the median absolute
deviation of their second differences, which motion hardly affects at 30 Hz).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: Fewer believed frames than this give no noise estimate.
_NOISE_MIN_FRAMES = 10


@dataclass(frozen=True)
class PerceivedHand:
    """The perceived hand at each tick of an episode.

    Attributes:
        believed: Whether a believed frame had arrived by the tick, shape (n,).
        positions: The last believed position [m], shape (n, 3) (zero where not
            believed).
        velocities: The perceived velocity [m/s], shape (n, 3) (zero where not
            believed).
        age: How old the measurement was at the tick [s], shape (n,).
        usual_age: The measurements' median age [s] (0 when none is finite).
        velocity_noise: Noise of the perceived velocity [m/s]
            (:func:`velocity_noise` of the believed frames).
    """

    believed: npt.NDArray[np.bool_]
    positions: FloatArray
    velocities: FloatArray
    age: FloatArray
    usual_age: float
    velocity_noise: float


def perceive_hand(
    t: npt.ArrayLike,
    hand_measured: npt.ArrayLike,
    hand_measured_t: npt.ArrayLike,
    max_hand_speed: float,
    jump_tolerance: float,
) -> PerceivedHand:
    """Replay the hand measurements as the controller received them (module docstring).

    Args:
        t: Tick times [s], shape (n,).
        hand_measured: The measurement delivered at each tick [m], shape (n, 3)
            (NaN: none).
        hand_measured_t: Its capture time [s], shape (n,).
        max_hand_speed: A frame that jumped faster than this since the last
            believed one is a phantom [m/s].
        jump_tolerance: Noise allowance on that jump [m].

    Returns:
        The perceived hand at each tick.
    """
    measured = np.asarray(hand_measured, dtype=float)
    capture = np.asarray(hand_measured_t, dtype=float)
    age = np.asarray(t, dtype=float) - capture
    usual = float(np.nanmedian(age)) if np.isfinite(age).any() else 0.0
    n = len(age)
    kept: list[tuple[float, FloatArray]] = []  # consistent (capture time, position)
    hand_velocity = np.zeros(3)
    velocities = np.zeros((n, 3))
    frames: list[tuple[float, FloatArray]] = []
    believed = np.zeros(n, dtype=bool)
    positions = np.zeros((n, 3))
    for k in range(n):
        hand = measured[k]
        if not np.all(np.isfinite(hand)):
            continue
        if not kept or capture[k] > kept[-1][0]:
            # A new frame: believed if no hand could have got there since the last
            # believed one (a phantom is no sign), then a velocity over two frames.
            if kept:
                elapsed = capture[k] - kept[-1][0]
                jump = float(np.linalg.norm(hand - kept[-1][1]))
                if jump > max_hand_speed * elapsed + jump_tolerance:
                    continue
            kept.append((float(capture[k]), hand))
            frames.append((float(capture[k]), hand))
            del kept[:-3]
            first_t, first_p = kept[0]
            if capture[k] > first_t:
                hand_velocity = (hand - first_p) / (capture[k] - first_t)
        velocities[k] = hand_velocity
        positions[k] = kept[-1][1]
        believed[k] = True
    return PerceivedHand(believed, positions, velocities, age, usual, velocity_noise(frames))


def velocity_noise(frames: list[tuple[float, FloatArray]]) -> float:
    r"""Noise of a velocity taken over two frame intervals, from the frames' positions [m/s].

    The position noise :math:`\sigma` per axis from the second differences
    (standard deviation :math:`\sqrt 6 \sigma`, robustly: 1.4826 times their median
    absolute deviation), then :math:`\sqrt 2 \sigma / (2 \Delta t)`.

    Args:
        frames: ``(capture time [s], position [m])`` of the believed frames, in order.

    Returns:
        The noise [m/s]; 0 with fewer than ten frames.
    """
    if len(frames) < _NOISE_MIN_FRAMES:
        return 0.0
    t = np.array([f[0] for f in frames])
    p = np.array([f[1] for f in frames])
    second = p[2:] - 2.0 * p[1:-1] + p[:-2]
    sigma = 1.4826 * float(np.median(np.abs(second - np.median(second, axis=0)), axis=0).max())
    sigma /= math.sqrt(6.0)
    interval = float(np.median(np.diff(t)))
    return math.sqrt(2.0) * sigma / (2.0 * interval) if interval > 0 else 0.0


__all__ = ["PerceivedHand", "perceive_hand", "velocity_noise"]
