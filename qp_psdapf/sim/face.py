r"""The robot's camera view of the person's face, as OpenFace would report it.

A :class:`FaceSource` delivers :class:`~qp_psdapf.human.OpenFaceFrame` values on
the simulation clock: :meth:`FaceSource.frames` returns the frames *delivered*
in ``(t_from, t_to]``, in order, each with its *capture* time as ``.t``
(delivery = capture + latency), exactly what a live OpenFace pipeline hands the
controller.

:class:`SyntheticFace` synthesises frames from a :class:`~qp_psdapf.sim.person.Person`:

- **Rate and latency**: frame :math:`k \ge 0` is captured at :math:`t_k = k/r`
  (``rate`` :math:`r`, 30 Hz) and delivered at :math:`t_k + L` (``latency``
  :math:`L`, 0.033 s, one frame).
- **Action units** (OpenFace 0–5 scale): the true expression's profile
  (:data:`AU_PROFILES`: happy raises AU06/AU07/AU12, sad AU04/AU15/AU17,
  surprise AU01/AU02/AU25 — each rule's mean 2.1–2.6, far past the default
  classifier's decision point 1.0 — neutral about 0.1 everywhere) plus Gaussian
  noise of std ``au_noise``, clipped to [0, 5]. The profile switches at the
  scripted time (no ramp).
- **Gaze and head pose**: the person's true ``gaze_angle`` and ``head_rotation``
  (already in OpenFace's convention, see :mod:`qp_psdapf.sim.person`) plus
  Gaussian noise of std ``angle_noise`` [rad] on each component, clipped to
  :math:`\pm\pi`.
- **Head translation** ``pose_T`` [mm]: the head centre in the optical frame of a
  *level* camera at ``camera_position`` looking along world +x (image x = world
  −y, image y = world −z, depth = world +x), plus noise of std
  ``translation_noise`` [mm]. Default position: TIAGo's ``xtion_rgb_optical_frame``
  with the torso lift at 0 and the head level, (0.216, 0.022, 1.066) m. The
  camera is level (not tilted up at the face) so that a person facing the robot
  reads head rotation 0, the centre the default
  :class:`~qp_psdapf.human.AttentionCalibration` assumes.
- **Dropouts**: face-lost episodes start as a Poisson process of rate
  ``dropout_rate`` [1/s] and last ``dropout_duration`` [s]; frames captured
  during one have ``success = 0``, confidence 0–0.2 and zero measurements, so
  they arrive invalid. Tracked frames have confidence 0.85–0.98.
- **Determinism**: all randomness comes from ``rng`` (one draw at construction
  seeds per-block generators), so frame :math:`k` is the same whatever intervals
  it is requested in.

:class:`ReplayedFace` plays an :class:`~qp_psdapf.human.OpenFaceTrack` (e.g. a
``--face-csv`` file) on the simulation clock, and :func:`face_truth` gives a
replayed face's "true" expression and attention per time, taken from
:meth:`~qp_psdapf.human.HumanStateEstimator.estimate` — for a real recording the
estimate is the only truth there is.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from ..core.exceptions import ConfigError
from ..core.vectors import Vec3Like
from ..human.estimator import HumanStateEstimator
from ..human.openface import AU_INTENSITY_MAX, AU_NAMES, OpenFaceFrame, OpenFaceTrack
from ..human.state import Expression
from .person import Person

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

DEFAULT_RATE = 30.0
"""OpenFace frame rate [Hz]."""
DEFAULT_LATENCY = 0.033
"""Capture-to-delivery delay of a face frame [s] (one frame at 30 Hz)."""
DEFAULT_CAMERA_POSITION: tuple[float, float, float] = (0.216, 0.022, 1.066)
"""TIAGo's ``xtion_rgb_optical_frame`` at torso lift 0, head level, world frame [m]."""
LOST_REASON = "face not tracked (success = 0)"
"""The reason :meth:`OpenFaceFrame.from_values` gives a ``success = 0`` frame."""

