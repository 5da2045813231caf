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
frame is accepted again, the outlier may have been the hand, which has gone on from
it since: the hand's uncertainty grows to reach the outlier's position and as far
again as a hand moves from it by the query time, :math:`\lVert z - p \rVert +
v_{h,max}(t - t_z)`, within what a hand moves since the last accepted frame
(:math:`(v_{h,max} + \lVert v \rVert)\,a` for an estimate :math:`a` after it). A
phantom costs some centimetres of room for a frame or two; a strike the model lags
is kept away from while the filter catches up (before, the room reached only as far
as the outlier had been when it was captured, and a strike went on out of it). A
frame is also an outlier when no hand could have reached it since the last accepted
one (farther than :math:`v_{h,max}\tau` plus the gate on two frames' noise,
:math:`\sqrt{2\gamma R}`): a track whose covariance has grown (new, or after gated
frames) would otherwise take a phantom for the hand. After
``max_rejections`` outliers in a row the track restarts at the latest measurement
(the hand may really be there), with the velocity of the last two (the gated frames
were the hand moving faster than the model allowed), provided a hand could have gone
from the one to the other: phantoms scattered about never restart it. A track that
rests on one frame may itself be the phantom, so an outlier against it leaves the
hand room to be as far off as that outlier, however far.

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

