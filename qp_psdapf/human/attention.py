r"""Attention from head pose and gaze (paper, Sec. III-C and V-A).

Each OpenFace reading (gaze_angle_x, gaze_angle_y, head yaw ``pose_Ry``, head
pitch ``pose_Rx``) becomes a turning angle with the paper's equation,
:func:`qp_psdapf.fields.turning_angle`,

.. math::

    A_t = \frac{P_t[0] - P_c}{P_{max}} \frac{\pi}{2},

with a calibrated centre :math:`P_c` (the reading when the person looks at the
robot) and range :math:`P_{max}` (the reading's change at a quarter turn;
OpenFace's angles are already radians, so the default :math:`P_{max} = \pi/2`
keeps them as they are) — see :class:`AttentionCalibration`.

**Sign conventions.** Turning angles are reported in the person's own frame:
horizontal positive towards the **person's left**, vertical positive **up**.
OpenFace works in the camera frame (x right in the image, y down, z away from
the camera): its ``gaze_angle_x`` is positive when the person looks towards the
image's right, which for an unmirrored camera facing the person is the person's
left, and ``gaze_angle_y`` is positive looking down; ``pose_Ry`` (yaw) is
positive when the face turns to the image's left (the person's right) and
``pose_Rx`` (pitch) positive when it turns down. So

.. math::

    (h, v)_{gaze} = (s\,A_{gaze\,x},\; -A_{gaze\,y}), \qquad
    (h, v)_{head} = (-s\,A_{yaw},\; -A_{pitch}),

with :math:`s = -1` for a mirrored image and +1 otherwise. (On the shared
FACSvatar head-turn recording, yaw and gaze_angle_x correlate at -0.94 and pitch
and gaze_angle_y at +0.85, as these conventions imply.)

**The 22-degree rule** (paper, Sec. V-A): while the head turns less than 22°
(magnitude of its (yaw, pitch) turn) the gaze angle is used and the head angle
set to 0; beyond it the head angle is used for both. OpenFace's gaze is in the
camera frame, so it already contains the head's rotation; its eye-based
estimate is the finer one for small turns and degrades at large head turns. A
small release band (``head_release``, default 20°) keeps a head hovering at 22°
from switching source every frame; ``head_release = head_threshold`` gives the
literal rule.

**The flag H**: 1 when the combined turn :math:`A_h = \|(h, v)\|` exceeds
``attention_on`` (default 22°, the angle the paper treats as a real head turn),
back to 0 below ``attention_off`` (17°). A lost face counts as inattentive: H = 1.

**Turn direction**: the paper's :math:`P_t - P_{t-1}`, the change of the
selected angles between frames, divided by the time step to give the turn rate
[rad/s]; ``turn_direction`` is that vector normalised, or zero when the rate is
below ``min_turn_rate``. Angles are first smoothed with an exponential filter of
time constant ``smoothing_time`` (0.1 s). On still stretches of the shared
recordings the smoothed rate stays below 20–40 °/s (95th percentile) while
deliberate head turns reach about 100 °/s, hence the default deadband of 30 °/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..fields import turning_angle
from .openface import OpenFaceFrame, OpenFaceTrack

FloatArray = npt.NDArray[np.float64]

HALF_PI = math.pi / 2.0
HEAD_TURN_THRESHOLD = math.radians(22.0)
"""The paper's head-turn angle: below it the gaze is used, above it the head [rad]."""


