r"""The hand tracker: a Kalman filter with outlier gating and a reachable set on loss.

Each axis of the hand centre follows a constant-velocity model driven by white
acceleration (the discrete white-noise acceleration model): for a step
:math:`\tau`,

.. math::

    x^+ = F x, \quad F = \begin{pmatrix} 1 & \tau \\ 0 & 1 \end{pmatrix}, \quad
    Q = \sigma_a^2 \begin{pmatrix} \tau^4/4 & \tau^3/2 \\ \tau^3/2 & \tau^2 \end{pmatrix},

measured in position with noise :math:`\sigma_z`. The three axes share one
covariance (same model, same noise), so the filter costs a few dozen float
operations per measurement.

**Gating.** A measurement whose innovation :math:`y` has
:math:`y^\top S^{-1} y > \gamma` (``gate``; 16.3 is the 99.9 % point of
:math:`\chi^2_3`) is an outlier: it is not believed. Nor is it ignored: until a
frame is accepted again, the hand's uncertainty grows by as far off as the outlier
was, within what a hand moves in that time (:math:`v_{h,max}\tau`): a phantom
costs a few centimetres of room for a frame, a strike the model lags is kept away
from while the filter catches up. After ``max_rejections`` outliers in a row the
track restarts at the latest measurement (the hand may really be there), with the
velocity of the last two (the gated frames were the hand moving faster than the model
allowed).

**Unknown means dangerous.** While measurements arrive, :meth:`HandTracker.estimate`
extrapolates the filter to the query time (latency compensation); a measurement
older than usual (age :math:`\tau` beyond the nominal :math:`\tau_0`) leaves the
hand room to have sped up unseen, :math:`\tfrac12 a_{h,max}(\tau^2 - \tau_0^2)`.
Once nothing has been accepted for ``lost_after`` since the last arrival (a
dropout, or outliers gated one after another), the hand could be anywhere it can
reach: its estimate stays where it was last known and the sphere around it grows
at the largest hand speed,

.. math::

    r(t) = v_{h,max}\,(t - t_{arrival} - \tau_{lost}),

so the controller keeps away from every place the hand may have reached.
"""

from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.vectors import three_floats

FloatArray = npt.NDArray[np.float64]

_CHI2_3_MEDIAN = 2.366

#: Track states reported by :class:`TrackedHand`.
TRACK_STATES = ("none", "tracking", "lost")