so the controller keeps away from every place the hand may have reached. The first
frame that finds a lost track again may be a phantom: until a second frame is
accepted, the room also reaches that set (still growing at :math:`v_{h,max}`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.vectors import check_count, three_floats
from . import hand_delay, hand_filter

FloatArray = npt.NDArray[np.float64]

#: Track states reported by :class:`TrackedHand`.
TRACK_STATES = ("none", "tracking", "lost")
#: The window over which :meth:`HandTracker.delay` takes the largest age [s].
DELAY_WINDOW = 0.3
#: :math:`a_{h,max}`, the largest hand acceleration [m/s²]. A minimum-jerk reach of length
#: :math:`D` at peak speed :math:`v` peaks at :math:`1.64\,v^2/D`: 25 m/s² is a 2 m/s
#: strike over 26 cm. The shortest 2 m/s strike of the ``strike`` scenario, a hand on
#: the table rising through the gripper (29.5 cm), peaks at 22.3 m/s².
MAX_HAND_ACCELERATION = 25.0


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
            latest measurement (when a hand could have gone from the one before
            to it).
        initial_velocity_std: Velocity uncertainty of a new track [m/s].
        lost_after: Time without an accepted measurement after which the hand is
            lost and its reachable set grows [s]; 0.1 s, three camera frames.
        max_acceleration: :math:`a_{h,max}`, the largest hand acceleration [m/s²]:
            while tracked, a measurement older than ``nominal_age`` leaves the hand
            room to have sped up unseen, :math:`\tfrac12 a_{h,max} (\tau^2 -
            \tau_0^2)` for an age :math:`\tau`. 25 m/s²
            (:data:`MAX_HAND_ACCELERATION`: a 2 m/s strike over 26 cm; 10 m/s², a
            strike over 66 cm, left the nearer ones out of the room).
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
    max_acceleration: float = MAX_HAND_ACCELERATION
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
        # A NaN max_rejections never restarted a track; a float window did not allocate.
        check_count("TrackerConfig.noise_window", self.noise_window, 1, 100_000)
        check_count("TrackerConfig.max_rejections", self.max_rejections, 1, 1000)


class TrackedHand(NamedTuple):
    """The tracker's estimate at one instant.

    Attributes:
        position: Estimated hand centre [m], shape (3,).
        velocity: Estimated hand velocity [m/s], shape (3,) (zero when lost).
        radius: How far the hand may be from ``position`` beyond the usual [m]: what
            it may have gained by accelerating unseen while tracked (0 at the usual
            latency) and, while a gated frame is held, where it may have gone from
            that frame (the module docstring); the reachable set's radius when lost.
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

    The filter's state is kept in arrays and stepped by the compiled kernels of
    :mod:`~qp_psdapf.human.hand_filter` (one call per measurement, one per estimate).

    Args:
        config: Noise, gate and loss parameters.
        storage: The filter's arrays ``(state, ring, ordered, params, ages)`` to use (rows
            of a :class:`~qp_psdapf.human.tracker_bank.TrackerBank`, which steps several
            trackers in one compiled call); default arrays of its own.
    """

    def __init__(
        self,
        config: TrackerConfig | None = None,
        *,
        storage: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray] | None = None,
    ) -> None:
        self.config = cfg = config or TrackerConfig()
        if storage is None:
            storage = (
                np.zeros(hand_filter.STATE_SIZE),
                np.zeros(cfg.noise_window),
                np.zeros(cfg.noise_window),
                np.zeros(hand_filter.PARAMS_SIZE),
                np.zeros((hand_delay.DELAY_CAPACITY, 2)),
            )
        shapes = tuple(a.shape for a in storage)
        expected = (
            (hand_filter.STATE_SIZE,),
            (cfg.noise_window,),
            (cfg.noise_window,),
            (hand_filter.PARAMS_SIZE,),
            (hand_delay.DELAY_CAPACITY, 2),
        )
        if shapes != expected:
            raise ConfigError(f"HandTracker: storage of shapes {shapes}, expected {expected}")
        self._state, self._ring, self._ordered, params, self._ages = storage
        params[:] = 0.0
        params[hand_filter.MEASUREMENT_VARIANCE] = cfg.measurement_noise**2
        params[hand_filter.ACCELERATION_VARIANCE] = cfg.acceleration_noise**2
        params[hand_filter.GATE] = cfg.gate
        params[hand_filter.MAX_REJECTIONS] = cfg.max_rejections
        params[hand_filter.VELOCITY_VARIANCE] = cfg.initial_velocity_std**2
        params[hand_filter.LOST_AFTER] = cfg.lost_after
        params[hand_filter.MAX_SPEED] = cfg.max_speed
        params[hand_filter.MAX_ACCELERATION] = cfg.max_acceleration
        params[hand_filter.MANEUVER_GATE] = cfg.maneuver_gate
        params[hand_filter.MAX_INFLATION] = cfg.max_inflation
        params[hand_filter.NOMINAL_AGE_SQUARED] = cfg.nominal_age**2
        params[hand_filter.POW] = 2.0
        self._params = params
        self._out = np.zeros(hand_filter.OUT_SIZE)
        # Load the kernels of update and estimate now, on scratch copies, not at the
        # first frame (a second hand's tracker first measures inside the loop).
        scratch = self._state.copy(), self._ring.copy(), self._ordered.copy()
        hand_filter.filter_update(*scratch, params, 0.0, 0.0, 0.0, 0.0, 0.0)
        hand_filter.filter_estimate(scratch[0], params, 0.0, self._out.copy())
        self.reset()

    def reset(self) -> None:
        """Forget the track."""
        state = self._state
        state[:] = 0.0
        state[hand_filter.T_ACCEPTED] = -math.inf
        state[hand_filter.T_SEEN] = -math.inf
        state[hand_filter.T_ARRIVAL] = -math.inf

    @property
    def arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """The filter's arrays, for compiled callers that step it in place.

        ``(state, ring, ordered, params, ages)``: the arguments of
        :mod:`~qp_psdapf.human.hand_filter`'s kernels, in their order.
        """
        return self._state, self._ring, self._ordered, self._params, self._ages

    @property
    def started(self) -> bool:
        """Whether any measurement was ever accepted."""
        return bool(self._state[hand_filter.STARTED])

    @property
    def accepted(self) -> int:
        """Measurements accepted (restarts included) since the last reset."""
        return int(self._state[hand_filter.ACCEPTED])

    @property
    def rejected(self) -> int:
        """Measurements gated out since the last reset."""
        return int(self._state[hand_filter.REJECTED])

    @property
    def innovations(self) -> list[float]:
        """The noise window's accepted innovations [m²], oldest first (the noise's sample)."""
        state = self._state
        count, head = int(state[hand_filter.WINDOW_COUNT]), int(state[hand_filter.WINDOW_HEAD])
        size = self._ring.shape[0]
        return [float(self._ring[(head + i) % size]) for i in range(count)]

    @property
    def measured_variance(self) -> float:
        """The measured noise variance [m²]: the median of :attr:`innovations`, at least 0."""
        return float(self._state[hand_filter.MEASURED_R])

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
        state, ring, ordered, params = self._state, self._ring, self._ordered, self._params
        accepted = hand_filter.filter_update(
            state, ring, ordered, params, float(t), zx, zy, zz, float(arrival)
        )
        return bool(accepted)

    @property
    def noise(self) -> float:
        """The measurement noise in use [m]: the configured one, or more if measured.

        Estimated from the accepted innovations (their variance less the filter's
        own), so that a noisier camera neither gets its good frames gated out nor its
        noise taken for motion.
        """
        return math.sqrt(
            max(self._params[hand_filter.MEASUREMENT_VARIANCE], self.measured_variance)
        )

    def delay(self, now: float, window: float = DELAY_WINDOW) -> float:
        """The longest age of the latest accepted measurement over the last ``window`` [s].

        While tracked, how late the perception is running (its latency plus one frame
        period): the controller lengthens its reaction time by how much this exceeds
        ``nominal_age``.
        """
        if not (math.isfinite(window) and window >= 0.0):
            raise ConfigError(f"the delay window must be >= 0 s, got {window!r}")
        return float(hand_delay.filter_delay(self._state, self._ages, float(now), float(window)))

    def estimate(self, now: float) -> TrackedHand:
        """The hand at time ``now`` [s]: extrapolated while tracked, a growing sphere when lost."""
        out = self._out
        state = hand_filter.filter_estimate(self._state, self._params, float(now), out)
        if state == hand_filter.NONE:
            return TrackedHand(np.zeros(3), np.zeros(3), math.inf, "none", math.inf)
        values = out.tolist()
        position = np.array(values[0:3])
        heading = np.array(values[8:11])
        radius, age, lost_for, noise = values[6], values[7], values[11], values[12]
        if state == hand_filter.TRACKING:
            return TrackedHand(position, heading, radius, "tracking", age, heading, 0.0, noise)
        # Lost: where it was last known, its reachable set growing at v_max.
        return TrackedHand(position, np.zeros(3), radius, "lost", age, heading, lost_for, noise)


__all__ = ["DELAY_WINDOW", "TRACK_STATES", "HandTracker", "TrackedHand", "TrackerConfig"]