@dataclass(frozen=True)
class AttentionCalibration:
    """Centre :math:`P_c` and range :math:`P_{max}` of each OpenFace reading.

    Raw readings, in OpenFace's own conventions (see the module docstring).

    Attributes:
        gaze_center: ``(gaze_angle_x, gaze_angle_y)`` when the person looks at the
            robot [rad].
        gaze_max: Their change at a quarter turn, :math:`P_{max}` [rad] (> 0).
        head_center: ``(pose_Ry, pose_Rx)`` (yaw, pitch) when the person faces the
            robot [rad].
        head_max: Their change at a quarter turn [rad] (> 0).
        mirrored: The camera image is mirrored (left and right swapped).
    """

    gaze_center: tuple[float, float] = (0.0, 0.0)
    gaze_max: tuple[float, float] = (HALF_PI, HALF_PI)
    head_center: tuple[float, float] = (0.0, 0.0)
    head_max: tuple[float, float] = (HALF_PI, HALF_PI)
    mirrored: bool = False

    def __post_init__(self) -> None:
        for name in ("gaze_center", "gaze_max", "head_center", "head_max"):
            value = getattr(self, name)
            if len(value) != 2 or not all(math.isfinite(float(v)) for v in value):
                raise ConfigError(f"AttentionCalibration: {name} must be two finite numbers")
        for name in ("gaze_max", "head_max"):
            if not all(float(v) > 0.0 for v in getattr(self, name)):
                raise ConfigError(f"AttentionCalibration: {name} (P_max) must be > 0")

    @classmethod
    def from_track(
        cls,
        track: OpenFaceTrack,
        start: float | None = None,
        stop: float | None = None,
        *,
        gaze_max: tuple[float, float] = (HALF_PI, HALF_PI),
        head_max: tuple[float, float] = (HALF_PI, HALF_PI),
        mirrored: bool = False,
    ) -> AttentionCalibration:
        """Centres from the median reading while the person looks at the robot.

        Args:
            track: A recording that contains a stretch of the person facing the robot.
            start: Start of that stretch [s] (default: the track's start).
            stop: End of that stretch, exclusive [s] (default: the track's end).
            gaze_max: :math:`P_{max}` of the gaze readings [rad].
            head_max: :math:`P_{max}` of the head readings [rad].
            mirrored: The camera image is mirrored.

        Returns:
            The calibration (centres of absent readings stay 0).

        Raises:
            ConfigError: If the stretch holds no valid frame.
        """
        t = track.timestamp
        mask = track.valid.copy()
        if start is not None:
            mask &= t >= start
        if stop is not None:
            mask &= t < stop
        if not np.any(mask):
            raise ConfigError(
                f"AttentionCalibration.from_track: no valid frame of {track.path} in "
                f"[{start}, {stop})"
            )
        gaze_c = (0.0, 0.0)
        head_c = (0.0, 0.0)
        if track.gaze_angle is not None:
            g = np.median(track.gaze_angle[mask], axis=0)
            gaze_c = (float(g[0]), float(g[1]))
        if track.head_rotation is not None:
            h = np.median(track.head_rotation[mask], axis=0)
            head_c = (float(h[1]), float(h[0]))
        return cls(gaze_c, gaze_max, head_c, head_max, mirrored)

    @staticmethod
    def p_max_from_reference(reading: float, center: float, true_angle: float) -> float:
        r""":math:`P_{max}` from one reading taken at a known turn.

        Inverts the turning-angle equation: :math:`P_{max} = (P - P_c)\,(\pi/2) / A`.

        Args:
            reading: The OpenFace reading at the known turn [rad].
            center: Its centre :math:`P_c` [rad].
            true_angle: The turn actually made, :math:`A` [rad] (non-zero, same
                sign as ``reading - center``).

        Returns:
            :math:`P_{max}` [rad] (> 0).

        Raises:
            ConfigError: If the result is not positive and finite.
        """
        if true_angle == 0.0:
            raise ConfigError("p_max_from_reference: true_angle must be non-zero")
        p_max = (reading - center) * HALF_PI / true_angle
        if not (math.isfinite(p_max) and p_max > 0.0):
            raise ConfigError(
                f"p_max_from_reference: got P_max = {p_max:g}; the reading must move away "
                "from the centre in the direction of the turn"
            )
        return p_max

    def gaze_turn(self, gaze_angle: npt.ArrayLike) -> FloatArray:
        """Gaze turning angles ``(h, v)`` [rad], person frame, from raw ``gaze_angle_x/y``."""
        a = turning_angle(gaze_angle, self.gaze_center, self.gaze_max)
        sign = np.array([-1.0 if self.mirrored else 1.0, -1.0])
        return np.asarray(a * sign)

    def head_turn(self, head_rotation: npt.ArrayLike) -> FloatArray:
        """Head turning angles ``(h, v)`` [rad], person frame, from raw ``pose_Rx/Ry/Rz``."""
        r = np.asarray(head_rotation, dtype=float)
        yaw_pitch = np.stack([r[..., 1], r[..., 0]], axis=-1)
        a = turning_angle(yaw_pitch, self.head_center, self.head_max)
        sign = np.array([1.0 if self.mirrored else -1.0, -1.0])
        return np.asarray(a * sign)