@dataclass(frozen=True)
class TrackerConfig:
    r"""Parameters of :class:`HandTracker`, with units.

    Attributes:
        measurement_noise: :math:`\sigma_z`, position noise of a measurement [m];
            0.005 m, above the 3 mm of an RGB-D body tracker at a metre.
        acceleration_noise: :math:`\sigma_a`, the white acceleration driving the
            model [m/s²]. 5 m/s² trades the velocity noise of a still hand (about
            0.07 m/s with 3 mm noise at 30 Hz; 0.1 m/s at 10 m/s²) against the lag at
            the start of a fast strike (a minimum-jerk strike at 2 m/s over 0.6 m peaks
            at 11 m/s²); the lag is covered by the unseen-acceleration room and the
            path capsule.
        gate: :math:`\gamma`, the outlier gate on the squared Mahalanobis distance
            of the innovation [-]; 16.3, the 99.9 % point of :math:`\chi^2_3`.
        max_rejections: Outliers in a row after which the track restarts at the
            latest measurement.
        initial_velocity_std: Velocity uncertainty of a new track [m/s].
        lost_after: Time without an accepted measurement after which the hand is
            lost and its reachable set grows [s]; 0.1 s, three camera frames.
        max_acceleration: :math:`a_{h,max}`, the largest hand acceleration [m/s²]:
            while tracked, a measurement older than ``nominal_age`` leaves the hand
            room to have sped up unseen, :math:`\tfrac12 a_{h,max} (\tau^2 -
            \tau_0^2)` for an age :math:`\tau`. 10 m/s².
        noise_window: Accepted innovations over which the measurement noise is
            measured (:attr:`HandTracker.noise`) [frames]; 30, a second at 30 Hz. The
            median is used, so neither a phantom accepted near the hand nor the start
            of a strike is taken for noise.
        maneuver_gate: Squared Mahalanobis distance of an accepted innovation above
            which the hand is taken to be manoeuvring [-]; 7.81, the 95 % point of
            :math:`\chi^2_3`: the prior covariance is inflated by
            :math:`\min(y^\top S^{-1} y / 3, \text{max\_inflation})` before the update,
            so the filter follows the start of a strike within a frame or two.
        max_inflation: The largest such inflation [-]; 10.
        nominal_age: :math:`\tau_0`, the age of a measurement at the usual latency,
            covered by the separation's own uncertainty terms [s]; 0.066 s (a 30 Hz
            camera with 33 ms latency).
        max_speed: :math:`v_{h,max}`, the growth rate of the reachable set [m/s];
            2.0 m/s, ISO 13855's hand approach speed.
    """

    measurement_noise: float = 0.005
    acceleration_noise: float = 5.0
    gate: float = 16.27
    max_rejections: int = 3
    initial_velocity_std: float = 1.0
    lost_after: float = 0.1
    max_speed: float = 2.0
    max_acceleration: float = 10.0
    noise_window: int = 30
    maneuver_gate: float = 7.81
    max_inflation: float = 10.0
    nominal_age: float = 0.066

    def __post_init__(self) -> None:
        for name in (
            "measurement_noise",
            "acceleration_noise",
            "gate",
            "initial_velocity_std",
            "lost_after",
            "max_speed",
            "max_acceleration",
            "maneuver_gate",
            "max_inflation",
            "nominal_age",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"TrackerConfig.{name} must be > 0, got {value!r}")
        if self.noise_window < 1:
            raise ConfigError("TrackerConfig.noise_window must be >= 1")
        if self.max_rejections < 1:
            raise ConfigError("TrackerConfig.max_rejections must be >= 1")


class TrackedHand(NamedTuple):
    """The tracker's estimate at one instant.

    Attributes:
        position: Estimated hand centre [m], shape (3,).
        velocity: Estimated hand velocity [m/s], shape (3,) (zero when lost).
        radius: How far the hand may be from ``position`` beyond the usual [m]: what
            it may have gained by accelerating unseen while tracked (0 at the usual
            latency), the reachable set's radius when lost.
        state: ``"none"`` (never seen), ``"tracking"`` or ``"lost"``.
        age: Time since the last accepted measurement [s] (``inf``: none).
        heading: The last tracked velocity, kept while lost: the way the hand was
            going when the tracker lost it [m/s], shape (3,).
        lost_for: How long the track has been lost [s] (0 while tracked).
        noise: The measurement noise the tracker measured [m] (:attr:`HandTracker.noise`).
    """

    position: FloatArray
    velocity: FloatArray
    radius: float
    state: str
    age: float
    heading: FloatArray = np.zeros(3)
    lost_for: float = 0.0
    noise: float = 0.0