_BLOCK = 64  # frames built (and their noise drawn) together
_CHUNK = 10.0  # [s] per dropout chunk
_CACHED_BLOCKS = 4


def _profile(**levels: float) -> tuple[float, ...]:
    base = {name: 0.1 for name in AU_NAMES}
    base["AU45_r"] = 0.2
    for key, value in levels.items():
        base[f"{key}_r"] = value
    return tuple(base[name] for name in AU_NAMES)


AU_PROFILES: Mapping[Expression, tuple[float, ...]] = {
    Expression.NEUTRAL: _profile(),
    Expression.HAPPY: _profile(AU06=2.4, AU07=1.8, AU12=3.0, AU10=1.0, AU14=0.6, AU25=0.8),
    Expression.SAD: _profile(AU01=1.2, AU04=2.2, AU15=2.0, AU17=2.2, AU07=0.5),
    Expression.SURPRISE: _profile(AU01=2.8, AU02=2.6, AU05=1.8, AU25=2.4, AU26=2.0),
}
"""Mean AU intensities per expression, :data:`~qp_psdapf.human.AU_NAMES` order [0–5].

Typical prototypes (FACS/EMFACS): happy AU06+AU12 (+AU07, AU10, AU25), sad
AU01+AU04+AU15+AU17, surprise AU01+AU02+AU05+AU25+AU26; neutral 0.1 everywhere
(AU45, blink, 0.2).
"""


class FaceSource(Protocol):
    """A stream of OpenFace frames on the simulation clock."""

    def frames(self, t_from: float, t_to: float) -> list[OpenFaceFrame]:
        """The frames delivered in ``(t_from, t_to]`` [s], in order; ``.t`` = capture time.

        ``t_from`` may be ``-inf`` (everything delivered up to ``t_to``).
        """
        ...


def _check_interval(t_from: float, t_to: float) -> None:
    if math.isnan(t_from) or t_from == math.inf:
        raise ConfigError(f"frames: t_from must be finite or -inf, got {t_from!r}")
    if not math.isfinite(t_to):
        raise ConfigError(f"frames: t_to must be finite, got {t_to!r}")