class AttentionResult(NamedTuple):
    """Attention at one frame.

    Attributes:
        attention: The paper's :math:`H` (0 or 1); 1 for a lost face.
        a_h: :math:`A_h`, the norm of ``turn_angles``, the combined turning angle
            [rad] (>= 0).
        turn_angles: Signed ``(h, v)`` after the 22-degree rule [rad] (h + = the
            person's left, v + = up).
        turn_direction: Unit ``(h, v)`` direction of the turn, zero when still [-].
        turn_rate: Angular speed of the turn [rad/s].
        head_turned: Whether the head angle (not the gaze) was used.
        valid: Whether the frame had a usable face.
        available: Whether the source has any gaze or head-pose data at all.
    """

    attention: int
    a_h: float
    turn_angles: FloatArray
    turn_direction: FloatArray
    turn_rate: float
    head_turned: bool
    valid: bool
    available: bool = True


def _zero2() -> FloatArray:
    return np.zeros(2)


class AttentionEstimator:
    """Streaming attention: turning angles, the 22-degree rule, H, turn direction and rate.

    Args:
        calibration: Centres and ranges of the readings.
        head_threshold: Head turn above which the head angle is used [rad]
            (paper: 22°).
        head_release: Head turn below which the gaze is used again [rad]
            (<= ``head_threshold``).
        attention_on: :math:`A_h` at which H rises [rad].
        attention_off: :math:`A_h` below which H falls [rad] (<= ``attention_on``).
        smoothing_time: Time constant of the angle filter [s] (0 = none).
        min_turn_rate: Turn rate below which the head and eyes count as still [rad/s].
        max_gap: A gap between frames longer than this restarts the filter [s].
    """

    def __init__(
        self,
        calibration: AttentionCalibration | None = None,
        *,
        head_threshold: float = HEAD_TURN_THRESHOLD,
        head_release: float = math.radians(20.0),
        attention_on: float = HEAD_TURN_THRESHOLD,
        attention_off: float = math.radians(17.0),
        smoothing_time: float = 0.1,
        min_turn_rate: float = math.radians(30.0),
        max_gap: float = 0.5,
    ) -> None:
        if not 0.0 <= head_release <= head_threshold:
            raise ConfigError("AttentionEstimator: need 0 <= head_release <= head_threshold")
        if not 0.0 <= attention_off <= attention_on:
            raise ConfigError("AttentionEstimator: need 0 <= attention_off <= attention_on")
        if not (smoothing_time >= 0.0 and min_turn_rate >= 0.0 and max_gap > 0.0):
            raise ConfigError(
                "AttentionEstimator: smoothing_time and min_turn_rate must be >= 0, max_gap > 0"
            )
        self.calibration = calibration or AttentionCalibration()
        self.head_threshold = float(head_threshold)
        self.head_release = float(head_release)
        self.attention_on = float(attention_on)
        self.attention_off = float(attention_off)
        self.smoothing_time = float(smoothing_time)
        self.min_turn_rate = float(min_turn_rate)
        self.max_gap = float(max_gap)
        cal = self.calibration
        # (gaze x, gaze y, yaw, pitch): centres, ranges and signs into the person's frame
        self._center_list = [float(v) for v in (*cal.gaze_center, *cal.head_center)]
        self._max_list = [float(v) for v in (*cal.gaze_max, *cal.head_max)]
        side = -1.0 if cal.mirrored else 1.0
        self._sign_list = [side, -1.0, -side, -1.0]
        self.reset()

    def reset(self) -> None:
        """Forget the filter state (as after a lost face)."""
        self._t: float | None = None
        self._gaze: tuple[float, float] | None = None
        self._head: tuple[float, float] | None = None
        self._head_mode = False
        self._attention = 0

    def select(
        self, gaze: tuple[float, float] | None, head: tuple[float, float] | None
    ) -> tuple[tuple[float, float], bool]:
        """The 22-degree rule on (smoothed) person-frame angles, with the release band.

        Args:
            gaze: Gaze turn ``(h, v)`` [rad], or ``None`` when there is no gaze data.
            head: Head turn ``(h, v)`` [rad], or ``None`` when there is no head pose.

        Returns:
            The angles to use and whether they are the head's. Updates the rule's state.
        """
        if head is None:
            self._head_mode = False
            return (gaze if gaze is not None else (0.0, 0.0)), False
        if gaze is None:
            self._head_mode = True
            return head, True
        size = math.hypot(head[0], head[1])
        threshold = self.head_release if self._head_mode else self.head_threshold
        self._head_mode = size >= threshold
        return (head if self._head_mode else gaze), self._head_mode

    def update(self, frame: OpenFaceFrame) -> AttentionResult:
        """Feed one frame; return the attention at ``frame.t``.

        A lost frame resets the filter and returns H = 1; so does a frame whose
        time is not after the previous one's (stale). A source with neither gaze
        nor head pose gives H = 0 and ``available=False``.
        """
        if not frame.valid or (self._t is not None and frame.t <= self._t):
            self.reset()
            return AttentionResult(1, 0.0, _zero2(), _zero2(), 0.0, False, False)
        if frame.gaze_angle is None and frame.head_rotation is None:
            return AttentionResult(0, 0.0, _zero2(), _zero2(), 0.0, False, True, available=False)
        gaze, head = self._turns(frame)
        restart = self._t is None or frame.t - self._t > self.max_gap
        dt = 0.0 if restart or self._t is None else frame.t - self._t
        if restart:
            self._head_mode = False
        alpha = 1.0
        if not restart and self.smoothing_time > 0.0:
            alpha = 1.0 - math.exp(-dt / self.smoothing_time)
        prev_gaze, prev_head = self._gaze, self._head
        self._gaze = _ema(prev_gaze, gaze, alpha)
        self._head = _ema(prev_head, head, alpha)
        self._t = frame.t
        angles, head_mode = self.select(self._gaze, self._head)
        # P_t - P_{t-1}: the change of the selected source, taken from that same source on
        # both frames, so a switch of the 22-degree rule is not mistaken for a turn.
        previous = prev_head if head_mode else prev_gaze
        current = self._head if head_mode else self._gaze
        rate_h = rate_v = 0.0
        if not restart and dt > 0.0 and previous is not None and current is not None:
            rate_h = (current[0] - previous[0]) / dt
            rate_v = (current[1] - previous[1]) / dt
        speed = math.hypot(rate_h, rate_v)
        if speed >= self.min_turn_rate and speed > 0.0:
            direction = np.array([rate_h / speed, rate_v / speed])
        else:
            direction = _zero2()
        a_h = math.hypot(angles[0], angles[1])
        on = self.attention_off if self._attention else self.attention_on
        self._attention = int(a_h >= on)
        return AttentionResult(
            self._attention, a_h, np.array(angles), direction, speed, head_mode, True
        )

    def _turns(
        self, frame: OpenFaceFrame
    ) -> tuple[tuple[float, float] | None, tuple[float, float] | None]:
        """Person-frame ``(h, v)`` of gaze and head: :func:`turning_angle`'s :math:`A_t`.

        In plain floats, the same operations as the array function (it runs once per face
        frame inside the control loop); the calibration was checked when it was made.
        """
        gaze = head = None
        (cx, cy, cyaw, cpitch), (mx, my, myaw, mpitch) = self._center_list, self._max_list
        sx, sy, syaw, spitch = self._sign_list
        if frame.gaze_angle is not None:
            x, y = float(frame.gaze_angle[0]), float(frame.gaze_angle[1])
            gaze = ((x - cx) / mx * HALF_PI * sx, (y - cy) / my * HALF_PI * sy)
        if frame.head_rotation is not None:
            yaw, pitch = float(frame.head_rotation[1]), float(frame.head_rotation[0])
            head = (
                (yaw - cyaw) / myaw * HALF_PI * syaw,
                (pitch - cpitch) / mpitch * HALF_PI * spitch,
            )
        return gaze, head


def _ema(
    state: tuple[float, float] | None, value: tuple[float, float] | None, alpha: float
) -> tuple[float, float] | None:
    """Exponential smoothing step; the value itself when there is no state (or alpha = 1)."""
    if value is None:
        return None
    if state is None or alpha >= 1.0:
        return value
    return (state[0] + alpha * (value[0] - state[0]), state[1] + alpha * (value[1] - state[1]))