class HandTracker:
    """The Kalman filter of the module docstring.

    Args:
        config: Noise, gate and loss parameters.
    """

    def __init__(self, config: TrackerConfig | None = None) -> None:
        self.config = config or TrackerConfig()
        self.reset()

    def reset(self) -> None:
        """Forget the track."""
        # State in plain floats (a few dozen operations per frame: numpy's per-call
        # cost would dominate): position and velocity per axis, one shared covariance.
        self._pos = [0.0, 0.0, 0.0]
        self._vel = [0.0, 0.0, 0.0]
        self._p00 = self._p01 = self._p11 = 0.0
        self._t = -math.inf
        self._seen = -math.inf
        self._arrival = -math.inf
        self._started = False
        self._rejections = 0
        self.accepted = 0
        self.rejected = 0
        self._ages: deque[tuple[float, float]] = deque()
        self._doubt = 0.0
        self._rejected_frame: tuple[float, float, float, float] | None = None
        self._innovations: deque[float] = deque(maxlen=self.config.noise_window)
        self._ordered: list[float] = []  # the same innovations, sorted (for the median)
        self._measured_r = self.config.measurement_noise**2

    @property
    def started(self) -> bool:
        """Whether any measurement was ever accepted."""
        return self._started

    def update(self, t: float, position: npt.ArrayLike, now: float | None = None) -> bool:
        """Take a measurement captured at ``t`` [s] of the hand at ``position`` [m].

        Non-finite positions and measurements not newer than the last accepted one
        are ignored.

        Args:
            t: Capture time [s].
            position: Measured hand centre [m].
            now: When it arrived [s] (default ``t``): the track is lost when nothing is
                accepted for ``lost_after`` after the last arrival, whatever the latency.

        Returns:
            Whether the measurement was accepted (``False``: ignored or gated out).
        """
        arrival = t if now is None else float(now)
        z = three_floats(position)
        if z is None:
            return False
        zx, zy, zz = z
        if not (math.isfinite(zx + zy + zz) and math.isfinite(t)):
            return False
        cfg = self.config
        if not self._started:
            self._start(t, (zx, zy, zz))
            self._arrival = arrival
            return True
        if not t > self._seen:
            return False  # a frame already seen (accepted or gated), or an older one
        self._seen = t
        # Predict (constant velocity, white acceleration) to the capture time.
        tau = t - self._t
        q = cfg.acceleration_noise**2
        t2 = tau * tau
        p00 = self._p00 + 2.0 * tau * self._p01 + t2 * self._p11 + q * t2 * t2 / 4.0
        p01 = self._p01 + tau * self._p11 + q * t2 * tau / 2.0
        p11 = self._p11 + q * t2
        px, py, pz = self._pos
        vx, vy, vz = self._vel
        px, py, pz = px + vx * tau, py + vy * tau, pz + vz * tau
        r = self.noise**2
        s = p00 + r
        ix, iy, iz = zx - px, zy - py, zz - pz
        squared = ix * ix + iy * iy + iz * iz
        if squared / s > cfg.gate:
            return self._outlier(t, (zx, zy, zz), squared, tau, arrival)
        nis = squared / s
        prior_p00 = p00
        if nis > cfg.maneuver_gate:
            # A manoeuvre (a strike starting): the model lags the hand, so trust the
            # measurement more, by inflating the prior covariance by how surprised it is.
            inflate = min(nis / 3.0, cfg.max_inflation)
            p00, p01, p11 = p00 * inflate, p01 * inflate, p11 * inflate
            s = p00 + r
        k0, k1 = p00 / s, p01 / s
        self._pos = [px + k0 * ix, py + k0 * iy, pz + k0 * iz]
        self._vel = [vx + k1 * ix, vy + k1 * iy, vz + k1 * iz]
        self._p00, self._p01, self._p11 = p00 - k0 * p00, p01 - k0 * p01, p11 - k1 * p01
        # The innovation's variance per axis is P + R: what exceeds P is the noise.
        # Its squared norm is (P + R) chi2_3, whose median is 2.366 (P + R).
        innovations, ordered = self._innovations, self._ordered
        if len(innovations) == innovations.maxlen:
            del ordered[bisect.bisect_left(ordered, innovations[0])]
        innovation = squared / _CHI2_3_MEDIAN - prior_p00
        innovations.append(innovation)
        bisect.insort(ordered, innovation)
        self._measured_r = max(ordered[len(ordered) // 2], 0.0)
        self._t = t
        self._arrival = arrival
        self._rejections = 0
        self._rejected_frame = None
        self._doubt = 0.0
        self.accepted += 1
        return True

    def _outlier(
        self, t: float, z: tuple[float, float, float], squared: float, tau: float, arrival: float
    ) -> bool:
        """Take a gated-out measurement; returns whether it restarted the track.

        Args:
            t: Its capture time [s].
            z: The measured hand centre [m].
            squared: The squared norm of its innovation [m²].
            tau: Time since the last accepted measurement [s].
            arrival: When it arrived [s].
        """
        cfg = self.config
        # Not believed, but not ignored either: until a frame is accepted again the
        # hand may be as far off as that frame says, within a hand's reach.
        self._doubt = min(math.sqrt(squared), cfg.max_speed * tau)
        self._rejections += 1
        self.rejected += 1
        previous = self._rejected_frame
        self._rejected_frame = (t, *z)
        if self._rejections >= cfg.max_rejections:
            self._start(t, z, previous)
            self._arrival = arrival
            return True
        return False

    @property
    def noise(self) -> float:
        """The measurement noise in use [m]: the configured one, or more if measured.

        Estimated from the accepted innovations (their variance less the filter's
        own), so that a noisier camera neither gets its good frames gated out nor its
        noise taken for motion.
        """
        return math.sqrt(max(self.config.measurement_noise**2, self._measured_r))

    def delay(self, now: float, window: float = 0.3) -> float:
        """The longest age of the latest accepted measurement over the last ``window`` [s].

        While tracked, how late the perception is running (its latency plus one frame
        period): the controller lengthens its reaction time by how much this exceeds
        ``nominal_age``.
        """
        if not self._started:
            return 0.0
        age = max(now - self._t, 0.0)
        # A sliding-window maximum: the deque keeps only ages no later one exceeds, in
        # decreasing order, so its front is the window's largest.
        ages = self._ages
        while ages and ages[-1][1] <= age:
            ages.pop()
        ages.append((now, age))
        while ages[0][0] < now - window:
            ages.popleft()
        return ages[0][1]

    def estimate(self, now: float) -> TrackedHand:
        """The hand at time ``now`` [s]: extrapolated while tracked, a growing sphere when lost."""
        if not self._started:
            return TrackedHand(np.zeros(3), np.zeros(3), math.inf, "none", math.inf)
        cfg = self.config
        age = max(now - self._t, 0.0)
        silence = max(now - self._arrival, 0.0)
        lost_for = max(silence - cfg.lost_after, 0.0)
        seen_age = age - lost_for  # the age when the track was lost (or now)
        unseen = 0.5 * cfg.max_acceleration * max(seen_age**2 - cfg.nominal_age**2, 0.0)
        unseen += self._doubt
        (px, py, pz), (vx, vy, vz) = self._pos, self._vel
        position = np.array((px + vx * seen_age, py + vy * seen_age, pz + vz * seen_age))
        velocity = np.array((vx, vy, vz))
        noise = self.noise
        if not lost_for:
            return TrackedHand(position, velocity, unseen, "tracking", age, velocity, 0.0, noise)
        # Lost: where it was last known, its reachable set growing at v_max.
        radius = unseen + cfg.max_speed * lost_for
        return TrackedHand(position, np.zeros(3), radius, "lost", age, velocity, lost_for, noise)

    def _start(
        self,
        t: float,
        z: tuple[float, float, float],
        previous: tuple[float, float, float, float] | None = None,
    ) -> None:
        """A new track at ``z``; with the frame before it (gated too), two-point started."""
        cfg = self.config
        self._pos = list(z)
        self._vel = [0.0, 0.0, 0.0]
        self._p00, self._p01, self._p11 = cfg.measurement_noise**2, 0.0, cfg.initial_velocity_std**2
        if previous is not None and t - previous[0] > 0.0:
            # The outliers in a row were the hand moving: its velocity is their difference.
            dt = t - previous[0]
            r = self.noise**2
            self._vel = [(z[i] - previous[i + 1]) / dt for i in range(3)]
            self._p00, self._p01, self._p11 = r, r / dt, 2.0 * r / (dt * dt)
        self._rejected_frame = None
        self._t = t
        self._seen = t
        self._started = True
        self._rejections = 0
        self._doubt = 0.0
        self.accepted += 1


__all__ = ["TRACK_STATES", "HandTracker", "TrackedHand", "TrackerConfig"]