class SyntheticFace:
    """OpenFace frames synthesised from a :class:`~qp_psdapf.sim.person.Person`.

    See the module docstring for the model. Frames are built with the
    :class:`~qp_psdapf.human.OpenFaceFrame` constructor: every value is in range
    by construction, so the only invalid frames are the dropouts, marked as
    :meth:`OpenFaceFrame.from_values` would (``check=True`` routes every frame
    through ``from_values`` itself — identical frames, about 60 times slower).

    Args:
        person: The person whose face is filmed.
        rate: Frame rate [Hz] (> 0).
        latency: Capture-to-delivery delay [s] (>= 0).
        rng: Random generator or seed (``None``: fresh entropy).
        au_noise: Std of the AU intensity noise [0–5 scale] (>= 0).
        angle_noise: Std of the gaze and head-rotation noise [rad] (>= 0).
        translation_noise: Std of the head-translation noise [mm] (>= 0).
        dropout_rate: Rate of face-lost episodes [1/s] (>= 0).
        dropout_duration: Length of each episode [s] (>= 0).
        camera_position: Camera optical centre, world frame [m]; the camera is
            level and looks along world +x.
        profiles: Mean AU intensities per expression (default :data:`AU_PROFILES`).
        check: Build frames with :meth:`OpenFaceFrame.from_values` (slow).
    """

    def __init__(
        self,
        person: Person,
        *,
        rate: float = DEFAULT_RATE,
        latency: float = DEFAULT_LATENCY,
        rng: np.random.Generator | int | None = None,
        au_noise: float = 0.15,
        angle_noise: float = math.radians(1.0),
        translation_noise: float = 5.0,
        dropout_rate: float = 0.0,
        dropout_duration: float = 0.5,
        camera_position: Sequence[float] = DEFAULT_CAMERA_POSITION,
        profiles: Mapping[Expression, Sequence[float]] = AU_PROFILES,
        check: bool = False,
    ) -> None:
        if not (math.isfinite(rate) and rate > 0.0):
            raise ConfigError(f"SyntheticFace: rate must be > 0 Hz, got {rate!r}")
        for name, value in (
            ("latency", latency),
            ("au_noise", au_noise),
            ("angle_noise", angle_noise),
            ("translation_noise", translation_noise),
            ("dropout_rate", dropout_rate),
            ("dropout_duration", dropout_duration),
        ):
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"SyntheticFace: {name} must be >= 0, got {value!r}")
        cam = np.asarray(camera_position, dtype=float).reshape(-1)
        if cam.shape != (3,) or not np.all(np.isfinite(cam)):
            raise ConfigError("SyntheticFace: camera_position must be three finite numbers")
        table: dict[Expression, FloatArray] = {}
        for expression in Expression:
            if expression not in profiles:
                raise ConfigError(f"SyntheticFace: profiles lacks {expression.name}")
            p = np.asarray(profiles[expression], dtype=float).reshape(-1)
            if p.shape != (len(AU_NAMES),) or not np.all((p >= 0.0) & (p <= AU_INTENSITY_MAX)):
                raise ConfigError(
                    f"SyntheticFace: the {expression.name} profile must be {len(AU_NAMES)} "
                    "intensities in [0, 5]"
                )
            table[expression] = p
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.person = person
        self.rate = float(rate)
        self.latency = float(latency)
        self.au_noise = float(au_noise)
        self.angle_noise = float(angle_noise)
        self.translation_noise = float(translation_noise)
        self.dropout_rate = float(dropout_rate)
        self.dropout_duration = float(dropout_duration)
        self.camera_position = (float(cam[0]), float(cam[1]), float(cam[2]))
        self.check = bool(check)
        self._profiles = table
        self._seed = int(gen.integers(0, 2**63 - 1))
        self._blocks: dict[int, list[OpenFaceFrame]] = {}
        self._chunks: dict[int, list[float]] = {}

    # ------------------------------------------------------------------ timing

    def capture_time(self, k: int) -> float:
        """Capture time of frame ``k`` [s]."""
        return k / self.rate

    def delivery_time(self, k: int) -> float:
        """Delivery time of frame ``k`` [s] (capture + latency)."""
        return k / self.rate + self.latency

    def _first_delivered_after(self, t: float) -> int:
        """Smallest ``k >= 0`` whose delivery time exceeds ``t``."""
        k = max(0, math.floor((t - self.latency) * self.rate))
        while self.delivery_time(k) <= t:
            k += 1
        while k > 0 and self.delivery_time(k - 1) > t:
            k -= 1
        return k

    def frames(self, t_from: float, t_to: float) -> list[OpenFaceFrame]:
        """Frames delivered in ``(t_from, t_to]`` [s], capture order; ``t_from`` may be -inf."""
        _check_interval(t_from, t_to)
        if t_to <= t_from:
            return []
        k0 = self._first_delivered_after(t_from) if t_from >= 0.0 else 0
        k1 = self._first_delivered_after(t_to)
        return [self.frame(k) for k in range(k0, k1)]

    # ------------------------------------------------------------------ content

    def lost(self, t: float) -> bool:
        """Whether a face-lost episode covers time ``t`` [s]."""
        if self.dropout_rate <= 0.0:
            return False
        c_lo = max(0, math.floor((t - self.dropout_duration) / _CHUNK))
        c_hi = math.floor(t / _CHUNK)
        for c in range(c_lo, c_hi + 1):
            for s in self._chunk(c):
                if s <= t < s + self.dropout_duration:
                    return True
        return False

    def _chunk(self, c: int) -> list[float]:
        starts = self._chunks.get(c)
        if starts is None:
            g = np.random.default_rng([self._seed, 1, c])
            n = int(g.poisson(self.dropout_rate * _CHUNK))
            starts = sorted((c * _CHUNK + g.uniform(0.0, _CHUNK, n)).tolist())
            self._chunks[c] = starts
        return starts

    def head_translation(self, head: Vec3Like) -> tuple[float, float, float]:
        """``pose_T`` [mm] of a head centre [m]: the level camera's optical frame."""
        cx, cy, cz = self.camera_position
        return (
            -1000.0 * (float(head[1]) - cy),
            -1000.0 * (float(head[2]) - cz),
            1000.0 * (float(head[0]) - cx),
        )

    def frame(self, k: int) -> OpenFaceFrame:
        """The ``k``-th captured frame (``k >= 0``), deterministic."""
        if k < 0:
            raise ConfigError(f"SyntheticFace.frame: k must be >= 0, got {k}")
        return self._block(k // _BLOCK)[k % _BLOCK]

    def _block(self, b: int) -> list[OpenFaceFrame]:
        """Frames ``b*B … b*B + B - 1``, built together (vectorised) and cached."""
        block = self._blocks.get(b)
        if block is None:
            block = self._build(b)
            if len(self._blocks) >= _CACHED_BLOCKS:
                self._blocks.pop(next(iter(self._blocks)))
            self._blocks[b] = block
        return block

    def _build(self, b: int) -> list[OpenFaceFrame]:
        g = np.random.default_rng([self._seed, 0, b])
        n_au = len(AU_NAMES)
        au_noise = g.normal(0.0, 1.0, (_BLOCK, n_au)) * self.au_noise
        angle_noise = g.normal(0.0, 1.0, (_BLOCK, 5)) * self.angle_noise
        trans_noise = g.normal(0.0, 1.0, (_BLOCK, 3)) * self.translation_noise
        confidence = g.uniform(0.85, 0.98, _BLOCK)
        lost_confidence = g.uniform(0.0, 0.2, _BLOCK)
        first = b * _BLOCK
        times = [self.capture_time(first + i) for i in range(_BLOCK)]
        lost = np.array([self.lost(t) for t in times], dtype=bool)
        au = np.zeros((_BLOCK, n_au))
        angles = np.zeros((_BLOCK, 5))
        trans = np.zeros((_BLOCK, 3))
        for i, t in enumerate(times):
            if lost[i]:
                continue
            s = self.person.sample(t)
            au[i] = self._profiles[s.expression]
            angles[i, 0:2] = s.gaze_angle
            angles[i, 2:5] = s.head_rotation
            trans[i] = self.head_translation(s.head)
        keep = ~lost[:, None]
        au = np.clip(au + au_noise, 0.0, AU_INTENSITY_MAX) * keep
        angles = np.clip(angles + angle_noise, -math.pi, math.pi) * keep
        trans = (trans + trans_noise) * keep
        conf = np.where(lost, lost_confidence, confidence).tolist()
        frames: list[OpenFaceFrame] = []
        if self.check:
            for i, t in enumerate(times):
                frames.append(
                    OpenFaceFrame.from_values(
                        t,
                        success=0.0 if lost[i] else 1.0,
                        confidence=conf[i],
                        au_intensity=au[i],
                        gaze_angle=angles[i, 0:2],
                        head_rotation=angles[i, 2:5],
                        head_translation=trans[i],
                        frame_number=first + i + 1,
                    )
                )
            return frames
        for arr in (au, angles, trans):
            arr.flags.writeable = False
        for i, t in enumerate(times):
            ok = not lost[i]
            frames.append(
                OpenFaceFrame(
                    t=t,
                    valid=ok,
                    invalid_reason=None if ok else LOST_REASON,
                    success=ok,
                    confidence=conf[i],
                    au_intensity=au[i],
                    gaze_angle=angles[i, 0:2],
                    head_rotation=angles[i, 2:5],
                    head_translation=trans[i],
                    frame_number=first + i + 1,
                )
            )
        return frames


class ReplayedFace:
    """An OpenFace recording played on the simulation clock.

    The file's first frame is captured at sim time ``offset``; frame :math:`k` at
    ``offset + (t_k - t_0)`` and delivered ``latency`` later, its ``.t`` the sim
    capture time (validity, reasons, values, ``frame_number`` and ``line`` as
    read). With ``loop`` the recording repeats with period
    ``duration + median frame interval``; otherwise no frame follows the last.

    Args:
        track: The recording (:func:`~qp_psdapf.human.read_openface`); not an
            image sequence, at least one frame.
        offset: Sim time of the file's first frame [s].
        loop: Repeat the recording.
        latency: Capture-to-delivery delay [s] (>= 0).
    """

    def __init__(
        self,
        track: OpenFaceTrack,
        *,
        offset: float = 0.0,
        loop: bool = False,
        latency: float = DEFAULT_LATENCY,
    ) -> None:
        if len(track) == 0:
            raise ConfigError(f"ReplayedFace: {track.path} holds no frame")
        if track.is_image_sequence:
            raise ConfigError(
                f"ReplayedFace: {track.path} is an image sequence (all timestamps equal): "
                "it has no time axis to replay"
            )
        if not math.isfinite(offset):
            raise ConfigError(f"ReplayedFace: offset must be finite, got {offset!r}")
        if not (math.isfinite(latency) and latency >= 0.0):
            raise ConfigError(f"ReplayedFace: latency must be >= 0 s, got {latency!r}")
        self.track = track
        self.offset = float(offset)
        self.loop = bool(loop)
        self.latency = float(latency)
        rel = np.asarray(track.timestamp, dtype=float) - float(track.timestamp[0])
        self.period = _loop_period(rel)
        self._rel = rel.tolist()
        self._delivery = (rel + (self.offset + self.latency)).tolist()
        self._frames = list(track)

    def capture_time(self, k: int, cycle: int = 0) -> float:
        """Sim capture time of frame ``k`` in loop ``cycle`` [s]."""
        return self.offset + self._rel[k] + cycle * self.period

    def frames(self, t_from: float, t_to: float) -> list[OpenFaceFrame]:
        """The frames delivered in ``(t_from, t_to]`` [s], in order (``.t`` = sim capture time).

        ``t_from`` may be ``-inf``.
        """
        _check_interval(t_from, t_to)
        if t_to <= t_from:
            return []
        d = self._delivery
        cycles = [0]
        if self.loop:
            first = 0 if t_from == -math.inf else max(0, math.floor((t_from - d[-1]) / self.period))
            last = max(0, math.floor((t_to - d[0]) / self.period) + 1)
            cycles = list(range(first, last + 1))
        out: list[OpenFaceFrame] = []
        for m in cycles:
            shift = m * self.period
            i0 = bisect.bisect_right(d, t_from - shift)
            i1 = bisect.bisect_right(d, t_to - shift)
            for i in range(i0, i1):
                # guard the float edge of the shifted comparison
                when = d[i] + shift
                if t_from < when <= t_to:
                    out.append(dataclasses.replace(self._frames[i], t=self.capture_time(i, m)))
        return out

    def truth(self, estimator: HumanStateEstimator | None = None) -> FaceTruth:
        """:func:`face_truth` of this replay (same offset and loop)."""
        return face_truth(self.track, offset=self.offset, loop=self.loop, estimator=estimator)


def _loop_period(rel: FloatArray) -> float:
    step = float(np.median(np.diff(rel))) if rel.size > 1 else 1.0 / DEFAULT_RATE
    return float(rel[-1]) + step


class TruthSample(NamedTuple):
    """A replayed face's "true" state at one time.

    Attributes:
        valid: Whether a valid frame has been seen by then (else the defaults).
        expression: Expression estimated at the last valid frame.
        attentive: Whether the estimate's H was 0 at the last valid frame.
        turn_angle: Signed horizontal turning angle after the 22-degree rule [rad],
            + = the person's left.
        turn_vertical: Signed vertical turning angle [rad], + = up.
        gaze_angle: Raw ``(gaze_angle_x, gaze_angle_y)`` [rad] (zeros when absent).
        head_rotation: Raw ``(pose_Rx, pose_Ry, pose_Rz)`` [rad] (zeros when absent).
    """

    valid: bool
    expression: Expression
    attentive: bool
    turn_angle: float
    turn_vertical: float
    gaze_angle: tuple[float, float]
    head_rotation: tuple[float, float, float]


_NO_TRUTH = TruthSample(False, Expression.NEUTRAL, True, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0, 0.0))


