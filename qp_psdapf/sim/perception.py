r"""The robot's view of the person: a camera-rate tracker with latency, noise and faults."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..human.bodies import HAND_RADIUS, BodyPart, HumanBodies
from ..human.tracking import HandTracker
from ..qp import ProtectiveSeparation
from .config import SimConfig

FloatArray = npt.NDArray[np.float64]

#: What the tracker delivers: capture time [s], positions [m] and velocities [m/s]
#: by part (``"hand"``, ``"elbow"``, ``"head"``, and ``"hand2"`` for a second hand).
Measurement = tuple[float, dict[str, FloatArray], dict[str, FloatArray]]


class Perception:
    r"""The robot's tracker: delayed, noisy, camera-rate positions and filtered velocities.

    A measurement taken at camera frame time :math:`t_c` is delivered at
    :math:`t_c + \text{latency}`; the controller always has the latest delivered
    one, stamped with :math:`t_c`. Faults (:class:`SimConfig`): frames captured
    during a dropout are lost, and a frame's hand may be a phantom (an outlier).

    Args:
        person: The person (``sample(t)``).
        config: Rates, latency, noise and faults.
        rng: Draws the measurement noise.
        fault_rng: Draws the outliers (a separate stream, so a run with outliers
            has the same noise as one without).
        dropout_start: Start of the dropout when ``config.dropout_start`` is ``None`` [s].
        human_uncertainty: The separation's :math:`Z_d` [m]: a second hand's
            measurement noise beyond it is added to its uncertainty, as the controller
            does for the first hand.
    """

    def __init__(
        self,
        person: object,
        config: SimConfig,
        rng: np.random.Generator,
        fault_rng: np.random.Generator | None = None,
        dropout_start: float = 0.0,
        human_uncertainty: float = ProtectiveSeparation().human_uncertainty,
    ) -> None:
        self.person = person
        self.config = config
        self.human_uncertainty = human_uncertainty
        # The controller tracks the first hand itself; a second one reaches it already
        # tracked (Observation.others), by the same tracker: coasting, then its
        # reachable set, through a dropout.
        self.second_tracker = HandTracker()
        self.rng = rng
        self.fault_rng = fault_rng or np.random.default_rng(0)
        start = config.dropout_start if config.dropout_start is not None else dropout_start
        self.dropout = (start, start + config.dropout) if config.dropout > 0.0 else None
        self._frame = -1
        self._latest: dict[str, FloatArray] = {}
        self._velocity = {"hand": np.zeros(3), "head": np.zeros(3)}
        # A second hand's noise comes from its own stream: one-handed runs are unchanged.
        # (spawned from the seed, not drawn from the stream).
        seed = rng.bit_generator.seed_seq
        spawned = seed.spawn(1)[0] if isinstance(seed, np.random.SeedSequence) else 0
        self.second_rng = np.random.default_rng(spawned)
        self._t_capture = -math.inf
        self.outliers = 0

    def observe(self, t: float, gripper: FloatArray | None = None) -> Measurement:
        """``(capture time, positions, velocities)`` of the latest delivered measurement.

        Args:
            t: Current time [s].
            gripper: Where the robot's gripper is [m]: where half the phantoms go.
        """
        cfg = self.config
        frame = math.floor((t - cfg.latency) * cfg.camera_rate + 1e-9)
        if not self._latest:
            self._frame = frame - 1  # the tracker was already running: one frame is in hand
        while self._frame < frame:
            self._frame += 1
            t_capture = self._frame / cfg.camera_rate
            sample = self.person.sample(max(t_capture, 0.0))  # type: ignore[attr-defined]
            noise = self.rng.normal(0.0, cfg.position_noise, size=(3, 3))
            if self._latest and self.dropout is not None:
                lost_from, lost_to = self.dropout
                if lost_from <= t_capture < lost_to:
                    continue  # the tracker lost the person: nothing is delivered
            measured = {
                "hand": sample.hand + noise[0],
                "elbow": sample.elbow + noise[1],
                "head": sample.head + noise[2],
            }
            if sample.second_hand is not None:
                second = self.second_rng.normal(0.0, cfg.position_noise, size=3)
                measured["hand2"] = sample.second_hand + second
                self.second_tracker.update(t_capture, measured["hand2"], t_capture + cfg.latency)
            if cfg.outlier_rate > 0.0 and self.fault_rng.random() < cfg.outlier_rate:
                measured["hand"] = self._phantom(sample.hand, gripper)
                self.outliers += 1
            if self._latest:
                dt = t_capture - self._t_capture
                alpha = dt / (cfg.velocity_filter + dt)
                for key in ("hand", "head"):
                    raw = (measured[key] - self._latest[key]) / dt
                    self._velocity[key] = self._velocity[key] + alpha * (raw - self._velocity[key])
            self._latest = measured
            self._t_capture = t_capture
        return self._t_capture, self._latest, self._velocity

    def _phantom(self, hand: FloatArray, gripper: FloatArray | None) -> FloatArray:
        """A false hand measurement: on the gripper, or anywhere within 0.5 m of the hand."""
        rng = self.fault_rng
        if gripper is not None and rng.random() < 0.5:
            return np.asarray(gripper, dtype=float) + rng.normal(0.0, 0.01, size=3)
        direction = rng.normal(size=3)
        direction /= max(float(np.linalg.norm(direction)), 1e-9)
        return np.asarray(hand + direction * 0.5 * rng.random() ** (1.0 / 3.0))

    def others(self, t: float) -> HumanBodies | None:
        """The second hand as its tracker has it at ``t`` [s] (``None``: never seen).

        Where the track puts it now, its velocity, and as uncertainty the track's room
        (unseen acceleration, doubt, the reachable set once lost) plus the measured
        noise beyond :math:`Z_d` (3 sigma), as the controller does for the first hand.
        """
        tracker = self.second_tracker
        if not tracker.started:
            return None
        hand = tracker.estimate(t)
        uncertainty = hand.radius + max(3.0 * hand.noise - self.human_uncertainty, 0.0)
        part = BodyPart.sphere(
            hand.position, HAND_RADIUS, hand.velocity, uncertainty=uncertainty, name="hand2"
        )
        return HumanBodies.of([part])


__all__ = ["Measurement", "Perception"]
