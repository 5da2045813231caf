r"""OpenFace frames synthesised from a :class:`~qp_psdapf.sim.person.Person`.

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
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ...core.exceptions import ConfigError
from ...core.vectors import Vec3Like
from ...human.openface import AU_INTENSITY_MAX, AU_NAMES, OpenFaceFrame
from ...human.state import Expression
from ..person import Person
from .profiles import AU_PROFILES
from .source import DEFAULT_LATENCY, DEFAULT_RATE, FloatArray, check_interval

DEFAULT_CAMERA_POSITION: tuple[float, float, float] = (0.216, 0.022, 1.066)
"""TIAGo's ``xtion_rgb_optical_frame`` at torso lift 0, head level, world frame [m]."""
LOST_REASON = "face not tracked (success = 0)"
"""The reason :meth:`OpenFaceFrame.from_values` gives a ``success = 0`` frame."""

_BLOCK = 64  # frames built (and their noise drawn) together
_CHUNK = 10.0  # [s] per dropout chunk
_CACHED_BLOCKS = 4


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
        self._last_call: tuple[float, int, tuple[float, float]] = (math.nan, 0, (0.0, 0.0))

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
        check_interval(t_from, t_to)
        if t_to <= t_from:
            return []
        # A loop asks for (t_prev, t]: the first frame is the one after the last call's.
        last_to, last_k, timing = self._last_call
        if t_from == last_to and timing == (self.rate, self.latency):
            k0 = last_k
        else:
            k0 = self._first_delivered_after(t_from) if t_from >= 0.0 else 0
        k1 = self._first_delivered_after(t_to)
        self._last_call = (t_to, k1, (self.rate, self.latency))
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
        for arr in (au, angles, trans):
            arr.flags.writeable = False
        frames: list[OpenFaceFrame] = []
        for i, t in enumerate(times):
            ok = not lost[i]
            values: dict[str, Any] = {
                "confidence": conf[i],
                "au_intensity": au[i],
                "gaze_angle": angles[i, 0:2],
                "head_rotation": angles[i, 2:5],
                "head_translation": trans[i],
                "frame_number": first + i + 1,
            }
            if self.check:
                frame = OpenFaceFrame.from_values(t, success=1.0 if ok else 0.0, **values)
            else:
                reason = None if ok else LOST_REASON
                frame = OpenFaceFrame(t=t, valid=ok, invalid_reason=reason, success=ok, **values)
            frames.append(frame)
        return frames


__all__ = ["DEFAULT_CAMERA_POSITION", "LOST_REASON", "SyntheticFace"]