@dataclass(frozen=True, eq=False)
class FaceTruth:
    """Per-frame "true" expression and attention of a recording, on the sim clock.

    Built by :func:`face_truth`. :meth:`at` holds the state of the last frame
    captured at or before ``t`` (lost frames carry the last valid frame's state;
    before the first valid frame: neutral, attentive, zero angles).

    Attributes:
        t: Sim capture times of one pass of the recording [s], shape (n,).
        samples: The state from each frame on, length n.
        period: Loop period [s], or ``None`` when not looping.
    """

    t: FloatArray
    samples: tuple[TruthSample, ...]
    period: float | None = None
    _times: list[float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.t.shape != (len(self.samples),) or len(self.samples) == 0:
            raise ConfigError("FaceTruth: need one sample per time, at least one")
        if self.period is not None and not self.period > 0.0:
            raise ConfigError(f"FaceTruth: period must be > 0 s, got {self.period!r}")
        object.__setattr__(self, "_times", self.t.tolist())

    def at(self, t: float) -> TruthSample:
        """The state at sim time ``t`` [s]."""
        times = self._times
        if self.period is not None and t >= times[0]:
            t = times[0] + (t - times[0]) % self.period
        k = bisect.bisect_right(times, t)
        return self.samples[k - 1] if k else _NO_TRUTH


def face_truth(
    track: OpenFaceTrack,
    *,
    offset: float = 0.0,
    loop: bool = False,
    estimator: HumanStateEstimator | None = None,
) -> FaceTruth:
    """The "true" expression and attention of a recording, per sim time.

    For a real recording the estimate is the only truth there is: each frame's
    state is :meth:`HumanStateEstimator.estimate` of the whole track (expression
    after smoothing, attentive = H of 0, the turning angles after the 22-degree
    rule), with the raw gaze and head rotation kept for the head's pose.

    Args:
        track: The recording (not an image sequence).
        offset: Sim time of its first frame [s] (as :class:`ReplayedFace`).
        loop: Repeat with :class:`ReplayedFace`'s period.
        estimator: The estimator (default ``HumanStateEstimator()``; AU scale
            detected from the track).

    Returns:
        The truth, :meth:`FaceTruth.at` queried on the sim clock.
    """
    if len(track) == 0 or track.is_image_sequence:
        raise ConfigError(f"face_truth: {track.path} has no time axis (empty or image sequence)")
    est = estimator or HumanStateEstimator()
    states = est.estimate(track, au_scale="auto" if estimator is None else None)
    gaze = track.gaze_angle
    rot = track.head_rotation
    samples: list[TruthSample] = []
    last = _NO_TRUTH
    for k, state in enumerate(states):
        if state.valid:
            g = (0.0, 0.0) if gaze is None else (float(gaze[k, 0]), float(gaze[k, 1]))
            r = (
                (0.0, 0.0, 0.0)
                if rot is None
                else (float(rot[k, 0]), float(rot[k, 1]), float(rot[k, 2]))
            )
            last = TruthSample(
                True,
                Expression(state.expression),
                not state.attention,
                float(state.turn_angles[0]),
                float(state.turn_angles[1]),
                g,
                r,
            )
        samples.append(last)
    rel = np.asarray(track.timestamp, dtype=float) - float(track.timestamp[0])
    return FaceTruth(
        t=rel + float(offset),
        samples=tuple(samples),
        period=_loop_period(rel) if loop else None,
    )
